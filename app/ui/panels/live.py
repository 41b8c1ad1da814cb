"""The live readouts: above the tabs the ready signal and one summary sentence (the springs'
share, the hardest-working motor), below them the torque and spring tables. The sliders come
first on a laptop's screen: at 1280x800 the six joint sliders sit in view without scrolling, at
1024x600 the slider being dragged and the sentence it changes do."""

from __future__ import annotations

from app.ui.readouts.live import spring_table, status_html, summary_line, torque_table
from app.ui.readouts.spans import spring_span_html
from app.ui.state import AppContext, Update

AFTER_THE_TABS = 1e6  # viser's orders count up from 0 as elements are added


class LiveReadouts:
    def __init__(self, ctx: AppContext):
        self.ctx = ctx
        gui = ctx.gui
        self.h_status = gui.add_html(status_html(False, 0))
        self.h_summary = gui.add_html("")
        # after every tab's content (viser orders a container's elements by ``order``)
        self.h_torques = gui.add_html("", order=AFTER_THE_TABS)
        self.h_springs = gui.add_html("", order=AFTER_THE_TABS + 1)
        self.ready = False

    def update(self, u: Update) -> None:
        ev = u.evaluation  # viser sends a content only when it changed
        self.h_summary.content = summary_line(ev)
        self.h_torques.content = torque_table(ev, self.ctx.catalogue)
        # the table, then a line in plain words per spring out of its working span here or
        # elsewhere in its joint's range (nothing when all are fine)
        self.h_springs.content = spring_table(ev) + spring_span_html(ev)
        self.status()

    def status(self, note: str = "") -> None:
        self.h_status.content = status_html(self.ready, self.ctx.state.revision, note)

    def close(self) -> None:
        pass
