"""One number of the model in the panel: a box where it is typed and, mostly, a slider beside it;
both come back to the value the model uses after every edit, refusal, paste and upload.

The box is a text box read on the server by ``app.ui.typed.read_number`` (why not viser's own
number box: see that module). A slider's own number box is hidden and the typed box is laid
over its place (``TYPED_STYLE``), so that a slider keeps one row.

A typed number is read once the user pauses for ``RESTORE_S``: read at each keystroke,
"999" would first set 9 (a valid d04) and then be refused, keeping 9, a value nobody meant,
and a refused "1" on the way to "150" would be snapped back under the user's fingers. Then
the number is applied, or the text refused with a note, and the box shows the value in use.
A slider applies its value at once (a drag is live); a value the model refused leaves the
thumb where the user has it until the same pause, then it goes back. The other control of
the pair shows the value in use at once.

A ``live`` box (the Pose tab's joints, where a value is cheap to apply and the model clamps
rather than refuses) also applies each complete number within ``valid`` as it is typed, as a
drag does, so the readouts follow the keys; the pause still reads the text, and a text then
refused puts back the value in use before the edit began.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Literal

import viser

from app.ui.handles import set_value
from app.ui.state import Guard
from app.ui.typed import format_number, read_number, shown_equals

RESTORE_S = 0.6  # the pause after the last keystroke or slider move: read, then put back

# The typed box of a slider is a text box with an empty label, placed just before the slider's
# row: it takes no room of its own and sits where the slider's (hidden) number box was. The
# selectors follow viser 1.1.1's markup: a row is a div whose child Flex holds the label column
# and the input; only these boxes have an empty label.
_BOX_ROW = "div:has(> .mantine-Flex-root label:empty):has(+ div .mantine-Slider-root)"
_SLIDER_ROW = "div:has(> .mantine-Flex-root label:empty) + div"
TYPED_STYLE = (
    "<style>"
    f"{_BOX_ROW}{{height:0;padding:0 !important;position:relative;z-index:5}}"
    f"{_BOX_ROW} > .mantine-Flex-root > div:first-child{{display:none}}"
    f"{_BOX_ROW} .mantine-TextInput-root{{position:absolute;top:0;"
    "right:var(--mantine-spacing-xs);width:3rem}"
    f"{_BOX_ROW} input{{padding:0 0.375em !important;letter-spacing:-0.5px;"
    "height:1.875em !important;min-height:1.875em !important}"
    f"{_SLIDER_ROW} > .mantine-Flex-root{{align-items:flex-start !important}}"
    f"{_SLIDER_ROW} .mantine-NumberInput-root{{visibility:hidden}}"
    "</style>"
)

Editing = Literal["box", "slider"] | None


class NumberField:
    """A typed box (``h_box``) and, when ``slider`` is given as (min, max, step), a slider
    (``h_slider``) for one number.

    submit(x): the panel's change for a number read from either control (the panel applies
    it; the model may refuse it). refuse(note): the panel shows a note (a text that is not a
    number). current(): the value in use, read under ``lock``. ``name`` (e.g. "b4"), ``unit``
    and ``valid`` (lo, hi) name the field and its range in the notes. With
    ``own_slider=True`` the panel keeps the slider in step itself (the Pose tab's joints);
    with ``live=True`` a typed number is applied at each key (see the module's docstring)."""

    def __init__(
        self,
        gui: viser.GuiApi,
        label: str,
        *,
        name: str,
        unit: str,
        valid: tuple[float, float],
        initial: float,
        submit: Callable[[float], None],
        refuse: Callable[[str], None],
        current: Callable[[], float],
        lock: threading.RLock,
        slider: tuple[float, float, float] | None = None,
        hint: str | None = None,
        own_slider: bool = False,
        live: bool = False,
    ):
        self.name, self.unit, self.valid = name, unit, valid
        self._submit, self._refuse, self._current, self._lock = submit, refuse, current, lock
        self._guard = Guard()
        self._editing: Editing = None
        self._timer: threading.Timer | None = None
        self._closed = False
        self._own_slider = own_slider
        self._live = live
        self._before: float | None = None  # a live edit: the value in use when it began
        self._live_value: float | None = None  # ... and the number it applied last
        self.h_box = gui.add_text(
            "" if slider is not None else label, initial_value=format_number(initial), hint=hint
        )
        self.h_box.on_update(self._box_cb)
        self.h_slider: viser.GuiSliderHandle[float] | None = None
        if slider is not None:
            lo, hi, step = slider
            self.h_slider = gui.add_slider(
                label, min=lo, max=hi, step=step, initial_value=float(initial), hint=hint
            )
            if not own_slider:
                self.h_slider.on_update(self._slider_cb)

    # ---- the user's edits -------------------------------------------------------------------
    def _box_cb(self, _event: viser.GuiEvent) -> None:
        if self._guard:
            return
        self._restore_later("box")  # read at the pause (see the module's docstring)
        if self._live:
            self._apply_live()

    def _apply_live(self) -> None:
        """A live box: apply the number its text says now, if complete and within range."""
        with self._lock:  # keystrokes' callbacks may run at once: the newest text wins
            x = read_number(self.h_box.value).value
            lo, hi = self.valid
            if x is None or not lo <= x <= hi or x == self._live_value or self._closed:
                return
            if self._before is None:
                self._before = self._current()
            self._live_value = x
            self._submit(x)

    def _slider_cb(self, _event: viser.GuiEvent) -> None:
        if self._guard:
            return
        assert self.h_slider is not None
        self._restore_later("slider")
        self._submit(float(self.h_slider.value))

    def slider_moved(self) -> None:
        """For a panel that keeps its own slider: a browser moved it (the box follows)."""
        with self._lock:
            if self._editing == "box":
                self._cancel()
                self._editing = None
                self._before = self._live_value = None

    def note(self, why: str) -> str:
        lo, hi = self.valid
        return (
            f"{self.name}: {why}. Type a number from {format_number(lo)} to {format_number(hi)}"
            f" {self.unit}; keeping {self.name} = {format_number(self._current())}."
        )

    # ---- back to the value in use -----------------------------------------------------------
    def _restore_later(self, editing: Editing) -> None:
        with self._lock:
            self._cancel()
            self._editing = editing
            if not self._closed:
                self._timer = threading.Timer(RESTORE_S, self._restore)
                self._timer.daemon = True
                self._timer.start()

    def _cancel(self) -> None:
        if self._timer is not None:
            self._timer.cancel()
            self._timer = None

    def _restore(self) -> None:
        """The pause after an edit: a typed text is applied or refused; then every control
        shows the value in use."""
        with self._lock:
            if self._closed:
                return
            self._timer = None
            was, self._editing = self._editing, None
            if was == "box":
                self._read_box()
            self._before = self._live_value = None
            self.show(self._current())

    def _read_box(self) -> None:
        text = self.h_box.value
        typed = read_number(text)
        if typed.value is not None:
            if typed.value != self._live_value:  # a live box applied it already
                self._submit(typed.value)
            return
        if self._before is not None and self._current() != self._before:
            self._submit(self._before)  # a live edit refused in the end: nothing changes
        if typed.error is not None:
            self._refuse(self.note(typed.error))
        elif text.strip():  # the start of a number, left unfinished
            self._refuse(self.note(f"{text.strip()!r} is not a number"))

    def show(self, value: float) -> None:
        """Show ``value`` (the value in use) in the controls not being edited now."""
        with self._guard:
            if self.h_slider is not None and not self._own_slider and self._editing != "slider":
                h = self.h_slider
                if value < h.min:  # a value from a file beyond the slider's range: widen it
                    h.min = value
                if value > h.max:
                    h.max = value
                if h.value != value:
                    set_value(h, float(value))
            if self._editing != "box" and not shown_equals(self.h_box.value, value):
                set_value(self.h_box, format_number(value))

    # ---- for the panels, the tests and the screenshot command --------------------------------
    @property
    def value(self) -> float:
        """The number the box shows."""
        typed = read_number(self.h_box.value)
        return float("nan") if typed.value is None else typed.value

    @value.setter
    def value(self, x: float) -> None:
        """Type ``x`` into the box and pause, as a user would: applied now (tests, scripts)."""
        with self._lock:
            self._cancel()
            with self._guard:
                set_value(self.h_box, format_number(float(x)))
            self._editing = "box"
            self._restore()

    @property
    def disabled(self) -> bool:
        return self.h_box.disabled

    @disabled.setter
    def disabled(self, on: bool) -> None:
        self.h_box.disabled = on
        if self.h_slider is not None:
            self.h_slider.disabled = on

    def close(self) -> None:
        with self._lock:
            self._closed = True
            self._cancel()
