"""Drag the hand: a transform gizmo at the wrist point Q; dragging it solves inverse kinematics
(``app.studies.ik.reach``) from the current pose, and the joint sliders and every readout follow.

Out of reach, the arm goes to the closest point found and the panel says by how many mm it
misses; at release the gizmo returns to where the hand is.
"""

from __future__ import annotations

import time

import numpy as np
import viser

from app.studies.ik import reach
from app.ui.readouts.common import MM_PER_M
from app.ui.readouts.hand import reach_html
from app.ui.state import AppContext, Update

GIZMO_NAME = "/hand"
GIZMO_SCALE_M = 0.16


class HandGizmo:
    def __init__(self, ctx: AppContext):
        self.ctx = ctx
        self.h_reach = ctx.gui.add_html(reach_html(None))
        self.h_gizmo: viser.TransformControlsHandle = ctx.scene.server.scene.add_transform_controls(
            GIZMO_NAME,
            scale=GIZMO_SCALE_M,
            disable_rotations=True,
            depth_test=False,
            line_width=3.0,
        )
        self.h_gizmo.on_update(self._on_drag)
        self._dragging = False
        self._from_gizmo = False  # True while a change made by the gizmo is applied
        self.miss_mm: float | None = None  # of the last solve; None once something else moved
        self.miss_reason = ""  # why the last solve missed (app.studies.ik), "" if it did not
        self.last_solve_ms = 0.0

    def _on_drag(self, event: viser.TransformControlsEvent) -> None:
        if event.phase == "start":
            self._dragging = True
        target_world = np.asarray(event.target.position, dtype=float)
        self.drag_to(target_world)
        if event.phase == "end":
            self._dragging = False
            with self.ctx.lock:
                self._place(self.ctx.state.evaluation().Q[0])

    def drag_to(self, target_world: np.ndarray) -> None:
        """Solve for the hand at ``target_world`` (m, world frame) and apply the pose."""
        with self.ctx.lock:
            t0 = time.perf_counter()
            s = self.ctx.state
            target = self.ctx.scene.to_base(target_world)
            sol = reach(s.design, target, start_rad=np.radians(s.dtheta_deg), restarts=False)
            self.last_solve_ms = (time.perf_counter() - t0) * 1e3
            # 0.01 deg steps (at most 0.1 mm at the hand): the sliders show what is used
            pose = np.round(np.degrees(sol.dtheta[0]), 2)
            self._from_gizmo = True
            try:
                self.miss_mm = None if sol.reached[0] else float(sol.error_m[0] * MM_PER_M)
                self.miss_reason = "" if sol.reached[0] else sol.reason[0]
                self.ctx.apply(lambda st: st.with_pose(pose), sync="joints")
            finally:
                self._from_gizmo = False

    def _place(self, Q_base: np.ndarray) -> None:
        self.h_gizmo.position = self.ctx.scene.to_world(Q_base)

    def update(self, u: Update) -> None:
        if not self._from_gizmo:
            self.miss_mm = None
        if not self._dragging:
            self._place(u.evaluation.Q[0])
        self.h_reach.content = reach_html(self.miss_mm, self.miss_reason)

    def close(self) -> None:
        pass
