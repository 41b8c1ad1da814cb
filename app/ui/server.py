"""The browser prototype: a viser server whose panel is a list of panel modules.

One prototype is shared by every tab (see ``state.py``). ``PrototypeApp`` is the panels'
``AppContext``: it holds the lock and the state, applies changes, and hands each ``Update`` to
every panel and then to every page's own parts (``pages.py``: each page's view is its own,
the design is shared). It builds no controls itself: each tab is a module in ``panels/``.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Literal, TypeVar

import numpy as np
import viser

from app.design.actuators import load_catalogue
from app.design.design import Design
from app.io.report import evaluate_movements
from app.model.evaluate import Evaluation, evaluate
from app.ui.access import Access
from app.ui.access_key import needs_key, new_key, presenter_url
from app.ui.history import History
from app.ui.pages import PageView
from app.ui.panels.body import BodyPanel
from app.ui.panels.compare import ComparePanel
from app.ui.panels.demo import DemoPanel, DemoView
from app.ui.panels.device import DevicePanel
from app.ui.panels.files import FilesPanel
from app.ui.panels.hand import GIZMO_NAME, HandGizmo
from app.ui.panels.live import LiveReadouts
from app.ui.panels.load import LoadRings
from app.ui.panels.movements import Player
from app.ui.panels.pose import JOINT_LABELS, PosePanel  # noqa: F401 - JOINT_LABELS for tests
from app.ui.panels.share import LinkPanel, UndoPanel
from app.ui.panels.springs import SpringsPanel
from app.ui.panels.study import StudyPanel
from app.ui.panels.tools import DesignTools
from app.ui.panels.wearer import WearerPanel
from app.ui.panels.workspace import WorkspacePanel
from app.ui.scene import Scene
from app.ui.state import (
    AppContext,
    Change,
    Page,
    Panel,
    PerPage,
    PrototypeState,
    Sync,
    TechnicalLabels,
    Update,
)

P = TypeVar("P")
DEMO_CAMERA_SHIFT_M = 0.12  # demo mode: the scene moves left of the panel by this much
# A page in portrait (a tablet: its camera's aspect ratio below 1) has the panel over the
# scene's right half: the scene moves left of it by this much, seen from this much farther
# away, so that the arm from the shoulder to the hand is left of the panel (the demo's
# narrower panel needs only DEMO_CAMERA_SHIFT_M). tests/browser/test_browser_layout.py
# measures it.
PORTRAIT_SHIFT_M = 0.30
PORTRAIT_DISTANCE = 1.25
# What a page in demo mode hides for itself: the summary sentence, the torque and spring
# tables, and the tab group (the wrapper three levels above its tab list). viser has no
# per-page visibility of a shared element, so a style sheet sent to that page alone does it.
PAGE_READY_HTML = '<div data-testid="page-ready"></div>'
TECHNICAL_CSS = (
    "<style>"
    'div:has(> [data-testid="summary"]), div:has(> [data-testid="torques"]), '
    'div:has(> [data-testid="springs"]), div:has(> div > div > [role="tablist"]) '
    "{ display: none !important; }</style>"
)

# The tabs, in order: (title, icon, panel classes taking an AppContext, built top to bottom in
# the tab). Adding a tab is one line; a panel module's class is found by its type (``panel``).
TABS: tuple[tuple[str, viser.IconName, tuple[Callable[[AppContext], Panel], ...]], ...] = (
    ("Pose", viser.Icon.HAND_MOVE, (PosePanel, LoadRings)),
    ("Springs", viser.Icon.SPIRAL, (SpringsPanel,)),
    ("Body", viser.Icon.USER, (BodyPanel, DevicePanel)),
    ("Wearer", viser.Icon.HEART_HANDSHAKE, (WearerPanel,)),
    ("Workspace", viser.Icon.CHART_DOTS_3, (WorkspacePanel,)),
    ("Movements", viser.Icon.PLAYER_PLAY, (Player,)),
    ("Design tools", viser.Icon.ADJUSTMENTS, (DesignTools,)),
    ("Design study", viser.Icon.CHART_GRID_DOTS, (StudyPanel,)),
    ("Compare A/B", viser.Icon.GIT_COMPARE, (ComparePanel,)),
    ("Files", viser.Icon.FILE, (FilesPanel, LinkPanel)),
)


class PrototypeApp:
    """Builds the scene and the panels on ``server`` and keeps them in step with one state."""

    def __init__(self, server: viser.ViserServer, design: Design, key: str | None = None):
        """``key``: the access key a page must show to edit (``app.ui.access``); None: every
        page edits."""
        self.server = server
        self.gui = server.gui
        self.catalogue = load_catalogue()
        self.lock = threading.RLock()
        self._state = PrototypeState(design=design)
        self.history = History()  # undo and redo, one for the server (every page)
        self._paper_cache: tuple[Design, dict[str, Evaluation]] | None = None
        self.last_update_ms = 0.0
        self.pages: dict[int, PageView] = {}  # client id -> its view
        self._theme(self.gui, "large")
        self.scene = Scene(server)
        self.gui.add_markdown("**ExoProto** · Bilancia & Berselli (2021) exoskeleton, right arm")
        self.undo = UndoPanel(self, self.history)
        self.live = LiveReadouts(self)
        self.hand = HandGizmo(self)
        h_demo = self.gui.add_folder(None)  # filled once the tabs exist (it plays movements)
        self._blocks: list[Panel] = [self.undo, self.live, self.hand]  # above the tabs
        self.panels: list[Panel] = []
        self.h_tabs = self.gui.add_tab_group()
        for title, icon, makers in TABS:
            with self.h_tabs.add_tab(title, icon=icon):
                self.panels.extend(make(self) for make in makers)
        self.demo = DemoPanel(
            self, self.player, h_demo, self._demo_toggled, TECHNICAL_CSS, self.workspace.relief
        )
        self._blocks.append(self.demo)
        self.access = Access(
            key, self.lock, lambda page, on: page.part(DemoView).show(on), hide=[GIZMO_NAME]
        )
        self.access.guard_server(server)
        self.server.on_client_connect(self._client_connected)
        self.server.on_client_disconnect(self._client_gone)
        with self.lock:
            assert self._state.height_m is not None  # set by PrototypeState.__post_init__
            self.scene.load_robot(self._state.design, self._state.height_m)
            cam = self.server.initial_camera  # every new page starts at the default view
            look_at, position = self.default_view(0.0)
            cam.look_at, cam.position, cam.fov = look_at, position, np.radians(45.0)
            self._publish(Update(self._state, self._state, self._state.evaluation(), "all"))
            self.live.ready = True
            self.live.status()

    # ---- typed access to the panels (tests, the screenshot command) -----------------------
    def panel(self, kind: type[P]) -> P:
        """The one panel of type ``kind``."""
        found = [p for p in (*self._blocks, *self.panels) if isinstance(p, kind)]
        if len(found) != 1:
            raise LookupError(f"{len(found)} panels of type {kind.__name__}")
        return found[0]

    @property
    def pose(self) -> PosePanel:
        return self.panel(PosePanel)

    @property
    def springs(self) -> SpringsPanel:
        return self.panel(SpringsPanel)

    @property
    def body(self) -> BodyPanel:
        return self.panel(BodyPanel)

    @property
    def device(self) -> DevicePanel:
        return self.panel(DevicePanel)

    @property
    def workspace(self) -> WorkspacePanel:
        return self.panel(WorkspacePanel)

    @property
    def player(self) -> Player:
        return self.panel(Player)

    @property
    def tools(self) -> DesignTools:
        return self.panel(DesignTools)

    @property
    def study(self) -> StudyPanel:
        return self.panel(StudyPanel)

    @property
    def files(self) -> FilesPanel:
        return self.panel(FilesPanel)

    @property
    def compare(self) -> ComparePanel:
        return self.panel(ComparePanel)

    @property
    def wearer(self) -> WearerPanel:
        return self.panel(WearerPanel)

    @property
    def load(self) -> LoadRings:
        return self.panel(LoadRings)

    def _demo_toggled(self, page: Page, on: bool) -> None:
        """A page's demo mode (its DemoView hides the technical blocks for it) narrows that
        page's panel, hides the scene's technical labels for it (its overlay parts' own) and
        moves its camera (the scene stays visible on a tablet in portrait); the other pages
        keep their view."""
        self._theme(page.gui, "medium" if on else "large")
        for part in page.parts if isinstance(page, PageView) else ():
            if isinstance(part, TechnicalLabels):
                part.show_technical(not on)
        if page.camera is not None:
            self._frame(page, page.camera, on)

    def page_view(self, aspect: float, demo: bool) -> tuple[np.ndarray, np.ndarray]:
        """(look_at, position), world m: a page's starting view for its camera's aspect ratio
        (width / height) and its demo mode: the arm left of the panel (``default_view``)."""
        if aspect < 1.0 and not demo:
            return self.default_view(PORTRAIT_SHIFT_M, PORTRAIT_DISTANCE)
        return self.default_view(DEMO_CAMERA_SHIFT_M if demo else 0.0)

    def _frame(self, page: Page, camera: viser.CameraHandle, demo: bool) -> None:
        """Put ``page``'s camera at its starting view for its aspect ratio and demo mode."""
        look_at, position = self.page_view(float(camera.aspect), demo)
        # position first: viser moves look_at with the position, and not the reverse
        camera.position, camera.look_at = position, look_at
        if isinstance(page, PageView):
            page.framed_aspect = float(camera.aspect)

    @staticmethod
    def framed(view: PageView) -> bool:
        """Whether ``view``'s camera is at the starting view for its reported aspect ratio."""
        return (
            view.framed_aspect is not None
            and view.camera is not None
            and (abs(view.framed_aspect - float(view.camera.aspect)) < 1e-6)
        )

    def technical_labels(self) -> list[str]:
        """The names of the shared scene's technical labels, which a page in demo mode hides
        for itself alone: the joints' loads in N·m, the misalignment."""
        return [h.name for h in self.load.labels.values()] + [self.wearer.scene.label.name]

    @staticmethod
    def hidden_labels(view: PageView) -> list[str]:
        """The names of the shared labels ``view``'s page hides for itself, sorted."""
        hidden: list[str] = []
        for part in view.parts:
            hidden.extend(getattr(part, "hidden_labels", ()))
        return sorted(hidden)

    @staticmethod
    def _theme(gui: viser.GuiApi, width: Literal["small", "medium", "large"]) -> None:
        gui.configure_theme(
            titlebar_content=None,
            control_width=width,
            show_share_button=False,
            brand_color=(25, 113, 194),
        )

    # ---- AppContext -----------------------------------------------------------------------
    @property
    def state(self) -> PrototypeState:
        return self._state

    @property
    def ready(self) -> bool:
        return self.live.ready

    def apply(self, change: Change, sync: Sync = None) -> None:
        """Apply ``change`` (state -> state) under the lock and redraw what depends on it."""
        t0 = time.perf_counter()
        with self.lock:
            old = self._state
            new = change(old)
            self.history.note(old, new)
            self._state = new
            if _geometry_key(new) != _geometry_key(old):  # meshes follow the lengths
                assert new.height_m is not None  # set by PrototypeState.__post_init__
                self.scene.load_robot(new.design, new.height_m)
                sync = "all"
            self._publish(Update(old, new, new.evaluation(), sync))
        self.last_update_ms = (time.perf_counter() - t0) * 1e3

    def _publish(self, u: Update) -> None:
        with self.server.atomic():
            joints = range(6) if u.sync == "all" else u.changed_joints
            self.scene.set_pose(u.new.design, u.evaluation, joints)
            for p in (*self._blocks, *self.panels):
                p.update(u)
            for view in list(self.pages.values()):
                for part in view.parts:
                    part.update(u)

    # ---- the pages: each has its own view ---------------------------------------------------
    def open_page(
        self,
        gui: viser.GuiApi | None = None,
        scene: viser.SceneApi | None = None,
        camera: viser.CameraHandle | None = None,
        key: int | None = None,
    ) -> PageView:
        """Build a page's own parts (its demo switch, its workspace controls) in ``gui`` and
        ``scene`` (a client's; by default the shared ones: a stand-in page for tests) and
        bring them up to the current state. ``key`` (the client id) files it in ``pages``."""
        view = PageView(gui or self.gui, scene or self.server.scene, camera)
        with self.lock:
            for p in (*self._blocks, *self.panels):
                if isinstance(p, PerPage):
                    view.parts.append(p.attach(view))
            s = self._state
            u = Update(s, s, s.evaluation(), "all")
            for part in view.parts:
                part.update(u)
            view.part(DemoView).ready(PAGE_READY_HTML)  # last: the page's parts are built
            self.pages[id(view) if key is None else key] = view
        return view

    def page(self, client_id: int | None = None) -> PageView:
        """The view of the page of ``client_id``, or of the only (or last) page opened."""
        with self.lock:
            if client_id is not None:
                return self.pages[client_id]
            if not self.pages:
                raise LookupError("no page is open")
            return list(self.pages.values())[-1]

    def paper_evaluations(self) -> dict[str, Evaluation]:
        """Mov 1-3 evaluated for the current design; computed once per design, shared by the
        movement maxima and the motor sizing."""
        design = self._state.design
        if self._paper_cache is None or self._paper_cache[0] != design:
            self._paper_cache = (design, evaluate_movements(design))
        return self._paper_cache[1]

    # ---- life cycle -----------------------------------------------------------------------
    def close(self) -> None:
        """Stop every panel's threads, the server, and remove the scene's files. Idempotent."""
        for p in (*self._blocks, *self.panels):
            p.close()
        self.server.stop()
        self.scene.close()

    def default_view(self, shift_m: float, distance: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
        """(look_at, position), world m: the default view of the mannequin's right side and
        the device, moved ``shift_m`` to the viewer's right (so the scene sits left of the
        panel in demo mode or in portrait), from ``distance`` times as far."""
        ev = evaluate(self._state.design, np.zeros(6))
        S = self.scene.to_world(ev.kinematics.S[0])
        target = np.array([S[0] + 0.15, S[1], S[2] - 0.35])
        offset = np.array([1.55, -2.0, 0.55])
        right = np.cross(-offset, [0.0, 0.0, 1.0])
        target = target + shift_m * right / np.linalg.norm(right)
        return target, target + distance * offset

    def _client_connected(self, client: viser.ClientHandle) -> None:
        """A new page: its own view (demo off, no overlays, the default camera). Its camera's
        reports: once it reports its aspect ratio (its 3D view has started), and again when
        that changes (a tablet turned, a window resized), the page's camera is framed for it
        (``page_view``: in portrait the arm moves left of the panel; a page whose demo was
        ticked by ``?demo=1`` before its view started gets the demo's camera)."""
        view = self.open_page(client.gui, client.scene, client.camera, key=client.client_id)
        with self.lock:
            # on a keyed server: a follower until it shows the key (its demo switch is its own)
            self.access.open(client, view, own=[view.part(DemoView).h_switch])

        first = [True]  # the first report: the 3D view has just started

        def reported(camera: viser.CameraHandle) -> None:
            seen = view.framed_aspect
            aspect = float(camera.aspect)
            started, first[0] = first[0], False
            if not started and seen is not None and (seen < 1.0) == (aspect < 1.0):
                view.framed_aspect = aspect  # the same shape: the user's camera stays
                return
            # a first report, or a new shape: frame it (a view that started after ?demo=1
            # moved the camera missed that move; its first report still shows the old view)
            with self.lock:
                demo = bool(view.parts) and view.part(DemoView).on
                self._frame(view, camera, demo)

        client.camera.on_update(reported)

    def _client_gone(self, client: viser.ClientHandle) -> None:
        with self.lock:
            view = self.pages.pop(client.client_id, None)
            self.access.close(client.client_id)
            if view is not None:
                view.close()


def _geometry_key(s: PrototypeState) -> tuple:
    d = s.design
    return (d.l1, d.r1, d.r2, d.r3, d.l4, d.l5, s.height_m)


def serve(
    design: Design,
    host: str = "127.0.0.1",
    port: int = 8080,
    block: bool = True,
    key: str | None = None,
) -> tuple[viser.ViserServer, PrototypeApp]:
    """Start the prototype; prints the URL. With ``block``, runs until Ctrl-C, then closes.
    ``key``: the presenter's access key; a host other than loopback always has one (a new one
    when None, printed with the presenter's URL)."""
    t0 = time.perf_counter()
    if key is None and needs_key(host):
        key = new_key()
    server = viser.ViserServer(host=host, port=port, label="ExoProto", verbose=False)
    app = PrototypeApp(server, design, key)
    shown = "127.0.0.1" if host in ("0.0.0.0", "127.0.0.1", "localhost") else host
    url = f"http://{shown}:{server.get_port()}"
    print(f"ExoProto ready in {time.perf_counter() - t0:.1f} s: {url}", flush=True)
    if key is not None:
        print(f"presenter (can edit): {presenter_url(url, key)}", flush=True)
        print(f"followers (view only): {url}", flush=True)
    if not block:
        return server, app
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        pass
    finally:
        app.close()
    return server, app
