"""Workspace tab: the cloud of reachable wrist positions (Fig. 9), coloured by a chosen value."""

from __future__ import annotations

import numpy as np
import viser

from app.design.actuators import motor_use
from app.studies import workspace as ws
from app.ui.readouts.common import NMM_PER_NM
from app.ui.readouts.workspace import workspace_legend
from app.ui.scene import ramp_colors
from app.ui.state import AppContext, Update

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


class WorkspacePanel:
    def __init__(self, ctx: AppContext):
        self.ctx = ctx
        gui = ctx.gui
        self.h_show = gui.add_checkbox("Show workspace (Fig. 9)", initial_value=False)
        self.h_n = gui.add_dropdown("Points", ("10000", "30000", "100000"), initial_value="10000")
        self.h_colour = gui.add_dropdown(
            "Colour by", tuple(WORKSPACE_COLOURINGS), initial_value="Arm weight carried by springs"
        )
        self.h_bench = gui.add_checkbox(
            "Also poses a wearer cannot take",
            initial_value=False,
            hint="Off: only poses within the wearer's normal range of motion (elbow flexion and "
            "arm elevation, AAOS). On: every pose within the device's joint limits (the paper's "
            "Table 2; the elbow held at its initial angle, as Fig. 9), the device on a bench "
            "without a wearer; those a wearer cannot take are grey",
        )
        self.h_legend = gui.add_html("")
        for h in (self.h_show, self.h_n, self.h_colour, self.h_bench):
            h.on_update(self._changed)

    def _changed(self, _event: viser.GuiEvent) -> None:
        with self.ctx.lock:
            self.refresh()

    def update(self, u: Update) -> None:
        if u.design_changed and self.h_show.value:
            self.refresh()

    def refresh(self) -> None:
        """Sample, colour and send the cloud for the current design (call under the lock)."""
        if not self.h_show.value:
            self.ctx.scene.show_workspace(None, None)
            self.h_legend.content = ""
            return
        design = self.ctx.state.design
        bench = bool(self.h_bench.value)
        sample = ws.sample(design, int(self.h_n.value), bench=bench)
        name = self.h_colour.value
        unit, meaning, fn = WORKSPACE_COLOURINGS[name]
        values = fn(sample.evaluation, self.ctx.catalogue)
        ok = ws.wearable(design, sample.dtheta_rad) if bench else np.ones(len(values), bool)
        lo = float(np.min(values[ok])) if ok.any() else 0.0
        hi = float(np.max(values[ok])) if ok.any() else 0.0
        colors = ramp_colors(values, lo, hi)
        colors[~ok] = (150, 150, 150)
        self.ctx.scene.show_workspace(sample.Q, colors)
        self.h_legend.content = workspace_legend(
            name, unit, meaning, len(values), lo, hi, int((~ok).sum()) if bench else None
        )

    def close(self) -> None:
        pass
