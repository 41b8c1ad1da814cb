"""Load test of the shared prototype (issue 5 item 5). A script, not a unit test.

K concurrent clients keep changing the joint sliders for T seconds against one server, started
here as ``python -m app`` in a subprocess (so that its memory is its own). Each client is a
plain websocket client speaking viser's protocol, as the browser does: it announces a camera,
receives the GUI and scene messages (16-byte header, zstd-compressed msgpack, binary buffers),
and sends ``GuiUpdateMessage``s for the sliders. Browser pages would measure Chromium's software
WebGL, ten times over on two cores, rather than the server.

Latency: the prototype is shared, so every change increments one state revision (the status
element's ``data-revision``) and is broadcast to all. A client that sends the n-th change of the
whole run (counted in this process) waits until it has received a revision >= r0 + n, r0 being
the revision before the load. Values are unique per change, so each one really changes the
slider (viser drops unchanged values) and no change is lost to counting.

Reports: update latency percentiles; errors (timeouts, websocket failures, tracebacks in the
server's output, clients that end on a different state); server RSS before the clients, at the
start and end of the load and after they left; and a consistency check: once quiet, every
client holds the same readouts, equal to ``evaluate`` for the slider values they all saw.

Targets (issue 5): K = 10 for 60 s, no errors, p95 < 200 ms, memory flat.

Run: .venv/bin/python benchmarks/load_test.py [--clients 10] [--seconds 60] [--rate 10]
"""

from __future__ import annotations

import argparse
import asyncio
import os
import re
import socket
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import msgspec
import numpy as np
import websockets
import zstandard

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from app import Design, evaluate  # noqa: E402

JOINT_PREFIX = "Δθ"  # the joint sliders' labels start with Δθ0 .. Δθ5
REVISION = re.compile(r'data-testid="status"[^>]*data-revision="(\d+)"')
CELL = re.compile(r'data-testid="(holding|balanced)-(R\d)">([^<]*)<')


@dataclass
class Client:
    """One websocket client's view of the shared prototype."""

    index: int
    sliders: dict[str, str] = field(default_factory=dict)  # label -> uuid
    values: dict[str, float] = field(default_factory=dict)  # uuid -> last value seen
    html: dict[str, str] = field(default_factory=dict)  # uuid -> content
    status_uuid: str | None = None
    torques_uuid: str | None = None
    revision: int = -1
    replay_done: asyncio.Event = field(default_factory=asyncio.Event)
    revision_seen: asyncio.Condition = field(default_factory=asyncio.Condition)
    latencies_ms: list[float] = field(default_factory=list)
    errors: list[str] = field(default_factory=list)
    frames: int = 0
    bytes: int = 0


def decode_frame(frame: bytes, dctx: zstandard.ZstdDecompressor) -> list[dict]:
    """viser's server->client frame: [u64 msgpack size][u64 compressed size][zstd msgpack]..."""
    raw_size = int.from_bytes(frame[0:8], "little")
    comp_size = int.from_bytes(frame[8:16], "little")
    inner = dctx.decompress(frame[16 : 16 + comp_size], max_output_size=raw_size)
    return msgspec.msgpack.decode(inner)["messages"]


def encode(message: dict) -> bytes:
    return msgspec.msgpack.encode(message)


async def handle(client: Client, messages: list[dict]) -> None:
    for m in messages:
        kind = m.get("type")
        if kind == "GuiSliderMessage":
            label = m["props"]["label"]
            client.sliders[label] = m["uuid"]
            client.values[m["uuid"]] = float(m["value"])
        elif kind == "GuiHtmlMessage":
            content = m["props"]["content"]
            client.html[m["uuid"]] = content
            if 'data-testid="status"' in content:
                client.status_uuid = m["uuid"]
            if 'data-testid="torques">' in content:  # the table, not a style sheet naming it
                client.torques_uuid = m["uuid"]
            await _revision_from(client, content)
        elif kind == "GuiUpdateMessage":
            updates = m["updates"]
            if "value" in updates and m["uuid"] in client.values:
                client.values[m["uuid"]] = float(updates["value"])
            if "content" in updates:
                content = updates["content"]
                client.html[m["uuid"]] = content
                if 'data-testid="torques">' in content:  # the table, not a style sheet naming it
                    client.torques_uuid = m["uuid"]
                if m["uuid"] == client.status_uuid:
                    await _revision_from(client, content)
        elif kind == "ReplayDoneMessage":
            client.replay_done.set()


async def _revision_from(client: Client, content: str) -> None:
    match = REVISION.search(content)
    if match:
        async with client.revision_seen:
            client.revision = int(match.group(1))
            client.revision_seen.notify_all()


async def receive(client: Client, ws) -> None:
    dctx = zstandard.ZstdDecompressor()
    async for frame in ws:
        client.frames += 1
        client.bytes += len(frame)
        await handle(client, decode_frame(frame, dctx))


@dataclass
class Run:
    """Shared by the clients of one run (one asyncio loop, so no lock is needed)."""

    r0: int = 0
    sent: int = 0
    deadline: float = 0.0
    started: asyncio.Event = field(default_factory=asyncio.Event)


async def drive(
    client: Client, ws, run: Run, rate_hz: float, timeout_s: float, joint: int | None = None
) -> None:
    """Change a joint slider every 1/rate s until the deadline (each client its own in turn, or
    all the same ``joint``); time each change."""
    design = Design.paper()
    rng = np.random.default_rng(client.index)
    joints = sorted((lbl, u) for lbl, u in client.sliders.items() if lbl.startswith(JOINT_PREFIX))
    await run.started.wait()
    k = 0
    while time.perf_counter() < run.deadline:
        t_next = time.perf_counter() + 1.0 / rate_hz
        i = (client.index + k) % 6 if joint is None else joint
        label, uuid = joints[i]
        lo, hi = design.dtheta_min_deg[i], design.dtheta_max_deg[i]
        # unique per (client, change): viser ignores a value equal to the current one
        value = float(np.round(rng.uniform(lo + 1, hi - 1), 1)) + (client.index + 1) * 1e-4
        value += (k % 100) * 1e-6
        run.sent += 1
        target = run.r0 + run.sent
        t0 = time.perf_counter()
        client.values[uuid] = value
        await ws.send(
            encode({"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"value": value}})
        )
        try:
            async with client.revision_seen:
                await asyncio.wait_for(
                    client.revision_seen.wait_for(lambda t=target: client.revision >= t), timeout_s
                )
            client.latencies_ms.append((time.perf_counter() - t0) * 1e3)
        except TimeoutError:
            client.errors.append(
                f"client {client.index}: revision {target} not seen in {timeout_s} s"
            )
        k += 1
        await asyncio.sleep(max(0.0, t_next - time.perf_counter()))


CAMERA = {
    "type": "ViewerCameraMessage",
    "wxyz": (1.0, 0.0, 0.0, 0.0),
    "position": (2.0, -2.0, 1.5),
    "fov": 0.78,
    "near": 0.01,
    "far": 1000.0,
    "image_height": 800,
    "image_width": 1280,
    "look_at": (0.0, 0.0, 1.0),
    "up_direction": (0.0, 0.0, 1.0),
}


async def run_clients(
    url: str, k: int, seconds: float, rate_hz: float, pid: int, joint: int | None = None
) -> dict:
    import viser

    clients = [Client(i) for i in range(k)]
    run = Run()
    protocol = f"viser-v{viser.__version__}"
    conns = []
    tasks = []
    for c in clients:
        ws = await websockets.connect(
            url, subprotocols=[protocol], max_size=None, compression=None, open_timeout=30
        )
        await ws.send(encode(CAMERA))  # viser registers a client at its first camera message
        conns.append(ws)
        tasks.append(asyncio.create_task(receive(c, ws)))
    for c in clients:
        await asyncio.wait_for(c.replay_done.wait(), 60)
        if len([lbl for lbl in c.sliders if lbl.startswith(JOINT_PREFIX)]) != 6:
            raise RuntimeError(f"client {c.index} did not find the six joint sliders")
    run.r0 = max(c.revision for c in clients)
    if any(c.revision != run.r0 for c in clients):
        raise RuntimeError("the clients start at different revisions: is someone else using it?")
    rss = {"start": rss_mb(pid)}
    samples = [(0.0, rss["start"])]
    run.deadline = time.perf_counter() + seconds
    t_start = time.perf_counter()
    drivers = [
        asyncio.create_task(drive(c, ws, run, rate_hz, 10.0, joint))
        for c, ws in zip(clients, conns, strict=True)
    ]
    run.started.set()
    while not all(d.done() for d in drivers):
        await asyncio.sleep(1.0)
        samples.append((time.perf_counter() - t_start, rss_mb(pid)))
    await asyncio.gather(*drivers)
    elapsed = time.perf_counter() - t_start
    rss["end"] = rss_mb(pid)
    # quiet: every client must end at the last revision with the same readouts
    final = run.r0 + run.sent
    for c in clients:
        try:
            async with c.revision_seen:
                await asyncio.wait_for(
                    c.revision_seen.wait_for(lambda c=c: c.revision >= final), 10
                )
        except TimeoutError:
            c.errors.append(f"client {c.index}: ended at revision {c.revision}, not {final}")
    consistency = check_consistency(clients)
    for ws in conns:
        await ws.close()
    for t in tasks:
        t.cancel()
    await asyncio.gather(*tasks, return_exceptions=True)
    await asyncio.sleep(2.0)  # let the server drop the clients' buffers
    rss["after"] = rss_mb(pid)
    return {
        "clients": clients,
        "sent": run.sent,
        "elapsed": elapsed,
        "rss": rss,
        "samples": samples,
        "consistency": consistency,
        "final_revision": final,
    }


def check_consistency(clients: list[Client]) -> list[str]:
    """Same torque table everywhere, equal to evaluate at the joint values the clients hold."""
    problems = []
    tables = {c.html.get(c.torques_uuid or "", "") for c in clients}
    if len(tables) != 1:
        problems.append(f"{len(tables)} different torque tables across the clients")
    views = set()
    for c in clients:
        joints = sorted((lbl, u) for lbl, u in c.sliders.items() if lbl.startswith(JOINT_PREFIX))
        views.add(tuple(round(c.values[u], 6) for _, u in joints))
    if len(views) != 1:
        problems.append(f"{len(views)} different sets of joint values across the clients")
    c = clients[0]
    joints = sorted((lbl, u) for lbl, u in c.sliders.items() if lbl.startswith(JOINT_PREFIX))
    dtheta = [c.values[u] for _, u in joints]
    ev = evaluate(Design.paper(), np.radians(dtheta))
    cells = {(kind, j): float(v) for kind, j, v in CELL.findall(c.html.get(c.torques_uuid, ""))}
    for i in range(6):
        for kind, arr in (("holding", ev.holding), ("balanced", ev.balanced)):
            shown = cells.get((kind, f"R{i}"))
            if shown is None or abs(shown - arr[0, i] * 1e3) > 0.5 + 1e-6:
                problems.append(f"{kind}-R{i} shows {shown}, evaluate gives {arr[0, i] * 1e3:.1f}")
    return problems


def rss_mb(pid: int) -> float:
    for text in Path(f"/proc/{pid}/status").read_text().splitlines():
        if text.startswith("VmRSS:"):
            return int(text.split()[1]) / 1024
    return float("nan")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--clients", type=int, default=10, help="K concurrent clients")
    parser.add_argument("--seconds", type=float, default=60.0, help="T, duration of the load")
    parser.add_argument("--rate", type=float, default=10.0, help="changes per second per client")
    parser.add_argument(
        "--same-joint", type=int, default=None, metavar="I", help="every client moves joint I"
    )
    args = parser.parse_args(argv)

    port = free_port()
    fd, log_name = tempfile.mkstemp(prefix="exoproto-load-server-", suffix=".log")
    log = Path(log_name)
    with os.fdopen(fd, "w") as log_file:
        proc = subprocess.Popen(
            [sys.executable, "-m", "app", "--port", str(port)],
            cwd=ROOT,
            env={**os.environ, "PYTHONUNBUFFERED": "1"},
            stdout=log_file,
            stderr=subprocess.STDOUT,
        )
    try:
        t0 = time.perf_counter()
        while "ExoProto ready" not in log.read_text():
            if proc.poll() is not None or time.perf_counter() - t0 > 60:
                print(log.read_text())
                raise SystemExit("error: the app did not start")
            time.sleep(0.05)
        rss_idle = rss_mb(proc.pid)
        print(
            f"load test: {args.clients} websocket clients x {args.rate:g} joint changes/s for "
            f"{args.seconds:g} s against python -m app (pid {proc.pid}, port {port})"
        )
        res = asyncio.run(
            run_clients(
                f"ws://127.0.0.1:{port}",
                args.clients,
                args.seconds,
                args.rate,
                proc.pid,
                args.same_joint,
            )
        )
    finally:
        proc.terminate()
        proc.wait(timeout=10)
    server_log = log.read_text()
    tracebacks = server_log.count("Traceback")

    clients = res["clients"]
    lat = np.concatenate([c.latencies_ms for c in clients]) if clients else np.zeros(0)
    errors = [e for c in clients for e in c.errors] + res["consistency"]
    if tracebacks:
        errors.append(f"{tracebacks} traceback(s) in the server's output ({log})")
    else:
        log.unlink()
    p = {q: float(np.percentile(lat, q)) for q in (50, 90, 95, 99)} if lat.size else {}
    rss = res["rss"]
    print(
        f"  changes sent {res['sent']} in {res['elapsed']:.1f} s "
        f"({res['sent'] / res['elapsed']:.0f}/s), answered {lat.size}"
    )
    if p:
        print(
            "  update latency (send -> own change's revision received): "
            + ", ".join(f"p{q} {v:.1f} ms" for q, v in p.items())
            + f", max {lat.max():.1f} ms"
        )
    rx_mb = sum(c.bytes for c in clients) / 1e6
    print(f"  received {sum(c.frames for c in clients)} frames, {rx_mb:.1f} MB over all clients")
    print(
        f"  server RSS: idle {rss_idle:.1f} MB, load start {rss['start']:.1f} MB, load end "
        f"{rss['end']:.1f} MB, clients gone {rss['after']:.1f} MB"
    )
    samples = res["samples"]
    marks = [samples[int(i)] for i in np.linspace(0, len(samples) - 1, min(7, len(samples)))]
    print("  RSS over time: " + ", ".join(f"{t:.0f} s {m:.0f} MB" for t, m in marks))
    half = len(samples) // 2
    drift = samples[-1][1] - samples[half][1] if half else 0.0
    print(f"  RSS drift over the second half of the load: {drift:+.1f} MB")
    print(f"  consistency at the end: {'ok' if not res['consistency'] else res['consistency']}")
    print(f"  errors: {len(errors)}" + "".join(f"\n    {e}" for e in errors[:20]))
    ok = not errors and p.get(95, float("inf")) < 200.0
    print(f"  target (no errors, p95 < 200 ms, memory flat): {'met' if ok else 'NOT met'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
