"""Benchmark of the browser prototype (issue 4, "Targets"). A script, not a timed test.

Prints, in one run:
1. server-side work per slider event: ``PrototypeApp.apply`` for joint changes (model, readout
   HTML, URDF pose, springs), median and p95, with no browser and with one browser connected,
   and where the time goes (model / readouts / scene);
2. end to end in headless Chromium: a joint's number box is changed in the page until the page
   shows the new readout (a MutationObserver on the torque cell, timed in the page; then the
   next animation frame, i.e. painted), median and p95 over ``--changes`` changes, with the 3D
   view at full size and shrunk to a few pixels (which shows what software WebGL costs);
3. workspace of 100k points: computed + coloured + sent (server side), and until the page has
   it (the legend, written after the point cloud, appears);
4. start-up to ready: ``python -m app`` in a subprocess until it prints its URL, and until a
   browser page shows the ready signal.

Targets (issue 4, 11): server median < 5 ms per event, <= 1.5 ms per joint event, IK solve
per gizmo event <= 5 ms; end to end median < 50 ms, p95 < 100 ms; workspace
100k < 0.5 s; start-up to ready < 3 s.

Run: .venv/bin/python benchmarks/bench_ui.py [--changes 50] [--events 300]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import socket
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from app import Design, evaluate  # noqa: E402
from app.ui.panels.workspace import WorkspaceView  # noqa: E402
from app.ui.readouts import live as readouts  # noqa: E402
from app.ui.readouts.common import num  # noqa: E402
from app.ui.screenshot import (  # noqa: E402
    chromium,
    open_app,
    revision,
    show_tab,
    wait_canvas_drawn,
    wait_ready,
)
from app.ui.server import PrototypeApp, serve  # noqa: E402

JOINT_LABEL_R4 = "Δθ4 R4 · shoulder, flexion, °"

# Sets a joint's typed box the way typing does (React reads the native value on 'input'), then
# resolves with [ms until the cell shows `expected` and the revision moved, ms until the next
# animation frame after that], both timed in the page.
CHANGE_AND_WAIT_JS = """
async ([label, value, r0, cellId, expected, timeoutMs]) => {
  const lab = [...document.querySelectorAll('label')].find(l => l.textContent.trim() === label);
  // the typed box laid over the slider (the row before the slider's: app/ui/number_field.py);
  // the slider's own number box is hidden
  const row = lab.closest('.mantine-Flex-root').parentElement;
  const input = row.previousElementSibling.querySelector('input.mantine-TextInput-input');
  const setter = Object.getOwnPropertyDescriptor(HTMLInputElement.prototype, 'value').set;
  const done = () => {
    const st = document.querySelector('[data-testid="status"]');
    const c = document.querySelector(`[data-testid="${cellId}"]`);
    return st && +st.dataset.revision > r0 && c && c.textContent === expected;
  };
  return await new Promise((resolve, reject) => {
    const t0 = performance.now();
    const obs = new MutationObserver(() => {
      if (!done()) return;
      const t1 = performance.now();
      obs.disconnect();
      clearTimeout(timer);
      requestAnimationFrame(() => resolve([t1 - t0, performance.now() - t0]));
    });
    const timer = setTimeout(() => { obs.disconnect(); reject(new Error('no readout')); },
                             timeoutMs);
    obs.observe(document.body,
                {subtree: true, childList: true, characterData: true, attributes: true});
    setter.call(input, String(value));
    input.dispatchEvent(new Event('input', {bubbles: true}));
  });
}
"""


def pct(values: list[float], q: float) -> float:
    return float(np.percentile(np.asarray(values), q))


def line(name: str, values_ms: list[float], target: str = "") -> None:
    med, p95 = statistics.median(values_ms), pct(values_ms, 95)
    tail = f"   {target}" if target else ""
    print(
        f"  {name:<52} median {med:8.1f} ms  p95 {p95:8.1f} ms  max {max(values_ms):8.1f} ms"
        f"  (n={len(values_ms)}){tail}"
    )


def start_app(design: Design) -> tuple[object, PrototypeApp]:
    with contextlib.redirect_stdout(io.StringIO()):
        return serve(design, host="127.0.0.1", port=0, block=False)


def stop_app(server, app: PrototypeApp) -> None:
    app.close()


def joint_values(n: int, seed: int = 0) -> list[tuple[int, float]]:
    """(joint, value in degrees) pairs within Table 2's ranges, each a real change."""
    d = Design.paper()
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        i = int(rng.integers(0, 6))
        out.append((i, float(np.round(rng.uniform(d.dtheta_min_deg[i], d.dtheta_max_deg[i]), 1))))
    return out


# ---- 1. server side --------------------------------------------------------------------------
def bench_server(app: PrototypeApp, events: int) -> list[float]:
    times = []
    for i, v in joint_values(events):
        t0 = time.perf_counter()
        app.apply(lambda s, i=i, v=v: s.with_joint(i, v))
        times.append((time.perf_counter() - t0) * 1e3)
    return times


def breakdown(app: PrototypeApp, events: int) -> dict[str, list[float]]:
    """Where one event's time goes, by calling the same steps as ``_refresh`` one by one."""
    parts: dict[str, list[float]] = {"model (evaluate)": [], "readout HTML": [], "scene pose": []}
    for i, v in joint_values(events, seed=1):
        s = app.state.with_joint(i, v)
        t0 = time.perf_counter()
        ev = s.evaluation()
        t1 = time.perf_counter()
        readouts.torque_table(ev, app.catalogue)
        readouts.spring_table(ev)
        readouts.summary_line(ev)
        t2 = time.perf_counter()
        with app.lock:
            app.scene.set_pose(s.design, ev, (i,))
        t3 = time.perf_counter()
        parts["model (evaluate)"].append((t1 - t0) * 1e3)
        parts["readout HTML"].append((t2 - t1) * 1e3)
        parts["scene pose"].append((t3 - t2) * 1e3)
    return parts


def bench_gizmo(app: PrototypeApp, events: int) -> tuple[list[float], list[float]]:
    """Server work per hand-gizmo event (``HandGizmo.drag_to``: IK from the current pose, then
    the same update as a slider), and of that the IK solve, ms. The targets follow a circle of
    8 cm radius through the hand's reachable space, 2 mm apart, as a drag does."""
    app.apply(lambda s: s.with_pose((0, -10, 20, 15, -30, -60)), sync="joints")
    centre = app.scene.to_world(app.state.evaluation().Q[0])
    total, solve = [], []
    for k in range(events):
        a = 2 * np.pi * k / 250
        target = centre + 0.08 * np.array([np.cos(a) - 1, 0.0, np.sin(a)])
        t0 = time.perf_counter()
        app.hand.drag_to(target)
        total.append((time.perf_counter() - t0) * 1e3)
        solve.append(app.hand.last_solve_ms)
    return total, solve


# ---- 2. end to end ---------------------------------------------------------------------------
def bench_end_to_end(page, changes: int) -> tuple[list[float], list[float]]:
    design = Design.paper()
    dom, painted = [], []
    # R4, distinct, within [-75, 75] and wearable with R5 at 0 (below about -16 deg the elbow
    # would straighten past straight: the joint stops there)
    values = [-10.0 + 1.5 * (k % 56) for k in range(changes)]
    for v in values:
        dtheta = np.radians([0, 0, 0, 0, v, 0])
        expected = num(float(evaluate(design, dtheta).holding[0, 4] * 1e3))
        r0 = revision(page)
        t_dom, t_paint = page.evaluate(
            CHANGE_AND_WAIT_JS, [JOINT_LABEL_R4, v, r0, "holding-R4", expected, 10_000]
        )
        dom.append(t_dom)
        painted.append(t_paint)
    return dom, painted


# ---- 3. workspace ----------------------------------------------------------------------------
def bench_workspace(app: PrototypeApp, page, repeats: int) -> tuple[list[float], list[float]]:
    server_ms, page_ms = [], []
    show_tab(page, "Workspace")  # the legend is only in the page while its tab is open
    view = app.page().part(WorkspaceView)  # the cloud is the page's own
    view.h_n.value = "100000"
    for _ in range(repeats):
        app.workspace.forget_samples()  # time the sampling too, not the shared cache
        view.h_show.value = False
        page.wait_for_selector('[data-testid="ws-legend"]', state="detached", timeout=30_000)
        t0 = time.perf_counter()
        view.h_show.value = True  # fires the callback here: sample, colour, send
        t1 = time.perf_counter()
        page.wait_for_selector('[data-testid="ws-legend"]', state="attached", timeout=60_000)
        t2 = time.perf_counter()
        server_ms.append((t1 - t0) * 1e3)
        page_ms.append((t2 - t0) * 1e3)
    return server_ms, page_ms


# ---- 4. start-up -----------------------------------------------------------------------------
def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def bench_startup(browser, repeats: int) -> tuple[list[float], list[float], list[float]]:
    up, ready, drawn = [], [], []
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    for _ in range(repeats):
        port = free_port()
        t0 = time.perf_counter()
        proc = subprocess.Popen(
            [sys.executable, "-m", "app", "--port", str(port)],
            cwd=ROOT,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        try:
            assert proc.stdout is not None
            for text in proc.stdout:
                if text.startswith("ExoProto ready"):
                    break
            else:
                raise RuntimeError("the app exited before it was ready")
            t1 = time.perf_counter()
            page = browser.new_page(viewport={"width": 1280, "height": 800})
            page.goto(f"http://127.0.0.1:{port}")
            wait_ready(page)
            t2 = time.perf_counter()
            wait_canvas_drawn(page)
            t3 = time.perf_counter()
            page.close()
        finally:
            proc.terminate()
            proc.wait(timeout=10)
        up.append((t1 - t0) * 1e3)
        ready.append((t2 - t0) * 1e3)
        drawn.append((t3 - t0) * 1e3)
    return up, ready, drawn


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--events", type=int, default=300, help="server-side joint events")
    parser.add_argument("--changes", type=int, default=50, help="end-to-end changes per run")
    parser.add_argument("--workspace-repeats", type=int, default=3)
    parser.add_argument("--startup-repeats", type=int, default=3)
    parser.add_argument(
        "--server-only", action="store_true", help="only the server-side figures (no browser)"
    )
    args = parser.parse_args(argv)
    design = Design.paper()
    print(f"ExoProto UI benchmark; {os.cpu_count()} CPUs; Chromium via SwiftShader (no GPU)")

    print("1. server-side work per joint slider event (PrototypeApp.apply)")
    server, app = start_app(design)
    bench_server(app, 20)  # warm-up
    line("no browser connected", bench_server(app, args.events), "target median <= 1.5 ms")
    for name, ms in breakdown(app, args.events).items():
        line(f"  of which {name}", ms)
    total, solve = bench_gizmo(app, args.events)
    line("per hand-gizmo event (IK + update)", total, "target median <= 5 ms")
    line("  of which the IK solve", solve)
    stop_app(server, app)
    if args.server_only:
        return

    with chromium() as browser:
        print("1b/2. with one headless Chromium page connected, full 3D view")
        server, app = start_app(design)
        page = open_app(browser, f"http://127.0.0.1:{server.get_port()}", 1280, 800)
        line("server: apply per joint event", bench_server(app, args.events), "target < 5 ms")
        page.close()
        stop_app(server, app)
        for scene in (True, False):
            server, app = start_app(design)
            url = f"http://127.0.0.1:{server.get_port()}"
            # viser's own adaptive render resolution, as a user gets it
            page = open_app(browser, url, 1280, 800, scene=scene, fixed_dpr=False)
            bench_end_to_end(page, 5)  # warm-up: first frames compile shaders
            dom, painted = bench_end_to_end(page, args.changes)
            what = "full 3D view" if scene else "3D view shrunk to 48x32 px"
            line(f"end to end, readout in DOM ({what})", dom, "target median < 50, p95 < 100")
            line(f"end to end, + next frame ({what})", painted)
            page.close()
            stop_app(server, app)

        print("3. workspace of 100k points (computed, coloured, sent; page has it)")
        server, app = start_app(design)
        page = open_app(browser, f"http://127.0.0.1:{server.get_port()}", 1280, 800)
        server_ms, page_ms = bench_workspace(app, page, args.workspace_repeats)
        line("server: sample + evaluate + colour + send", server_ms, "target < 500 ms")
        line("until the page has the cloud and legend", page_ms)
        page.close()
        stop_app(server, app)

        print("4. start-up: `python -m app` in a subprocess")
        up, ready, drawn = bench_startup(browser, args.startup_repeats)
        line("process start -> URL printed (server ready)", up, "target < 3 s")
        line("process start -> page shows data-ready=1", ready)
        line("process start -> page's 3D view drawn", drawn)


if __name__ == "__main__":
    main()
