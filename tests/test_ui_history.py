"""Undo and redo (app/ui/history.py) on plain states with a stand-in clock: a drag's callbacks make
one step, another control or a pause makes a new one, the history keeps at most its limit, a new
change clears redo, a refusal is no step. Then on a running app (no browser): every control is
set back after an undo, the robot is rebuilt for an undone length, and the link opens a design
on another app as one undoable step while a tampered one changes nothing."""

from __future__ import annotations

import pytest
from helpers_ui import running_app

from app import Design
from app.io.link import encode, link
from app.ui.history import History
from app.ui.panels.share import LinkPanel
from app.ui.state import PrototypeState
from app.ui.typed import format_number


class Clock:
    def __init__(self) -> None:
        self.t = 100.0

    def __call__(self) -> float:
        return self.t


def _run(h: History, s: PrototypeState, change) -> PrototypeState:
    """What the app's ``apply`` does: the new state, noted."""
    new = change(s)
    h.note(s, new)
    return new


def _shared(s: PrototypeState) -> tuple:
    return (s.design, s.dtheta_deg, s.body_mass_kg, s.height_m, s.zfl, s.design_a)


def test_a_drag_of_one_slider_is_one_step_and_a_pause_starts_another():
    clock = Clock()
    h = History(window_s=0.8, clock=clock)
    s0 = PrototypeState(design=Design.paper())
    s = s0
    for v in range(1, 31):  # 30 callbacks, 50 ms apart: 1.5 s in all
        s = _run(h, s, lambda s, v=v: s.with_joint(4, float(v)))
        clock.t += 0.05
    assert s.dtheta_deg[4] == 30.0 and h.steps == (1, 0)
    clock.t += 1.0  # a pause: the same slider again is a new step
    s = _run(h, s, lambda s: s.with_joint(4, 40.0))
    assert h.steps == (2, 0)
    s = h.undo(s)
    assert s.dtheta_deg[4] == 30.0
    s = h.undo(s)
    assert _shared(s) == _shared(s0) and s.revision > 0  # a new revision: the pages redraw
    assert h.steps == (0, 2) and h.undo(s) is s  # nothing more to undo


def test_another_control_within_the_window_is_a_step_of_its_own():
    clock = Clock()
    h = History(clock=clock)
    s = PrototypeState(design=Design.paper())
    s1 = _run(h, s, lambda s: s.with_joint(4, -10.0))
    clock.t += 0.1
    s2 = _run(h, s1, lambda s: s.with_joint(5, -30.0))  # another joint
    clock.t += 0.1
    s3 = _run(h, s2, lambda s: s.with_design_values("springs", d04=40.0))
    assert h.steps == (3, 0)
    assert _shared(h.undo(s3)) == _shared(s2)


def test_redo_comes_back_and_a_new_change_clears_it():
    clock = Clock()
    h = History(clock=clock)
    s0 = PrototypeState(design=Design.paper())
    s1 = _run(h, s0, lambda s: s.with_design_values("springs", d04=40.0))
    clock.t += 2
    s2 = _run(h, s1, lambda s: s.with_body(80.0, 1.80))
    clock.t += 2
    u1 = h.undo(s2)
    h.note(s2, u1)  # the app notes its own undo: not a step
    u2 = h.undo(u1)
    h.note(u1, u2)
    assert _shared(u2) == _shared(s0) and h.steps == (0, 2)
    r1 = h.redo(u2)
    h.note(u2, r1)
    assert _shared(r1) == _shared(s1) and r1.design.d04 == 40.0 and h.steps == (1, 1)
    clock.t += 0.1  # a new change, even right after the redo, clears what was left to redo
    _run(h, r1, lambda s: s.with_joint(2, 10.0))
    assert h.steps == (2, 0) and not h.can_redo
    assert h.redo(r1) is r1


def test_the_history_keeps_its_limit_and_drops_the_oldest_steps():
    clock = Clock()
    h = History(limit=5, clock=clock)
    states = [PrototypeState(design=Design.paper())]
    for n in range(8):
        clock.t += 1.0
        states.append(_run(h, states[-1], lambda s, n=n: s.with_joint(2, float(n + 1))))
    assert h.steps == (5, 0)
    s = states[-1]
    for back in range(1, 6):
        s = h.undo(s)
        assert s.dtheta_deg[2] == 8.0 - back  # states[-1 - back]
    assert s.dtheta_deg[2] == 3.0 and not h.can_undo  # steps 1-3 were dropped


def test_a_refusal_or_a_message_is_no_step():
    h = History(clock=Clock())
    s = PrototypeState(design=Design.paper())
    s1 = _run(h, s, lambda s: s.with_design_values("springs", d04=999.0))  # refused
    s2 = _run(h, s1, lambda s: s.with_message("springs", "a note"))
    assert s2.revision > s.revision and s2.design == s.design and h.steps == (0, 0)


def test_a_limit_below_one_is_refused():
    with pytest.raises(ValueError, match="limit = 0"):
        History(limit=0)


# ---- on a running app ------------------------------------------------------------------------
def test_undo_sets_every_control_back_and_rebuilds_the_robot():
    with running_app() as app:
        app.pose.h_joints[4].value = 20.0  # a slider moved (its callback runs here)
        app.body.fields["l4"].value = 330.0  # typed, then the pause
        gen = app.scene.generation
        assert app.state.design.l4 == 330.0 and app.history.steps == (2, 0)
        app.undo.undo()
        assert app.state.design.l4 == 307.0 and app.body.h_fields["l4"].value == 307.0
        assert app.body.fields["l4"].h_box.value == "307"
        assert app.scene.generation == gen + 1  # the robot follows the undone length
        assert app.state.dtheta_deg[4] == 20.0 and app.pose.h_joints[4].value == 20.0
        app.undo.undo()
        assert app.state.dtheta_deg == (0.0,) * 6 and app.pose.h_joints[4].value == 0.0
        app.undo.redo()
        assert app.state.dtheta_deg[4] == 20.0 and app.pose.h_joints[4].value == 20.0


def test_a_link_opens_on_another_app_as_one_undoable_step():
    d = Design.paper().replace(d04=40.0, l4=350.0)
    pose = (0.0, -10.0, 20.0, 10.0, -30.0, -60.0)
    with running_app() as app:
        panel = app.panel(LinkPanel)
        assert panel.open(link("http://127.0.0.1:1/", d, pose)) is None
        assert app.state.design == d and app.state.dtheta_deg == pose
        assert panel.token == encode(d, pose)  # the page's link is the design shown
        kept = app.state
        token = encode(d.replace(d04=30.0))
        note = panel.open(token[:10] + ("A" if token[10] != "A" else "B") + token[11:])
        assert note is not None and "check digits do not match" in note, note
        assert "Nothing was changed" in note and app.state is kept
        app.undo.undo()
        assert app.state.design == Design.paper() and app.state.dtheta_deg == (0.0,) * 6


def test_an_applied_optimiser_result_is_one_step_to_undo_and_redo():
    with running_app() as app:
        before = app.state.design
        app.tools.start()
        app.tools.wait(120)
        result = app.tools.result
        assert result is not None and result.design != before
        app.tools.apply()
        assert app.state.design == result.design and app.history.steps == (1, 0)
        app.undo.undo()
        assert app.state.design == before
        assert app.springs.fields["b4"].h_box.value == format_number(before.b4)
        app.undo.redo()
        assert app.state.design == result.design
        assert app.springs.fields["b4"].h_box.value == format_number(result.design.b4)
