"""A joint's typed box is live (app/ui/number_field.py): a complete number within Table 2 is
applied at the key that completes it, as a drag does, so the readouts follow the keys; a text
refused at the pause puts back the value in use before the edit began. A real ViserServer, no
browser: setting a box's value from Python runs its callbacks as a browser's edit does.
"""

from __future__ import annotations

import time

import numpy as np
from helpers_ui import running_app

from app import Design, evaluate
from app.ui.handles import set_value
from app.ui.number_field import RESTORE_S
from app.ui.readouts.common import num

PAPER = Design.paper()


def _holding_r4(dtheta4_deg: float) -> str:
    """R4's holding torque cell as the table shows it, N·mm, from an independent evaluate."""
    ev = evaluate(PAPER, np.radians([0, 0, 0, 0, dtheta4_deg, 0]))
    return num(float(ev.holding[0, 4] * 1e3))


def _until(cond, timeout_s: float = RESTORE_S + 5.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not cond():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.02)


def test_each_key_that_completes_a_number_applies_it_at_once():
    with running_app(PAPER) as proto:
        box = proto.pose.fields[4].h_box
        set_value(box, "-")  # the start of a number: nothing yet
        assert proto.state.dtheta_deg[4] == 0.0
        for text, value in (("-1", -1.0), ("-10", -10.0)):
            set_value(box, text)
            assert proto.state.dtheta_deg[4] == value  # before any pause
            assert proto.pose.h_joints[4].value == value  # the slider follows
            cell = f'data-testid="holding-R4">{_holding_r4(value)}<'
            assert cell in proto.live.h_torques.content
        rev = proto.state.revision
        time.sleep(RESTORE_S + 0.3)  # the pause reads "-10" again: no second change
        assert proto.state.revision == rev and proto.state.dtheta_deg[4] == -10.0
        assert box.value == "-10"


def test_a_live_edit_refused_at_the_pause_puts_back_the_value_before_it():
    with running_app(PAPER) as proto:
        proto.apply(lambda s: s.with_joint(4, 5.0), sync="joints")
        box = proto.pose.fields[4].h_box
        set_value(box, "2")
        assert proto.state.dtheta_deg[4] == 2.0  # live
        set_value(box, "2x")  # not a number: refused at the pause
        _until(lambda: proto.state.messages.get("joints") is not None)
        note = proto.state.messages["joints"]
        assert "'2x' is not a number" in note and "keeping R4 = 5" in note, note
        assert proto.state.dtheta_deg[4] == 5.0
        _until(lambda: box.value == "5")


def test_out_of_range_keys_wait_for_the_pause_and_are_clamped_then():
    with running_app(PAPER) as proto:
        box = proto.pose.fields[4].h_box
        set_value(box, "9")
        assert proto.state.dtheta_deg[4] == 9.0
        set_value(box, "99")  # beyond Table 2's 75: not applied as a key
        set_value(box, "999")
        assert proto.state.dtheta_deg[4] == 9.0
        _until(lambda: proto.state.dtheta_deg[4] == 75.0)  # the pause: clamped, said so
        assert "999" in proto.state.messages["joints"]


def test_a_design_box_is_not_live():
    with running_app(PAPER) as proto:
        field = proto.springs.fields["d04"]
        before = proto.state.design.d04
        assert before is not None  # the paper's design has a spring at R4
        set_value(field.h_box, format(before + 10.0, "g"))
        assert proto.state.design.d04 == before  # read at the pause only
        _until(lambda: proto.state.design.d04 == before + 10.0)
