"""Workspace tab: the cloud of reachable wrist positions (Fig. 9), coloured by a chosen value.

The cloud is a view setting of each page: every page has its own switch, point count,
colouring and bench switch (``WorkspaceView``, in the page's own GUI inside the shared tab) and
its cloud is drawn in that page's scene alone, so one person's cloud never covers the mannequin
for another. The samples are shared: one per design, point count and bench switch.

Coloured by shoulder relief (RELIEF_COLOURING), the cloud is the relief map's sample instead
(app/ui/panels/relief.py: a background job per design, shared by the pages): helps / about the
same / gets in the way, and nothing while the current design's map is being worked out.
"""

from __future__ import annotations

import numpy as np
import viser

from app.design.actuators import motor_use
from app.design.design import Design
from app.studies import workspace as ws
from app.ui.panels.relief import ReliefMaps
from app.ui.readouts.common import NMM_PER_NM
from app.ui.readouts.relief import relief_error, relief_legend, relief_rgb, relief_waiting
from app.ui.readouts.workspace import workspace_legend
from app.ui.scene import ramp_colors
from app.ui.state import AppContext, Page, Update

# Workspace colourings: label -> (unit, what it means in plain words, values per point).
WORKSPACE_COLOURINGS = {
    "Arm weight carried by springs": (
        "%",
        "share of the gravity torque at the sprung joints R1, R4, R5 that the springs carry; "
        "100% = the springs hold the arm alone",
        lambda ev, cat: ws.spring_share(ev) * 100,
    ),
    "Motor effort still needed": (
        "N·mm",
        "torque the hardest-working motor (R2-R5) must still give after the springs",
        lambda ev, cat: ws.motor_torque_needed_nmm(ev),
    ),
    "Busiest motor": (
        "% of rating",
        "the highest motor use among R2-R5, as a share of its continuous rating",
        lambda ev, cat: motor_use(ev.balanced, cat).max(axis=1) * 100,
    ),
    "Shoulder motor R2 torque": (
        "N·mm",
        "|torque| of the R2 motor, the most loaded one",
        lambda ev, cat: np.abs(ev.balanced[:, 2]) * NMM_PER_NM,
    ),
}


RELIEF_COLOURING = "Shoulder relief, device worn"
POINT_SIZE_M = 0.004
RELIEF_POINT_SIZE_M = 0.009  # the relief map has fewer, larger dots


class WorkspacePanel:
    """The shared part: the tab's folder for the pages' controls, and the last samples."""

    def __init__(self, ctx: AppContext):
        self.ctx = ctx
        self.box = ctx.gui.add_folder(None)
        self._samples: dict[tuple[Design, int, bool], ws.Workspace] = {}
        with self.box:
            self.relief = ReliefMaps(ctx)
        self.views: list[WorkspaceView] = []
        self.relief.on_ready(self._relief_ready)

    def attach(self, page: Page) -> WorkspaceView:
        view = WorkspaceView(self, page)
        self.views.append(view)
        return view

    def _relief_ready(self) -> None:
        for view in self.views:
            if view.h_show.value and view.h_colour.value == RELIEF_COLOURING:
                view.refresh()

    def sample(self, n: int, bench: bool) -> ws.Workspace:
        """The cloud of ``n`` poses for the current design (shared by the pages; kept for the
        current design only)."""
        design = self.ctx.state.design
        key = (design, n, bench)
        if key not in self._samples:
            self._samples = {k: v for k, v in self._samples.items() if k[0] == design}
            self._samples[key] = ws.sample(design, n, bench=bench)
        return self._samples[key]

    def forget_samples(self) -> None:
        """Drop the shared samples (a benchmark times the sampling)."""
        self._samples = {}

    def update(self, u: Update) -> None:
        pass  # each page's WorkspaceView redraws its own cloud

    def close(self) -> None:
        self.relief.close()


class WorkspaceView:
    """One page's cloud: its controls, legend and point cloud (off when the page opens)."""

    def __init__(self, panel: WorkspacePanel, page: Page):
        self.panel = panel
        self.page = page
        self.cloud: viser.PointCloudHandle | None = None
        self.relief_cloud: viser.PointCloudHandle | None = None
        self._relief_shown: Design | None = None  # the design of the relief map last shown
        gui = page.gui
        with panel.box:
            self.h_show = gui.add_checkbox("Show workspace (Fig. 9)", initial_value=False)
            self.h_n = gui.add_dropdown(
                "Points", ("10000", "30000", "100000"), initial_value="10000"
            )
            self.h_colour = gui.add_dropdown(
                "Colour by",
                (*WORKSPACE_COLOURINGS, RELIEF_COLOURING),
                initial_value="Arm weight carried by springs",
            )
            self.h_bench = gui.add_checkbox(
                "Also poses a wearer cannot take",
                initial_value=False,
                hint="Off: only poses within the wearer's normal range of motion (elbow flexion "
                "and arm elevation, AAOS). On: every pose within the device's joint limits (the "
                "paper's Table 2; the elbow held at its initial angle, as Fig. 9), the device on "
                "a bench without a wearer; those a wearer cannot take are grey",
            )
            self.h_legend = gui.add_html("")
        for h in (self.h_show, self.h_n, self.h_colour, self.h_bench):
            h.on_update(self._changed)

    def _changed(self, _event: viser.GuiEvent) -> None:
        with self.panel.ctx.lock:
            self.refresh()

    def update(self, u: Update) -> None:
        if u.design_changed and self.h_show.value:
            self.refresh()

    def refresh(self) -> None:
        """Sample, colour and send this page's cloud for the current design (under the lock)."""
        ctx = self.panel.ctx
        relief = self.h_colour.value == RELIEF_COLOURING
        for cloud, wanted in ((self.cloud, not relief), (self.relief_cloud, relief)):
            if cloud is not None and cloud.visible and not (self.h_show.value and wanted):
                cloud.visible = False
        if not self.h_show.value:
            self.h_legend.content = ""
            return
        if relief:
            self._draw_relief()
            return
        design = ctx.state.design
        bench = bool(self.h_bench.value)
        sample = self.panel.sample(int(self.h_n.value), bench)
        name = self.h_colour.value
        unit, meaning, fn = WORKSPACE_COLOURINGS[name]
        values = fn(sample.evaluation, ctx.catalogue)
        ok = ws.wearable(design, sample.dtheta_rad) if bench else np.ones(len(values), bool)
        lo = float(np.min(values[ok])) if ok.any() else 0.0
        hi = float(np.max(values[ok])) if ok.any() else 0.0
        colors = ramp_colors(values, lo, hi)
        colors[~ok] = (150, 150, 150)
        pts = ctx.scene.to_world(sample.Q).astype(np.float32)
        self.cloud = self._shown(self.cloud, "/workspace", pts, colors, POINT_SIZE_M)
        self.h_legend.content = workspace_legend(
            name, unit, meaning, len(values), lo, hi, int((~ok).sum()) if bench else None
        )

    def _draw_relief(self) -> None:
        """The relief map of the current design, or none while it is worked out (its job
        started here; the panel redraws this page when it is stored)."""
        maps = self.panel.relief
        m = maps.current()
        if m is None:
            if self.relief_cloud is not None and self.relief_cloud.visible:
                self.relief_cloud.visible = False
            error = maps.error()
            if error is not None:
                self.h_legend.content = relief_error(error)
                return
            stale = self._relief_shown is not None
            self.h_legend.content = relief_waiting(stale)
            maps.request()
            return
        pts = self.panel.ctx.scene.to_world(m.Q_m).astype(np.float32)
        colors = relief_rgb(m.classes)
        self.relief_cloud = self._shown(
            self.relief_cloud, "/relief_map", pts, colors, RELIEF_POINT_SIZE_M
        )
        self._relief_shown = m.design
        self.h_legend.content = relief_legend(m.counts(), len(m))

    def _shown(self, cloud, name: str, pts: np.ndarray, colors: np.ndarray, size_m: float):
        """``cloud`` (this page's point cloud ``name``, or None: made now) showing ``pts`` in
        ``colors``; the handle."""
        if cloud is None:
            return self.page.scene.add_point_cloud(
                name, points=pts, colors=colors, point_size=size_m, point_shape="circle"
            )
        cloud.points, cloud.colors, cloud.visible = pts, colors, True
        return cloud

    def close(self) -> None:
        if self in self.panel.views:
            self.panel.views.remove(self)
