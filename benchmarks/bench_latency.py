"""Input to readout in the page: ExoProto beside a bare viser app, measured in one run.

Both apps run in their own process on a free port; one headless Chromium (1280x800, software
WebGL, the 3D view at full size) opens each in turn. Timed in the page's own clock
(shared/notes/viser.md, "What a user feels"):

- typed: ``performance.now()`` when R4's box is filled (ExoProto: the typed box laid over the
  slider, app/ui/number_field.py; the bare app: its slider's number box), until a
  MutationObserver sees the torque readout (``holding-R4``) show the model's number for it;
- drag: the mouse presses R4's slider thumb and makes ``--moves`` moves of 1.5 deg each
  (so that each move is a new value on either app's slider), ~60 per second at most; every
  readout change is time-stamped, and the figure is the time from the last move (its
  ``pointermove`` in the page) to the last change of the readout.

Each row also shows what the page received per typed change, read from the websocket frames
(viser's wire format: zstd-compressed msgpack): frames, bytes, GUI update messages, and of
those the HTML updates. The bare app's readout is the same torque (``evaluate``, formatted
as ExoProto's cell), so both servers do the model's work.

Target (issue 28): ExoProto's p95 <= 1.5x the bare app's, typed and for a drag's last move,
and one readout change per drag move.

Run: .venv/bin/python benchmarks/bench_latency.py [--changes 40] [--drags 8] [--moves 30]
"""

from __future__ import annotations

import argparse
import os
import platform
import socket
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from app import Design, evaluate  # noqa: E402
from app.ui.readouts.common import num  # noqa: E402
from app.ui.screenshot import (  # noqa: E402
    CLOSE_SOFTWARE_NOTICE_JS,
    chromium,
    wait_canvas_drawn,
)

R4_LABEL = "Δθ4 R4 · shoulder, flexion, °"
READOUT = "holding-R4"
R4_SPAN_DEG = 150.0  # Table 2: R4 from -75 to 75 deg
DRAG_STEP_DEG = 1.5  # per drag move: three of the slider's 0.5 deg steps

# Element: the box to fill. Fills it the way typing does (React reads the native value on
# 'input'); resolves with the ms (page clock) until the readout shows `expected`.
TYPE_AND_WAIT_JS = """
async (input, [readout, value, expected, timeoutMs]) => {
  const setter = Object.getOwnPropertyDescriptor(HTMLInputElement.prototype, 'value').set;
  const done = () => document.querySelector(`[data-testid="${readout}"]`)?.textContent === expected;
  return await new Promise((resolve, reject) => {
    const obs = new MutationObserver(() => {
      if (!done()) return;
      const t1 = performance.now();
      obs.disconnect();
      clearTimeout(timer);
      resolve(t1 - t0);
    });
    const timer = setTimeout(() => { obs.disconnect(); reject(new Error('no readout')); },
                             timeoutMs);
    obs.observe(document.body,
                {subtree: true, childList: true, characterData: true, attributes: true});
    const t0 = performance.now();
    input.focus();
    setter.call(input, String(value));
    input.dispatchEvent(new Event('input', {bubbles: true}));
  });
}
"""

# Starts recording pointer moves and readout changes (page clock) in window.__lat.
RECORD_JS = """
(readout) => {
  const rec = {moves: [], changes: [], texts: [], last: null};
  const text = () => document.querySelector(`[data-testid="${readout}"]`)?.textContent ?? null;
  rec.last = text();
  rec.onMove = (e) => rec.moves.push(performance.now());
  window.addEventListener('pointermove', rec.onMove, true);
  rec.obs = new MutationObserver(() => {
    const t = text();
    if (t !== rec.last) { rec.last = t; rec.changes.push(performance.now()); rec.texts.push(t); }
  });
  rec.obs.observe(document.body,
                  {subtree: true, childList: true, characterData: true, attributes: true});
  window.__lat = rec;
}
"""

STOP_JS = """
() => {
  const r = window.__lat;
  r.obs.disconnect();
  window.removeEventListener('pointermove', r.onMove, true);
  return {moves: r.moves, changes: r.changes, texts: r.texts};
}
"""


# ---- the bare app ------------------------------------------------------------------------------
def readout_html(dtheta4_deg: float, design: Design) -> str:
    ev = evaluate(design, np.radians([0, 0, 0, 0, dtheta4_deg, 0]))
    return f'<span data-testid="{READOUT}">{num(float(ev.holding[0, 4] * 1e3))}</span> N·mm'


def serve_bare(port: int) -> None:
    """A bare viser app: one slider and one HTML readout of R4's holding torque."""
    import viser

    design = Design.paper()
    server = viser.ViserServer(host="127.0.0.1", port=port, verbose=False)
    slider = server.gui.add_slider(
        R4_LABEL, min=float(design.dtheta_min_deg[4]), max=float(design.dtheta_max_deg[4]),
        step=0.5, initial_value=0.0,
    )  # fmt: skip
    out = server.gui.add_html(readout_html(0.0, design))

    @slider.on_update
    def _(_event) -> None:
        out.content = readout_html(float(slider.value), design)

    print("bare ready", flush=True)
    while True:
        time.sleep(3600)


# ---- processes -----------------------------------------------------------------------------------
def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start(cmd: list[str], ready: str) -> subprocess.Popen:
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen(
        cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
    )
    assert proc.stdout is not None
    for text in proc.stdout:
        if text.startswith(ready):
            return proc
    raise RuntimeError(f"{cmd} exited before it was ready")


# ---- what the page receives ----------------------------------------------------------------------
@dataclass
class Wire:
    """Websocket frames the page received, decoded (viser 1.1.1's wire format)."""

    frames: list[tuple[int, list[dict]]] = field(default_factory=list)  # (bytes, messages)

    def on_frame(self, payload: bytes | str) -> None:
        if isinstance(payload, str):
            return
        self.frames.append((len(payload), decode(payload)))

    def mark(self) -> int:
        return len(self.frames)

    def since(self, mark: int) -> tuple[int, int, int, int]:
        """(frames, bytes, GUI update messages, of which HTML content) since ``mark``."""
        got = self.frames[mark:]
        msgs = [m for _, ms in got for m in ms]
        gui = [m for m in msgs if m.get("type") == "GuiUpdateMessage"]
        html = [m for m in gui if "content" in m.get("updates", {})]
        return len(got), sum(n for n, _ in got), len(gui), len(html)


def decode(payload: bytes) -> list[dict]:
    import msgspec
    import zstandard

    n_inner = int.from_bytes(payload[0:8], "little")
    n_comp = int.from_bytes(payload[8:16], "little")
    inner = zstandard.ZstdDecompressor().decompress(payload[16 : 16 + n_comp], n_inner)
    return list(msgspec.msgpack.decode(inner).get("messages", ()))


# ---- one page ------------------------------------------------------------------------------------
def _row(label: str) -> str:
    return (
        f'//label[normalize-space(.)="{label}"]'
        "/ancestor::div[contains(@class,'mantine-Flex-root')][1]/parent::div"
    )


@dataclass
class Figures:
    typed_ms: list[float] = field(default_factory=list)
    drag_last_ms: list[float] = field(default_factory=list)
    drag_changes: list[tuple[int, int]] = field(default_factory=list)  # (changes, moves)
    per_change: list[tuple[int, int, int, int]] = field(default_factory=list)


def open_page(browser, url: str, wire: Wire, exo: bool):
    page = browser.new_page(viewport={"width": 1280, "height": 800}, device_scale_factor=1)
    page.add_init_script(CLOSE_SOFTWARE_NOTICE_JS)
    page.on("websocket", lambda ws: ws.on("framereceived", wire.on_frame))
    page.goto(url, timeout=60_000)
    page.wait_for_selector(f'[data-testid="{READOUT}"]', state="attached", timeout=60_000)
    if exo:  # the bare app's empty scene draws a flat background: its canvas is enough
        wait_canvas_drawn(page)
    else:
        page.wait_for_selector("canvas[data-engine]", state="attached", timeout=60_000)
    page.wait_for_timeout(1500)  # the start-up's last frames
    return page


def typed_box(page, exo: bool):
    row = _row(R4_LABEL)
    if exo:  # the typed box laid over the slider: the text box in the row before the slider's
        return page.locator(
            f"xpath={row}/preceding-sibling::div[1]//input[contains(@class,'TextInput-input')]"
        )
    return page.locator(f"xpath={row}//input[contains(@class,'NumberInput-input')]")


def measure_typed(page, exo: bool, wire: Wire, values: list[float], out: Figures) -> None:
    design = Design.paper()
    box = typed_box(page, exo)
    for v in values:
        expected = num(float(evaluate(design, np.radians([0, 0, 0, 0, v, 0])).holding[0, 4] * 1e3))
        mark = wire.mark()
        try:
            ms = box.evaluate(TYPE_AND_WAIT_JS, [READOUT, f"{v:g}", expected, 10_000])
        except Exception as exc:  # playwright's Error: say what the page shows
            shown = page.locator(f'[data-testid="{READOUT}"]').first.text_content()
            raise RuntimeError(f"{v:g} typed: readout {shown!r}, expected {expected!r}") from exc
        page.wait_for_timeout(250)  # the rest of the change's frames, and a quiet page
        out.typed_ms.append(ms)
        out.per_change.append(wire.since(mark))
    page.locator("body").click(position={"x": 1270, "y": 790})  # leave the box


def measure_drag(page, moves: int, out: Figures) -> None:
    thumb = page.locator(f"xpath={_row(R4_LABEL)}//div[contains(@class,'mantine-Slider-thumb')]")
    track = page.locator(f"xpath={_row(R4_LABEL)}//div[contains(@class,'mantine-Slider-root')]")
    box, track_box = thumb.bounding_box(), track.bounding_box()
    assert box is not None and track_box is not None
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    # DRAG_STEP_DEG per move on either slider (their widths differ): each move a new value
    dx = track_box["width"] * DRAG_STEP_DEG / R4_SPAN_DEG
    page.mouse.move(x, y)
    page.mouse.down()
    page.wait_for_timeout(300)  # the press's own change, before the record starts
    page.evaluate(RECORD_JS, READOUT)
    for k in range(1, moves + 1):
        page.mouse.move(x + dx * k, y)
        page.wait_for_timeout(16)
    page.mouse.up()
    page.wait_for_timeout(2000)  # every change the drag will give
    rec = page.evaluate(STOP_JS)
    last_move = rec["moves"][-1] if rec["moves"] else float("nan")
    after = [t for t in rec["changes"] if t >= rec["moves"][0]] if rec["moves"] else []
    out.drag_changes.append((len(after), len(rec["moves"])))
    out.drag_last_ms.append((after[-1] - last_move) if after else float("nan"))


def run_app(browser, url: str, exo: bool, args, out: Figures, seed: int) -> None:
    wire = Wire()
    page = open_page(browser, url, wire, exo)
    try:
        rng = np.random.default_rng(seed)
        # R4 from -10 deg up: with R5 at 0, below about -16 deg the wearer's elbow stops it
        warm = [float(v) for v in np.round(rng.uniform(-10, 60, 3) * 2) / 2]
        measure_typed(page, exo, wire, warm, Figures())  # first frames compile shaders
        values = [-10.0 + 1.5 * k for k in range(args.changes)]
        rng.shuffle(values)
        measure_typed(page, exo, wire, [float(v) for v in values], out)
        for d in range(args.drags):
            measure_typed(page, exo, wire, [-10.0 if d % 2 == 0 else -9.0], Figures())
            measure_drag(page, args.moves, out)
    finally:
        page.close()


# ---- the table -----------------------------------------------------------------------------------
def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for text in Path("/proc/cpuinfo").read_text().splitlines():
            if text.startswith("model name"):
                cpu = text.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} CPUs, {platform.system()} {platform.release()}"


def p95(values: list[float]) -> float:
    return float(np.percentile(np.asarray(values), 95))


def table(bare: Figures, exo: Figures) -> None:
    def cols(f: Figures, kind: str) -> list[str]:
        v = f.typed_ms if kind == "typed" else f.drag_last_ms
        v = [x for x in v if np.isfinite(x)] or [float("nan")]
        return [f"{statistics.median(v):7.0f}", f"{p95(v):7.0f}", f"{max(v):7.0f}"]

    head = f"{'':<30} {'median':>7} {'p95':>7} {'worst':>7}   (ms, page clock)"
    print(head)
    for kind, what in (("typed", "typed value -> readout"), ("drag", "drag: last move -> last")):
        for name, f in (("bare viser", bare), ("ExoProto", exo)):
            print(f"{name + ', ' + what:<30} " + " ".join(cols(f, kind)))
    ratio_t = p95(exo.typed_ms) / p95(bare.typed_ms)
    finite = [x for x in exo.drag_last_ms if np.isfinite(x)]
    bare_finite = [x for x in bare.drag_last_ms if np.isfinite(x)]
    ratio_d = p95(finite) / p95(bare_finite) if finite and bare_finite else float("nan")
    print(f"p95 ratio ExoProto / bare: typed {ratio_t:.2f}, drag {ratio_d:.2f} (target <= 1.5)")
    print("drag readout changes per drag (changes/moves):")
    for name, f in (("bare viser", bare), ("ExoProto", exo)):
        print(f"  {name:<12} " + " ".join(f"{c}/{m}" for c, m in f.drag_changes))
    print("per typed change, received by the page (median):")
    print(f"  {'':<12} {'frames':>6} {'bytes':>7} {'GUI msgs':>8} {'of which HTML':>13}")
    for name, f in (("bare viser", bare), ("ExoProto", exo)):
        a = np.asarray(f.per_change, dtype=float)
        med = np.median(a, axis=0)
        print(f"  {name:<12} {med[0]:6.0f} {med[1]:7.0f} {med[2]:8.0f} {med[3]:13.0f}")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--changes", type=int, default=40, help="typed changes per app")
    parser.add_argument("--drags", type=int, default=8, help="drags per app")
    parser.add_argument("--moves", type=int, default=30, help="moves per drag")
    parser.add_argument("--bare-server", type=int, help=argparse.SUPPRESS)  # the bare app's process
    args = parser.parse_args(argv)
    if args.bare_server:
        serve_bare(args.bare_server)
        return

    import viser

    bare_port, exo_port = free_port(), free_port()
    bare_proc = start(
        [sys.executable, __file__, "--bare-server", str(bare_port)], ready="bare ready"
    )
    exo_proc = start([sys.executable, "-m", "app", "--port", str(exo_port)], ready="ExoProto ready")
    bare, exo = Figures(), Figures()
    try:
        with chromium() as browser:
            print(f"machine: {machine()}")
            print(
                f"Chromium {browser.version} headless, software WebGL (SwiftShader), 1280x800; "
                f"viser {viser.__version__}; Python {platform.python_version()}"
            )
            print(f"{args.changes} typed changes, {args.drags} drags of {args.moves} moves per app")
            half = argparse.Namespace(**{**vars(args), "changes": args.changes // 2})
            half.drags = max(1, args.drags // 2)
            for rnd in range(2):  # bare, ExoProto, bare, ExoProto: the same machine's moods
                run_app(browser, f"http://127.0.0.1:{bare_port}", False, half, bare, rnd)
                run_app(browser, f"http://127.0.0.1:{exo_port}", True, half, exo, rnd)
            table(bare, exo)
    finally:
        for proc in (bare_proc, exo_proc):
            proc.terminate()
            proc.wait(timeout=10)


if __name__ == "__main__":
    main()
