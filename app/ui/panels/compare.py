"""Compare tab: "keep as A" freezes the current design; the scene draws A as a ghost in A's own
colour (app.ui.colours.A_HEX) at the same pose, the table shows A, B (the live design) and the
change in size |B| - |A| at the current pose, the movement charts overlay A and the Movements
tab's figures compare with A, and both download as one comparison file (JSON or CSV)."""

from __future__ import annotations

import numpy as np
import viser

from app.studies.compare import compare, comparison_csv, comparison_json
from app.ui.panels.files import send
from app.ui.readouts.compare import ab_table
from app.ui.state import AppContext, Update


class ComparePanel:
    def __init__(self, ctx: AppContext):
        self.ctx = ctx
        gui = ctx.gui
        gui.add_markdown(
            "Keep the current design as **A**, then change springs or body: the live design "
            "is **B**. A is drawn as a purple ghost; the table shows both at this pose."
        )
        self.h_keep = gui.add_button("Keep this design as A", icon=viser.Icon.PIN)
        self.h_keep.on_click(lambda _: ctx.apply(lambda s: s.with_a(True)))
        self.h_forget = gui.add_button("Forget A", icon=viser.Icon.X, disabled=True)
        self.h_forget.on_click(lambda _: ctx.apply(lambda s: s.with_a(False)))
        self.h_table = gui.add_html(ab_table(None))
        self.h_json = gui.add_button(
            "Download comparison (JSON)", icon=viser.Icon.DOWNLOAD, disabled=True
        )
        self.h_json.on_click(lambda e: send(e, "exoproto-a-vs-b.json", self.file_bytes("json")))
        self.h_csv = gui.add_button(
            "Download comparison (CSV)", icon=viser.Icon.DOWNLOAD, disabled=True
        )
        self.h_csv.on_click(lambda e: send(e, "exoproto-a-vs-b.csv", self.file_bytes("csv")))

    def comparison(self, movements: bool = False) -> dict | None:
        """A vs B at the current pose (and over Mov 1-3 with ``movements``), or None."""
        s = self.ctx.state
        if s.design_a is None:
            return None
        return compare(
            s.design_a, s.design, np.radians(s.dtheta_deg), self.ctx.catalogue, movements
        )

    def file_bytes(self, kind: str) -> bytes:
        """The comparison as a JSON or CSV file (empty without an A)."""
        with self.ctx.lock:
            c = self.comparison(movements=True)
        if c is None:
            return b""
        return (comparison_json(c) if kind == "json" else comparison_csv(c)).encode()

    def update(self, u: Update) -> None:
        if u.a_changed:
            has_a = u.new.design_a is not None
            self.ctx.scene.show_ghost(u.new.design_a, u.new.height_a_m)
            if has_a:  # the ghost is new: put it at the pose
                self.ctx.scene.set_pose(u.new.design, u.evaluation)
            self.h_forget.disabled = not has_a
            self.h_json.disabled = self.h_csv.disabled = not has_a
            self.h_keep.label = (
                "Keep this design as A (replace A)" if has_a else ("Keep this design as A")
            )
        if u.new.design_a is not None or u.a_changed:
            self.h_table.content = ab_table(self.comparison())

    def close(self) -> None:
        pass
