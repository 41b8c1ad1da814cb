"""A demo others join (issue 28, item 5): 1 presenter and 30 read-only followers. A script.

The server is ``python -m app serve --key KEY`` in a subprocess (its memory its own). Every
page is a light client: a websocket client speaking viser's protocol, as the browser does
(``load_test.py``'s): it announces a camera, receives the GUI and scene messages and keeps the
readouts. No Chromium: 31 pages of software WebGL on 2 cores would measure the browser, not
the server's fan-out (``--browsers N`` makes N of the followers Chromium pages, their 3D view
shrunk, timed in the page's clock). The presenter shows the key through its own key box (what
a page opened with ?key= does), then moves a joint slider at ``--rate`` changes per second for
``--seconds``.

Latency: the n-th change of the run is answered by state revision r0 + n (the status
element's ``data-revision``, sent in the same batch as the torque table). For each follower,
the time from the presenter's send to the first frame holding a revision >= r0 + n. A follower
may see a later revision first (viser keeps the latest content of an element): then that frame
answers both.

At the end: every follower holds the presenter's revision, joint values and torque table
(equal to ``evaluate`` at those values); then every follower sends a change of its own, and
none is applied (no revision moves); the server's RSS is sampled each second over the run.

Run: .venv/bin/python benchmarks/bench_followers.py [--followers 30] [--seconds 60] [--rate 10]
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import websockets

ROOT = Path(__file__).resolve().parents[1]
for path in (ROOT, ROOT / "benchmarks"):
    if str(path) not in sys.path:
        sys.path.insert(0, str(path))

from bench_model import machine  # noqa: E402
from load_test import (  # noqa: E402
    CAMERA,
    JOINT_PREFIX,
    Client,
    check_consistency,
    decode_frame,
    encode,
    free_port,
    handle,
    rss_mb,
)

from app import Design  # noqa: E402
from app.ui.access_key import KEY_LABEL, new_key  # noqa: E402

JOINT = 4  # the presenter moves R4 (shoulder flexion) through its range


class Page(Client):
    """A light page: ``load_test.Client`` plus its key box and when each revision arrived."""

    key_box: str | None = None
    access_html: str | None = None  # the uuid of the page's access element
    seen_at: dict[int, float]

    def __init__(self, index: int):
        super().__init__(index)
        self.seen_at = {}


async def receive(page: Page, ws) -> None:
    import zstandard

    dctx = zstandard.ZstdDecompressor()
    async for frame in ws:
        now = time.perf_counter()
        page.frames += 1
        page.bytes += len(frame)
        messages = decode_frame(frame, dctx)
        for m in messages:
            if m.get("type") == "GuiTextMessage" and m["props"]["label"] == KEY_LABEL:
                page.key_box = m["uuid"]
            content = m.get("props", m.get("updates", {})).get("content", "")
            if (
                m.get("type") in ("GuiHtmlMessage", "GuiUpdateMessage")
                and "data-exo-own" in content
            ):
                page.access_html = m["uuid"]
        before = page.revision
        await handle(page, messages)
        if page.revision != before:
            page.seen_at.setdefault(page.revision, now)


async def connect(url: str, page: Page) -> tuple[object, asyncio.Task]:
    import viser

    ws = await websockets.connect(
        url, subprotocols=[f"viser-v{viser.__version__}"], max_size=None, compression=None,
        open_timeout=60,
    )  # fmt: skip
    await ws.send(encode(CAMERA))  # viser registers a client at its first camera message
    task = asyncio.create_task(receive(page, ws))
    await asyncio.wait_for(page.replay_done.wait(), 120)
    return ws, task


def read_only(page: Page) -> bool:
    return 'data-testid="read-only"' in page.html.get(page.access_html or "", "")


def edits(page: Page) -> bool:
    """Whether the page's access element has come and shows no read-only marker."""
    return page.access_html is not None and not read_only(page)


async def until(check, timeout_s: float, what: str) -> None:
    t0 = time.perf_counter()
    while not check():
        if time.perf_counter() - t0 > timeout_s:
            raise RuntimeError(f"{what}: not within {timeout_s} s")
        await asyncio.sleep(0.02)


# In a browser follower: the page's clock (Date.now, the same system clock as time.time here)
# when each revision first reaches the status element's data-revision.
REVISION_SEEN_JS = """
(() => {
  window.__exoSeen = {};
  const look = () => {
    const s = document.querySelector('[data-testid="status"]');
    const r = s && s.getAttribute('data-revision');
    if (r !== null && r !== undefined && !(r in window.__exoSeen)) window.__exoSeen[r] = Date.now();
  };
  new MutationObserver(look).observe(document, {subtree: true, childList: true,
                                                attributes: true, characterData: true});
})();
"""


async def open_browsers(http_url: str, n: int):
    """``n`` Chromium follower pages (their 3D view shrunk, as the browser tests' pages), ready."""
    from playwright.async_api import async_playwright

    from app.ui.screenshot import (
        CHROMIUM,
        CHROMIUM_ARGS,
        CLOSE_SOFTWARE_NOTICE_JS,
        READY_SELECTOR,
        SMALL_SCENE_JS,
    )  # fmt: skip

    pw = await async_playwright().start()
    browser = await pw.chromium.launch(executable_path=str(CHROMIUM), args=list(CHROMIUM_ARGS))
    pages = []
    for _ in range(n):
        page = await browser.new_page(viewport={"width": 1280, "height": 800})
        for script in (CLOSE_SOFTWARE_NOTICE_JS, SMALL_SCENE_JS, REVISION_SEEN_JS):
            await page.add_init_script(script)
        await page.goto(http_url, timeout=120e3)
        await page.wait_for_selector(READY_SELECTOR, state="attached", timeout=120e3)
        await page.wait_for_selector('[data-testid="read-only"]', timeout=60e3)
        pages.append(page)
    return pw, browser, pages


async def run(
    url: str, key: str, followers: int, seconds: float, rate_hz: float, pid: int, browsers: int = 0
):
    presenter = Page(0)
    pws, ptask = await connect(url, presenter)
    await until(lambda: presenter.key_box is not None, 30, "the presenter's key box")
    await pws.send(
        encode({"type": "GuiUpdateMessage", "uuid": presenter.key_box, "updates": {"value": key}})
    )
    await until(lambda: edits(presenter), 30, "the presenter's page to edit")
    pw = browser = None
    tabs: list = []
    if browsers:
        pw, browser, tabs = await open_browsers(url.replace("ws://", "http://"), browsers)
    pages = [Page(i + 1) for i in range(followers - browsers)]
    conns = []
    t_join = time.perf_counter()
    for p in pages:
        conns.append(await connect(url, p))
    join_s = time.perf_counter() - t_join
    await until(lambda: all(read_only(p) for p in pages), 30, "every follower read-only")
    joints = sorted(
        (lbl, u) for lbl, u in presenter.sliders.items() if lbl.startswith(JOINT_PREFIX)
    )
    uuid = joints[JOINT][1]
    await asyncio.sleep(1.0)
    r0 = presenter.revision
    if any(p.revision != r0 for p in pages):
        raise RuntimeError("the pages start at different revisions")

    d = Design.paper()
    lo, hi = d.dtheta_min_deg[JOINT] + 1, d.dtheta_max_deg[JOINT] - 1
    n = int(round(seconds * rate_hz))
    sent_at: list[float] = []
    sent_wall: list[float] = []  # time.time(): the browser pages' clock
    rss = [(0.0, rss_mb(pid))]
    t_start = time.perf_counter()

    async def sample() -> None:
        while True:
            await asyncio.sleep(1.0)
            rss.append((time.perf_counter() - t_start, rss_mb(pid)))

    sampler = asyncio.create_task(sample())
    for k in range(n):
        # a slow sweep up and down the range, each value unique (viser drops an unchanged one)
        phase = (k / (4 * rate_hz)) % 2.0
        value = lo + (hi - lo) * (phase if phase <= 1 else 2 - phase) + k * 1e-6
        presenter.values[uuid] = value
        sent_at.append(time.perf_counter())
        sent_wall.append(time.time() * 1e3)
        await pws.send(
            encode({"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"value": value}})
        )
        await asyncio.sleep(max(0.0, t_start + (k + 1) / rate_hz - time.perf_counter()))
    elapsed = time.perf_counter() - t_start
    final = r0 + n
    everyone = [presenter, *pages]
    with contextlib.suppress(RuntimeError):  # a page left behind is reported below
        await until(lambda: all(p.revision >= final for p in everyone), 30, "the last revision")
    await asyncio.sleep(1.0)
    sampler.cancel()
    rss.append((time.perf_counter() - t_start, rss_mb(pid)))

    latencies = []
    for p in pages:
        revs = np.array(sorted(p.seen_at))
        times = np.array([p.seen_at[r] for r in revs])
        for k, t_sent in enumerate(sent_at):
            i = np.searchsorted(revs, r0 + k + 1)
            if i < len(revs):
                latencies.append((times[i] - t_sent) * 1e3)
    browser_ms = []
    browser_final = []
    for tab in tabs:
        seen = {int(r): t for r, t in (await tab.evaluate("window.__exoSeen")).items()}
        revs = np.array(sorted(seen))
        times = np.array([seen[r] for r in revs])
        for k, t_sent in enumerate(sent_wall):
            i = np.searchsorted(revs, r0 + k + 1)
            if i < len(revs):
                browser_ms.append(times[i] - t_sent)
        browser_final.append(int(revs.max()) if len(revs) else -1)
    ended = [(p.index, p.revision) for p in everyone if p.revision != final]
    ended += [(f"browser {i}", r) for i, r in enumerate(browser_final) if r != final]
    consistency = check_consistency(everyone)
    table = presenter.html.get(presenter.torques_uuid or "", "")
    odd = [p.index for p in pages if p.html.get(p.torques_uuid or "", "") != table]
    if odd:
        consistency.append(f"pages {odd} show another torque table than the presenter's")
    last = {p.index for p in pages if abs(p.values[uuid] - presenter.values[uuid]) > 1e-9}

    # every follower tries a change of its own: none may be applied
    for p, (ws, _) in zip(pages, conns, strict=True):
        await ws.send(
            encode({"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"value": lo + p.index}})
        )
    await asyncio.sleep(2.0)
    moved = [p.index for p in everyone if p.revision != final]
    for ws, task in [(pws, ptask), *conns]:
        await ws.close()
        task.cancel()
    if browser is not None:
        await browser.close()
        await pw.stop()
    return {
        "n": n, "elapsed": elapsed, "latencies": np.array(latencies), "final": final,
        "ended": ended, "consistency": consistency, "values_differ": sorted(last),
        "moved_by_followers": moved, "rss": rss, "join_s": join_s,
        "rx_mb": sum(p.bytes for p in everyone) / 1e6, "browser_ms": np.array(browser_ms),
    }  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--followers", type=int, default=30)
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--rate", type=float, default=10.0, help="presenter's changes per second")
    parser.add_argument(
        "--browsers", type=int, default=0, metavar="N",
        help="N of the followers are Chromium pages (3D view shrunk), timed in the page",
    )  # fmt: skip
    args = parser.parse_args(argv)

    port, key = free_port(), new_key()
    fd, log_name = tempfile.mkstemp(prefix="exoproto-followers-", suffix=".log")
    log = Path(log_name)
    with os.fdopen(fd, "w") as log_file:
        proc = subprocess.Popen(
            [sys.executable, "-m", "app", "serve", "--port", str(port), "--key", key],
            cwd=ROOT,
            env={**os.environ, "PYTHONUNBUFFERED": "1", "PYTHONPATH": str(ROOT)},
            stdout=log_file,
            stderr=subprocess.STDOUT,
        )
    try:
        t0 = time.perf_counter()
        while "ExoProto ready" not in log.read_text():
            if proc.poll() is not None or time.perf_counter() - t0 > 120:
                print(log.read_text())
                raise SystemExit("error: the app did not start")
            time.sleep(0.05)
        rss_idle = rss_mb(proc.pid)
        print(f"machine: {machine()}")
        print(
            f"followers: 1 presenter + {args.followers} followers, the presenter "
            f"{args.rate:g} changes/s for {args.seconds:g} s, python -m app serve --key "
            f"(pid {proc.pid})"
        )
        ws_pages = args.followers - args.browsers
        print(
            f"  lighter followers: the presenter and {ws_pages} followers are websocket clients "
            "speaking viser's protocol, not Chromium (31 software-WebGL pages on 2 cores would "
            f"time the browser); {args.browsers} followers are Chromium pages, 3D view shrunk. "
            "A follower's readout: the status element's revision, which rides in the torque "
            "table's batch"
        )
        res = asyncio.run(
            run(
                f"ws://127.0.0.1:{port}",
                key,
                args.followers,
                args.seconds,
                args.rate,
                proc.pid,
                args.browsers,
            )  # fmt: skip
        )
    finally:
        proc.terminate()
        proc.wait(timeout=10)
    tracebacks = log.read_text().count("Traceback")
    lat = res["latencies"]
    expected = res["n"] * (args.followers - args.browsers)
    print(
        f"  followers joined in {res['join_s']:.1f} s; changes sent {res['n']} in "
        f"{res['elapsed']:.1f} s"
    )
    if lat.size:
        p = {q: float(np.percentile(lat, q)) for q in (50, 95, 99)}
        print(
            f"  presenter's change -> follower's readout, websocket pages ({lat.size} of "
            f"{expected} answered): "
            + ", ".join(f"p{q} {v:.0f} ms" for q, v in p.items())
            + f", max {lat.max():.0f} ms"
        )
    bms = res["browser_ms"]
    if args.browsers:
        q = {k: float(np.percentile(bms, k)) for k in (50, 95, 99)} if bms.size else {}
        print(
            f"  of them {args.browsers} Chromium pages (3D view shrunk), in the page's clock "
            f"({bms.size} of {res['n'] * args.browsers} answered): "
            + ", ".join(f"p{k} {v:.0f} ms" for k, v in q.items())
        )
    print(f"  received {res['rx_mb']:.1f} MB over the websocket pages")
    ok_end = not res["ended"] and not res["consistency"] and not res["values_differ"]
    print(
        f"  every follower ends on the presenter's state (revision {res['final']}, joint values, "
        f"torque table = evaluate): {'yes' if ok_end else 'NO'}"
        + ("" if ok_end else f" {res['ended']} {res['consistency']} {res['values_differ']}")
    )
    print(
        f"  a change sent by each follower afterwards: "
        f"{'none applied' if not res['moved_by_followers'] else res['moved_by_followers']}"
    )
    rss = res["rss"]
    mb = np.array([m for _, m in rss])
    ts = np.array([t for t, _ in rss])
    half = len(rss) // 2
    slope = float(np.polyfit(ts[half:], mb[half:], 1)[0]) * 60 if len(rss) > 3 else float("nan")
    marks = [rss[int(i)] for i in np.linspace(0, len(rss) - 1, min(7, len(rss)))]
    print(
        f"  server RSS: idle (no page) {rss_idle:.0f} MB; over the run "
        + ", ".join(f"{t:.0f} s {m:.0f} MB" for t, m in marks)
    )
    print(
        f"  RSS min {mb.min():.0f} / max {mb.max():.0f} MB; trend over the second half "
        f"{slope:+.1f} MB/min"
    )
    print(
        f"  tracebacks in the server's output: {tracebacks}" + (f" ({log})" if tracebacks else "")
    )
    if not tracebacks:
        log.unlink()
    good = ok_end and not res["moved_by_followers"] and not tracebacks
    return 0 if good else 1


if __name__ == "__main__":
    sys.exit(main())
