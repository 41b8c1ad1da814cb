"""``python -m app screenshot``: the browser prototype rendered to a PNG in headless Chromium.

Starts the app in this process on a free 127.0.0.1 port, opens it in Debian's Chromium (software
WebGL through SwiftShader; no browser is downloaded), waits for the app's ready signal and a
drawn canvas, closes the software-rendering notice, waits for two identical frames, writes the
PNG and stops everything.

The browser plumbing here (flags, waits, settled screenshots) is shared with ``tests/browser``
and ``benchmarks/``, so that the tests and the pictures in the docs see the same page.
Playwright is imported only when a browser is started (it is a test/tool dependency).
"""

from __future__ import annotations

import contextlib
import io
import math
import re
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from app.core.errors import ExoProtoError
from app.design.design import Design
from app.ui.page_scripts import CANVAS_DRAWN_JS, CLOSE_SOFTWARE_NOTICE_JS, SMALL_SCENE_JS

if TYPE_CHECKING:  # playwright is optional at run time
    from playwright.sync_api import Browser, Page

CHROMIUM = Path("/usr/bin/chromium")
# Flags that work on machines without a GPU or network (see shared/notes/browser-tests.md).
CHROMIUM_ARGS = (
    "--headless",
    "--no-sandbox",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--use-gl=angle",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-gpu-compositing",  # software compositor: first screenshot ~1 s instead of 3-5 s
    "--hide-scrollbars",
    "--force-color-profile=srgb",
)
READY_SELECTOR = 'body:has([data-testid="page-ready"]) [data-testid="status"][data-ready="1"]'


class ScreenshotError(ExoProtoError):
    """Why a picture could not be made; one line, meant for the user."""


# ---- the browser -----------------------------------------------------------------------------
def require_chromium() -> None:
    """Raise ScreenshotError, saying how to install it, when a browser cannot be driven."""
    if not CHROMIUM.exists():
        raise ScreenshotError(
            f"{CHROMIUM} not found: install Debian's Chromium with `sudo apt-get install "
            "chromium` (no browser download is needed)"
        )
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError as exc:
        raise ScreenshotError(
            "the playwright package is missing: `.venv/bin/pip install playwright` "
            "(do not run `playwright install`; Debian's Chromium is used)"
        ) from exc


@contextlib.contextmanager
def chromium() -> Iterator[Browser]:
    """Debian's headless Chromium through playwright; closed on exit."""
    require_chromium()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        try:
            browser = p.chromium.launch(executable_path=str(CHROMIUM), args=list(CHROMIUM_ARGS))
        except Exception as exc:  # playwright raises its own Error type
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise ScreenshotError(f"could not start {CHROMIUM}: {first}") from exc
        try:
            yield browser
        finally:
            browser.close()


def open_app(
    browser: Browser,
    url: str,
    width: int = 1280,
    height: int = 800,
    timeout_s: float = 60.0,
    scene: bool = True,
    fixed_dpr: bool = True,
) -> Page:
    """A new page on ``url`` at a fixed viewport, once the app is ready and the scene drawn.

    ``fixed_dpr`` pins viser's render resolution (``?fixedDpr=1``): by default viser lowers it
    when frames are slow, so a picture would depend on how busy the machine was.

    With ``scene=False`` the 3D view is shrunk to a few pixels and not waited for: software
    WebGL spends 0.3-0.5 s of the page's main thread per changed frame at 1280x800, which tests
    of the panel's numbers do not need.
    """
    from playwright.sync_api import TimeoutError as PlaywrightTimeout

    if fixed_dpr:
        url = url + ("&" if "?" in url else "?") + "fixedDpr=1"
    # Seen rarely in long browser-test sessions: a new page's software WebGL canvas never draws
    # (60 s of a blank canvas), while the same page opened again draws at once. One retry with
    # a fresh page, each attempt with half the time.
    attempts = 2 if scene else 1
    for attempt in range(1, attempts + 1):
        page = browser.new_page(viewport={"width": width, "height": height}, device_scale_factor=1)
        page.add_init_script(CLOSE_SOFTWARE_NOTICE_JS)
        if not scene:
            page.add_init_script(SMALL_SCENE_JS)
        page.goto(url, timeout=timeout_s * 1e3)
        wait_ready(page, timeout_s)
        if not scene:
            break
        try:
            wait_canvas_drawn(page, timeout_s / attempts)
            break
        except PlaywrightTimeout:
            page.close()
            if attempt == attempts:
                raise
    return page


def wait_ready(page: Page, timeout_s: float = 60.0) -> None:
    """Wait for the app's ready signal (the status's ``data-ready="1"``) and the page's marker."""
    page.wait_for_selector(READY_SELECTOR, state="attached", timeout=timeout_s * 1e3)


def wait_canvas_drawn(page: Page, timeout_s: float = 60.0) -> None:
    page.wait_for_function(CANVAS_DRAWN_JS, timeout=timeout_s * 1e3, polling=100)


def wait_demo(page: Page, timeout_s: float = 30.0) -> None:
    """Wait until the page shows demo mode (``?demo=1`` ticks the switch after loading) with
    its muscles' figure, where the model is installed (it loads in the background)."""
    page.wait_for_selector('[data-testid="demo-figures"]', state="visible", timeout=timeout_s * 1e3)
    page.wait_for_function(
        '() => !document.querySelector(\'[data-testid="demo-muscles"][data-pct=""]\')',
        timeout=timeout_s * 1e3,
    )


def wait_relief(app, page: Page, selector: str, timeout_s: float = 60.0) -> None:
    """Wait for the shoulder relief map's job (app/ui/panels/relief.py) and for ``selector``
    (its legend, or demo mode's sentence) to show it (``data-state="ready"``)."""
    app.workspace.relief.wait(timeout_s)
    page.wait_for_selector(f'{selector}[data-state="ready"]', state="attached",
                           timeout=timeout_s * 1e3)  # fmt: skip


def revision(page: Page) -> int:
    """The app's state revision, as the page shows it."""
    return int(page.get_attribute('[data-testid="status"]', "data-revision") or -1)


def wait_revision_above(page: Page, rev: int, timeout_s: float = 10.0) -> int:
    """Wait until the page shows a state revision greater than ``rev``; returns it."""
    page.wait_for_function(
        "r => +(document.querySelector('[data-testid=\"status\"]')?.dataset.revision ?? -1) > r",
        arg=rev,
        timeout=timeout_s * 1e3,
        polling=20,
    )
    return revision(page)


def show_tab(page: Page, name: str) -> None:
    """Open one of the panel's tabs (Pose, Springs, ...)."""
    tab = page.get_by_role("tab", name=name, exact=True)
    if tab.count() != 1:
        tabs = [t.strip() for t in page.get_by_role("tab").all_inner_texts()]
        raise ScreenshotError(f"tab {name!r} not found: the panel has {', '.join(tabs)}")
    tab.click()
    page.wait_for_function(
        "n => [...document.querySelectorAll('[role=tab]')].some("
        "t => t.textContent.trim() === n && t.getAttribute('aria-selected') === 'true')",
        arg=name,
    )


def png_to_array(png: bytes) -> np.ndarray:
    """(H, W, 3) uint8 RGB from PNG bytes."""
    from PIL import Image

    with Image.open(io.BytesIO(png)) as im:
        return np.asarray(im.convert("RGB"))


def settled_screenshot(page: Page, tries: int = 40, **kwargs) -> bytes:
    """A screenshot once two consecutive frames are identical (animations, late meshes and the
    closing notice have finished). Keyword arguments go to ``page.screenshot``."""
    page.mouse.move(0, 0)  # no hover highlight on the panel
    # The panel's scrollbar fades in for a second whenever its content changes height: hide it,
    # or a picture depends on when it was taken.
    page.evaluate(
        """() => { if (document.getElementById('exo-no-scrollbars')) return;
        const s = document.createElement('style'); s.id = 'exo-no-scrollbars';
        s.textContent = '.mantine-ScrollArea-scrollbar, .mantine-ScrollArea-corner '
          + '{ visibility: hidden !important; }';
        document.head.appendChild(s); }"""
    )
    page.evaluate("() => document.activeElement && document.activeElement.blur()")
    page.wait_for_function(
        "() => ![...document.querySelectorAll('.mantine-Notification-root')]"
        ".some(n => n.textContent.includes('Software WebGL'))",
        timeout=15_000,
    )
    last = page.screenshot(animations="disabled", **kwargs)
    for _ in range(tries):
        shot = page.screenshot(animations="disabled", **kwargs)
        if shot == last or _same(png_to_array(shot), png_to_array(last)):
            return shot
        last = shot
    raise ScreenshotError(f"the page did not settle after {tries} screenshots")


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and int(np.count_nonzero(np.abs(a.astype(int) - b).max(-1) > 8)) == 0


# ---- views -----------------------------------------------------------------------------------
@dataclass(frozen=True)
class View:
    """Camera offset from the look-at point (world frame: x forward, y left, z up), m."""

    offset_m: tuple[float, float, float]
    fov_deg: float = 45.0


VIEWS = {
    # the app's default: the wearer's right side from the front, slightly above
    "front": View((2.6, -0.55, 0.35)),
    "side": View((0.05, -2.6, 0.3)),  # from the wearer's right, where the device is
    "top": View((0.3, 0.0, 2.7)),  # from above, slightly in front: the chest at the bottom
}


def set_view(server, view: str) -> None:
    """Point ``server.initial_camera`` at the shoulder from ``view``; before a browser connects."""
    if view not in VIEWS:
        raise ScreenshotError(f"--view {view!r} is unknown: expected one of {', '.join(VIEWS)}")
    v = VIEWS[view]
    target = np.asarray(server.initial_camera.look_at, dtype=float)
    server.initial_camera.position = target + np.asarray(v.offset_m)
    server.initial_camera.fov = math.radians(v.fov_deg)


# ---- the command -----------------------------------------------------------------------------
@dataclass(frozen=True)
class Shot:
    """What to show. dtheta_deg: (6,) joint increments, degrees; settings: design fields set
    through the app's own sliders (so that an invalid value shows the app's message)."""

    dtheta_deg: Sequence[float] | None = None
    view: str | None = None  # None: the app's default camera
    workspace: bool = False
    relief: bool = False  # the workspace cloud coloured by shoulder relief, its map worked out
    tab: str = "Pose"
    movement_time_s: float | None = None
    movement_duration_s: float | None = None  # Mov 1-3 re-timed (the app's Duration slider)
    movement_profile: str | None = None  # "linear" or "minimum-jerk" (the Speed profile)
    settings: tuple[tuple[str, float], ...] = ()
    width: int = 1280
    height: int = 800
    demo: bool = False  # open the page as ?demo=1 (demo mode)
    compare: bool = False  # keep the design as A first, then apply ``settings`` (A/B view)
    study: str | None = None  # "map", "pareto" or "population": run that part of the Study tab
    optimise: bool = False  # run the Design tools tab's spring optimiser and apply its result
    scroll_to: str | None = None  # a panel text (e.g. a chart's title) scrolled to the top


def render(out: Path, design: Design, shot: Shot, timeout_s: float = 60.0) -> Path:
    """Start the app, show ``shot``, write the PNG to ``out``, stop everything."""
    from app.ui.handles import set_value
    from app.ui.panels.workspace import RELIEF_COLOURING
    from app.ui.panels.workspace import WorkspaceView as ws_view
    from app.ui.server import serve

    if not (200 <= shot.width <= 4000 and 200 <= shot.height <= 4000):
        raise ScreenshotError(
            f"--width {shot.width} --height {shot.height}: expected 200..4000 pixels each"
        )
    out = Path(out)
    if out.suffix.lower() != ".png":
        raise ScreenshotError(f"--out {out} must end in .png")
    if shot.view is not None and shot.view not in VIEWS:
        raise ScreenshotError(
            f"--view {shot.view!r} is unknown: expected one of {', '.join(VIEWS)}"
        )
    _timing_labels(shot)  # refuse a bad --duration / --profile before starting anything
    require_chromium()
    out.parent.mkdir(parents=True, exist_ok=True)
    with contextlib.redirect_stdout(io.StringIO()):  # viser's banner; the URL is not for users
        server, app = serve(design, host="127.0.0.1", port=0, block=False)
    try:
        apply_shot(app, shot)
        app.wearer.wait(timeout_s)  # the Wearer tab and the cuffs show the pose
        if shot.view is not None:
            set_view(server, shot.view)
        from playwright.sync_api import TimeoutError as PlaywrightTimeout

        with chromium() as browser:
            url = f"http://127.0.0.1:{server.get_port()}/" + ("?demo=1" if shot.demo else "")
            try:
                page = open_app(browser, url, shot.width, shot.height, timeout_s)
                if shot.workspace or shot.relief:  # the cloud is the page's own
                    set_value(app.page().part(ws_view).h_show, True)
                if shot.demo:
                    wait_demo(page, timeout_s)
                    wait_relief(app, page, '[data-testid="demo-overhead"]', timeout_s)
                else:
                    show_tab(page, shot.tab)
                    if shot.relief:  # its map's job starts here: the picture waits for it
                        set_value(app.page().part(ws_view).h_colour, RELIEF_COLOURING)
                        wait_relief(app, page, '[data-testid="relief-legend"]', timeout_s)
                    _scroll_to_focus(page, shot)
                out.write_bytes(settled_screenshot(page))
            except PlaywrightTimeout as exc:
                first = str(exc).strip().splitlines()[0] if str(exc).strip() else "timeout"
                raise ScreenshotError(
                    f"the page was not ready in time ({first}); on a busy machine, try again"
                ) from exc
    finally:
        app.close()
    return out


def apply_shot(app, shot: Shot) -> None:
    """Set the app's controls from Python, as a browser change would (callbacks fire)."""
    if shot.compare:  # the design as given is A; the settings below make B
        app.apply(lambda s: s.with_a(True))
    fields = {**app.springs.h_fields, **app.body.h_fields, **app.device.h_fields}
    for key, value in shot.settings:
        handle = fields.get(key)
        if handle is None:
            raise ScreenshotError(
                f"--set {key}: unknown field, expected one of {', '.join(fields)}"
            )
        handle.value = float(value)
    if shot.study is not None:
        run_study_part(app, shot.study)
    if shot.optimise:
        run_optimiser(app)
    if shot.dtheta_deg is not None:
        # R5 first: the sliders keep to the wearer's range of motion, so the elbow is bent
        # before the shoulder turns (R4 low with R5 at 0 would be stopped at full extension)
        pairs = list(zip(app.pose.h_joints, shot.dtheta_deg, strict=True))
        for h, v in reversed(pairs):
            h.value = float(v)
    if shot.movement_duration_s is not None or shot.movement_profile is not None:
        _set_timing(app, shot)
    if shot.movement_time_s is not None:
        t_end = float(app.player.movement.t_s[-1])
        if not 0.0 <= shot.movement_time_s <= t_end:
            raise ScreenshotError(
                f"--time {shot.movement_time_s:g} s is outside the movement, 0..{t_end:g} s"
            )
        app.player.h_time.value = float(shot.movement_time_s)


STUDY_PARTS = ("map", "pareto", "population")


def run_study_part(app, part: str, timeout_s: float = 120.0) -> None:
    """Run the Design study tab's grid study ("map", its default keys), its random sample
    ("pareto") or its population check ("population") and wait for it; a refusal or an error
    is a ScreenshotError."""
    if part not in STUDY_PARTS:
        raise ScreenshotError(
            f"--study {part!r} is unknown: expected one of {', '.join(STUDY_PARTS)}"
        )
    p = app.study
    start, msg = {
        "map": (p.start, p.h_run_msg),
        "pareto": (p.start_sample, p.h_sample_msg),
        "population": (p.start_population, p.h_pop_msg),
    }[part]
    start()
    p.wait(timeout_s)
    if "exo-err" in msg.content:
        text = re.sub(r"<[^>]+>", "", msg.content.split("</style>")[-1]).strip()
        raise ScreenshotError(f"--study {part}: {text}")


def run_optimiser(app, timeout_s: float = 300.0) -> None:
    """Press the Design tools tab's "Optimise springs", wait for it and apply its result (as
    "Apply optimised springs" does); a refusal or an error is a ScreenshotError."""
    t = app.tools
    t.start()
    t.wait(timeout_s)
    if t.result is None:
        text = re.sub(r"<[^>]+>", "", t.h_result.content).strip()
        raise ScreenshotError(f"--optimise: {text or 'the optimiser gave no result'}")
    t.apply()


def _timing_labels(shot: Shot) -> tuple[float | None, str | None]:
    """The Movements tab's Duration value and Speed profile label for ``shot``, checked."""
    from app.studies.movements import PROFILES
    from app.ui.panels.movements import DURATION_RANGE_S, PROFILE_LABELS

    d, label = shot.movement_duration_s, None
    if d is not None:
        lo, hi = DURATION_RANGE_S
        if not lo <= d <= hi:
            raise ScreenshotError(f"--duration {d:g} s is outside the app's {lo:g}..{hi:g} s")
    if shot.movement_profile is not None:
        if shot.movement_profile not in PROFILES:
            raise ScreenshotError(
                f"--profile {shot.movement_profile!r} is unknown: expected {', '.join(PROFILES)}"
            )
        label = next(k for k, v in PROFILE_LABELS.items() if v == shot.movement_profile)
    return d, label


def _set_timing(app, shot: Shot) -> None:
    """Mov 1-3's duration and speed profile, through the Movements tab's own controls."""
    duration, label = _timing_labels(shot)
    if duration is not None:
        app.player.h_duration.value = float(duration)
    if label is not None:
        app.player.h_profile.value = label


def _scroll_to_focus(page: Page, shot: Shot) -> None:
    """Bring what the picture is about into the panel's view: an error, or the charts."""
    if shot.scroll_to:
        loc = page.get_by_text(shot.scroll_to, exact=True)
        if loc.count() == 0:
            raise ScreenshotError(
                f"--scroll-to {shot.scroll_to!r}: no such text in the {shot.tab} tab"
            )
        loc.first.evaluate("e => e.scrollIntoView({block: 'start'})")
        return
    for testid in ("springs-error", "body-error", "joints-error"):  # springs-error-R4, ...
        loc = page.locator(f'[data-testid^="{testid}"].exo-err')
        if loc.count():
            loc.first.scroll_into_view_if_needed()
            return
    if shot.study is not None:  # the picture at the top of the panel
        testid = {"map": "study-map", "pareto": "pareto"}.get(shot.study, "population-summary")
        page.locator(f'[data-testid="{testid}"]').first.evaluate(
            "e => e.scrollIntoView({block: 'start'})"
        )
        return
    if shot.optimise:  # the optimiser's result and its first chart
        page.get_by_text("Spring optimiser", exact=True).first.evaluate(
            "e => e.scrollIntoView({block: 'start'})"
        )
        return
    if shot.tab == "Compare A/B":  # the headline in words, then the table
        ab = page.locator('[data-testid="ab-headline"], [data-testid="ab"]').first
        ab.evaluate("e => e.scrollIntoView({block: 'start'})")
        return
    if shot.tab == "Movements":  # the movement's controls at the top, then the charts
        page.get_by_text("Movement", exact=True).first.evaluate(
            "e => e.scrollIntoView({block: 'start'})"
        )
