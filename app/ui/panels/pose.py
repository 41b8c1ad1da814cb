"""Pose tab: one slider and typed box per joint increment within Table 2's limits, and a reset."""

from __future__ import annotations

import math

import viser

from app.ui.handles import set_value
from app.ui.number_field import TYPED_STYLE, NumberField
from app.ui.readouts.common import JOINT_WORDS, error_html
from app.ui.state import AppContext, Guard, Update

JOINT_LABELS = {j: f"{j} · {w}" for j, w in JOINT_WORDS.items()}
JOINTS = ("R0", "R1", "R2", "R3", "R4", "R5")


def joint_label(i: int) -> str:
    """The slider's label, e.g. "Δθ4 R4 · shoulder, flexion, °" (tests find it by this)."""
    return f"Δθ{i} {JOINT_LABELS[JOINTS[i]]}, °"


def _resend(h: viser.GuiSliderHandle[float]) -> None:
    """Send the slider's value to every browser, its sender included. viser echoes a browser's
    change to the others only; when two browsers' changes cross, the one applied last came from
    a browser that has meanwhile been sent the other's value, and it would keep showing a value
    the model no longer uses. A value differing in the last bit, then the value itself, goes
    through viser's public setter (which skips unchanged values); its message buffer keeps the
    latest update of a control, so browsers mostly receive just the value."""
    value = float(h.value)
    set_value(h, math.nextafter(value, math.inf))
    set_value(h, value)


class PosePanel:
    def __init__(self, ctx: AppContext):
        self.ctx = ctx
        self._guard = Guard()
        self._last_read: dict[int, float] = {}  # joint -> the slider value its last change read
        self._echo: int | None = None  # the slider a browser just moved: its value to re-send
        gui = ctx.gui
        d = ctx.state.design
        self.h_joints: list[viser.GuiSliderHandle[float]] = []
        self.fields: list[NumberField] = []  # each joint's typed box (and its slider)
        gui.add_html(TYPED_STYLE)
        for i in range(6):
            f = NumberField(
                gui, joint_label(i), name=f"R{i}", unit="°",
                valid=(d.dtheta_min_deg[i], d.dtheta_max_deg[i]), initial=0.0,
                submit=self._typed(i), refuse=self._refuse, current=self._in_use(i),
                lock=ctx.lock, slider=(d.dtheta_min_deg[i], d.dtheta_max_deg[i], 0.5),
                hint=f"Increment from the initial {d.theta0_deg[i]:g}° (Table 2), degrees",
                own_slider=True, live=True,
            )  # fmt: skip
            assert f.h_slider is not None
            f.h_slider.on_update(self._joint_cb(i))
            self.h_joints.append(f.h_slider)
            self.fields.append(f)
        self.h_error = gui.add_html(error_html(None, "joints-error"))
        reset = gui.add_button("Reset pose", icon=viser.Icon.REFRESH)
        reset.on_click(lambda _: ctx.apply(lambda s: s.reset_pose(), sync="all"))

    def _joint_cb(self, i: int):
        def cb(event: viser.GuiEvent) -> None:
            if self._guard:
                return
            self.fields[i].slider_moved()
            self.ctx.apply(lambda s: s.with_joint(i, self._read(i)))

        return cb

    def _typed(self, i: int):
        """A number typed into joint ``i``'s box: applied, and every control set from the state
        (the slider follows the box)."""

        def submit(x: float) -> None:
            self.ctx.apply(lambda s: s.with_joint(i, x), sync="joints")

        return submit

    def _refuse(self, note: str) -> None:
        self.ctx.apply(lambda s: s.with_message("joints", note))

    def _in_use(self, i: int):
        return lambda: float(self.ctx.state.dtheta_deg[i])

    def _read(self, i: int) -> float:
        """The slider's value, read under the app's lock as the change is applied: of two
        browsers moving it at once, the value applied last is the value the slider holds (read
        before the lock, an older value could be applied after a newer one)."""
        value = float(self.h_joints[i].value)
        self._last_read[i] = value
        self._echo = i
        return value

    def update(self, u: Update) -> None:
        s, d = u.new, u.new.design
        with self._guard:
            for i, h in enumerate(self.h_joints):
                if u.design_changed:
                    h.min, h.max = d.dtheta_min_deg[i], d.dtheta_max_deg[i]
                # The model's value wins and reaches every browser, the sender included: after
                # a change from Python, and after a clamped entry (999 -> 75) while the slider
                # still holds what was entered (a newer browser value has its own change queued).
                target = float(s.dtheta_deg[i])
                if h.value != target and (u.sync_joints or h.value == self._last_read.get(i)):
                    set_value(h, target)
                elif i == self._echo and h.value == target:
                    _resend(h)
            for i, f in enumerate(self.fields):
                if u.design_changed:
                    f.valid = (d.dtheta_min_deg[i], d.dtheta_max_deg[i])
                f.show(float(s.dtheta_deg[i]))
        self._echo = None
        msg = s.messages.get("joints")
        if msg != u.old.messages.get("joints") or u.sync_all:
            self.h_error.content = error_html(msg, "joints-error")

    def close(self) -> None:
        for f in self.fields:
            f.close()
