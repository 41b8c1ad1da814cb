"""One truth for every input (issue 29 item 1), in headless Chromium: after each edit, refusal,
blur and paste, the typed box and the slider read from the page show the value the model uses
(the app object's state, and once the downloaded design file), and a refusal names the field
and the range it must lie in.

The cases are the ones viser's own number box got wrong (app/ui/typed.py says how): 999 typed
into d04 (refused, then clamped to 200 and used on blur), b4 = 12 refused by d04's rule (the
box kept 12), an emptied box (left blank), and "12,5", "1e2", a Unicode minus and spaces.
"""

from __future__ import annotations

import json
import time

import pytest
from exo_page import JOINT_LABELS, ExoPage

from app.ui.number_field import RESTORE_S
from app.ui.typed import format_number

pytestmark = pytest.mark.browser

B4, C4, D04 = "b4 · along arm, mm", "c4 · anchor height, mm", "d04 · free length, mm"
R4 = JOINT_LABELS[4]
L4 = "l4 · upper arm length, mm"
PAYLOAD = "Tool in the hand, kg"


def _type(exo: ExoPage, label: str, text: str) -> None:
    """Select the box's text and type ``text`` over it key by key (an empty text: delete)."""
    box = exo.number_box(label)
    box.click()
    box.press("Control+a")
    if text:
        box.press_sequentially(text)
    else:
        box.press("Backspace")


def _paste(exo: ExoPage, label: str, text: str) -> None:
    """Select the box's text and insert ``text`` in one input event, as a paste does."""
    box = exo.number_box(label)
    box.click()
    box.press("Control+a")
    exo.page.keyboard.insert_text(text)


def _blur(exo: ExoPage) -> None:
    exo.page.keyboard.press("Tab")


def _agree(exo: ExoPage, label: str, model, slider: bool = True) -> float:
    """Wait (beyond the pause after which an edited box shows the value in use) until the box
    shows the model's value (``model()``, read again at each look) as the app formats it and
    the slider's thumb stands at it; that value. On a timeout, fail with what the page shows."""
    deadline = time.monotonic() + RESTORE_S + 5.0
    while True:
        value = model()
        shown = exo.number_box(label).input_value()
        thumb = exo.slider_value(label) if slider else value
        if shown == format_number(value) and thumb == pytest.approx(value, abs=1e-9):
            return value
        if time.monotonic() > deadline:
            raise AssertionError(f"{label}: box {shown!r}, slider {thumb}; the model uses {value}")
        exo.page.wait_for_timeout(50)


def _settled(exo: ExoPage, proto, label: str, key: str, twice: bool = False) -> float:
    """The model's value of design ``key`` once the page agrees with it, looked at after the
    pause that reads a typed box (``twice``: and again a pause later, so that a late change,
    such as the old box's clamp on blur, would be seen)."""

    def model() -> float:
        return getattr(proto.state.design, key)

    exo.page.wait_for_timeout(RESTORE_S * 1e3 + 200)
    first = _agree(exo, label, model)
    if twice:
        exo.page.wait_for_timeout(RESTORE_S * 1e3 + 200)
        assert _agree(exo, label, model) == first
    return first


def test_a_value_out_of_range_is_refused_put_back_and_stays_back_after_blur(exo, proto):
    exo.tab("Springs")
    kept = proto.state.design.d04
    _type(exo, D04, "999")
    note = exo.wait_text("springs-error-R4", "d04 = 999 cannot be used")
    assert "0 <= value <= 400 mm" in note and f"d04 = {kept:g}" in note, note
    assert exo.slider_value(D04) == kept  # the slider never left the value in use
    assert _settled(exo, proto, D04, "d04") == kept
    _blur(exo)  # the old number box clamped 999 to its end, 200, here and sent it
    assert _settled(exo, proto, D04, "d04", twice=True) == kept
    with exo.page.expect_download() as dl:
        exo.tab("Files")
        exo.page.get_by_role("button", name="Download design (JSON)").click()
    with open(dl.value.path(), encoding="utf-8") as f:
        assert json.load(f)["d04"] == kept == 50.0


def test_a_value_refused_by_another_fields_rule_names_the_field_and_its_range(exo, proto):
    exo.tab("Springs")
    kept = proto.state.design.b4
    _type(exo, B4, "12")  # d04 = 50 needs sqrt(b4^2 + c4^2) > 50: b4 > 40 mm with c4 = 30
    note = exo.wait_text("springs-error-R4", "b4 = 12 cannot be used")
    assert "b4 must lie in 40.01 to" in note and "d04's rule" in note, note
    assert f"Keeping the last valid value, b4 = {kept:g}" in note, note
    assert _settled(exo, proto, B4, "b4") == kept
    _blur(exo)
    assert _settled(exo, proto, B4, "b4", twice=True) == kept


def test_an_emptied_box_goes_back_to_the_value_in_use(exo, proto):
    exo.tab("Springs")
    kept = proto.state.design.c4
    rev = exo.revision()
    _type(exo, C4, "")
    assert _settled(exo, proto, C4, "c4") == kept
    _blur(exo)
    assert _settled(exo, proto, C4, "c4", twice=True) == kept
    assert exo.revision() == rev  # nothing was applied


def test_text_that_is_not_a_number_is_refused_with_a_note(exo, proto):
    exo.tab("Springs")
    kept = proto.state.design.c4
    _type(exo, C4, "4o")  # a letter o for a zero
    note = exo.wait_text("springs-error-R4", "c4: '4o' is not a number")
    assert "Type a number from 5 to 150 mm" in note and f"keeping c4 = {kept:g}" in note, note
    assert _settled(exo, proto, C4, "c4") == kept
    _type(exo, C4, "1e")  # left unfinished: refused once the user pauses
    note = exo.wait_text("springs-error-R4", "c4: '1e' is not a number", timeout_s=RESTORE_S + 5)
    assert _settled(exo, proto, C4, "c4") == kept


@pytest.mark.parametrize("enter", [_paste, _type], ids=["pasted", "typed"])
def test_numbers_as_people_write_them_are_read_as_meant(exo, proto, enter):
    exo.tab("Springs")
    enter(exo, D04, "12,5")  # a decimal comma (the old box made 125 of a pasted one)
    assert _settled(exo, proto, D04, "d04") == 12.5
    enter(exo, B4, "1e2")  # the old box made 12 of it
    assert _settled(exo, proto, B4, "b4") == 100.0
    enter(exo, C4, " 40 ")
    assert _settled(exo, proto, C4, "c4") == 40.0
    exo.tab("Body")
    enter(exo, L4, "3,2e2")
    assert _settled(exo, proto, L4, "l4") == 320.0
    enter(exo, PAYLOAD, "1,5")
    assert _settled(exo, proto, PAYLOAD, "payload_kg") == 1.5
    exo.tab("Pose")
    enter(exo, R4, "\u22125")  # a Unicode minus (the old box dropped it: +5)
    assert _agree(exo, R4, lambda: proto.state.dtheta_deg[4]) == -5.0


def test_a_slider_follows_a_typed_value_and_a_box_follows_the_slider(exo, proto):
    exo.tab("Pose")

    def r4() -> float:
        return proto.state.dtheta_deg[4]

    _type(exo, R4, "-10")
    exo.page.wait_for_timeout(RESTORE_S * 1e3 + 200)
    assert _agree(exo, R4, r4) == -10.0
    _type(exo, R4, "999")  # clamped to Table 2's 75, said so
    note = exo.wait_text("joints-error", "set to 75°")
    assert "999" in note and "[-75, 75]" in note, note
    assert _agree(exo, R4, r4) == 75.0
    thumb = exo.page.locator(
        f"xpath=//label[normalize-space(.)='{R4}']/ancestor::div[contains(@class,"
        "'mantine-Flex-root')][1]//div[contains(@class,'mantine-Slider-thumb')]"
    )
    thumb.focus()
    thumb.press("Home")  # the slider to its lowest end, -75: the elbow stops it
    deadline = time.monotonic() + 10.0
    while proto.state.dtheta_deg[4] == 75.0 and time.monotonic() < deadline:
        exo.page.wait_for_timeout(50)
    value = _agree(exo, R4, r4)
    assert -75.0 < value < 0.0  # at the wearer's limit (R5 at 0: the elbow straight)
