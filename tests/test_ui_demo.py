"""Demo mode's content (issue 29, item 4): the clinician's three questions in plain words, one
figure each (the shoulder, the elbow, the cuffs' comfort against the discomfort threshold and its
source), one line per movement, no technical labels. The readout functions with typed-in
numbers; the panel's numbers against independent calls of app.wearer (wearer_report, the
Wearer tab's and the report's route) and the wearer note's figures; the scene's labels off in
demo mode on its page alone, server side."""

from __future__ import annotations

import re

import numpy as np
import pytest
from helpers_ui import running_app

from app import Design, evaluate
from app.design.actuators import load_catalogue
from app.ui.panels.demo import describe, wearer_figures
from app.ui.readouts.demo import (
    WearerFigures,
    comfort_figure,
    demo_figures,
    movement_line,
    relief_figure,
)
from app.wearer import Cuffs, wearer_report

PAPER = Design.paper()
POSE = (0.0, -10.0, 30.0, 20.0, -40.0, -80.0)  # deg: the arm raised and the elbow bent


def _text(html: str) -> str:
    return re.sub(r"\s+", " ", re.sub(r"<[^>]+>", " ", html)).strip()


# ---- the readout functions, typed-in numbers -------------------------------------------------
@pytest.mark.parametrize(
    ("elevation", "plane", "elbow", "line"),
    [
        ((74, 107), (90, 48), (16, 6), "Arm up to 107°, out to the side; elbow straight"),
        ((74, 95), (90, 137), (16, 11), "Arm up to 95°, across the body; elbow straight"),
        ((74, 118), (90, 108), (16, 71), "Arm up to 118°, forward; elbow bends to 71°"),
        ((120, 60), (40, 100), (90, 30), "Arm down to 60°, inward; elbow straightens to 30°"),
        ((80, 84), (0, 10), (40, 50), "Arm held at 84°; elbow bent 45°"),
    ],
)
def test_a_movement_is_said_in_one_line(elevation, plane, elbow, line):
    assert movement_line(elevation, plane, elbow) == line


def test_the_shoulder_and_elbow_figures_say_less_or_more_effort():
    less = relief_figure("shoulder", 65.4, " here")
    assert _text(less) == "Your shoulder : 65% less effort here"
    assert 'data-pct="65%"' in less and 'data-more="0"' in less and "#2f9e44" in less
    more = relief_figure("elbow", -12.4, " over Mov 2")
    assert _text(more) == "Your elbow : 12% more effort over Mov 2"
    assert 'data-more="1"' in more and "#e03131" in more
    assert _text(relief_figure("elbow", None, " here")) == "Your elbow : needs no effort here"
    # over twice the effort: how many times, not a share past 100%
    assert _text(relief_figure("elbow", -924.0, " here")) == "Your elbow : 10× the effort here"
    assert _text(relief_figure("elbow", -100.0, " here")) == "Your elbow : 100% more effort here"


@pytest.mark.parametrize(
    ("kpa", "level", "feel"),
    [(3.2, "below discomfort", "comfortable"), (13.7, "discomfort", "uncomfortable"),
     (60.0, "pain", "painful")],
)  # fmt: skip
def test_comfort_is_the_cuff_pressure_against_the_discomfort_threshold_with_its_source(
    kpa, level, feel
):
    html = comfort_figure(kpa, "forearm", " here")
    text = _text(html)
    assert f'data-level="{level}"' in html and f"{kpa:.0f} kPa here, {feel}" in text
    assert "forearm cuff presses" in text and "discomfort from 13.7 kPa" in text
    # the source, its body site and that none is for the arm (Kermavnar et al. 2020, at the knee)
    assert "Kermavnar et al., Ergonomics 63:618, 2020 (lower limb, cuff at the knee; none" in text
    # the bar: filled to kpa / 52.9 (where pain starts), its tick at 13.7 / 52.9 = 26%
    assert f"width:{min(kpa / 52.9, 1.0) * 100:.0f}%" in html and "left:26%" in html


def test_the_figures_come_in_the_clinicians_order_without_technical_labels():
    ev = evaluate(PAPER, np.radians(POSE))
    figs = WearerFigures(64.6, 95.2, 8.4, "upper_arm", "Mov 3")
    html = demo_figures(ev, load_catalogue(), figs)
    text = _text(html)
    assert html.index("demo-shoulder") < html.index("demo-elbow") < html.index("demo-comfort")
    assert "65% less effort over Mov 3" in text and "95% less effort over Mov 3" in text
    assert "upper-arm cuff presses 8 kPa over Mov 3, comfortable" in text
    # one of "weight carried" and "effort taken off" is kept, and said what it means
    assert "weight" not in text.lower() and "Effort: what your muscles do" in text
    # no joint names, torques or units of the designer's
    assert not re.search(r"\bR\d\b|N·m|N·mm|Motor use", text), text


# ---- the panel's numbers against app.wearer ----------------------------------------------------
def test_the_figures_at_a_pose_are_the_wearer_tabs():
    x = np.radians(POSE)
    figs = wearer_figures(PAPER, x[None], Cuffs())
    # the Wearer tab's document (its default reading: the device at rest against the arm),
    # motors on for the cuffs
    doc = wearer_report(PAPER, x)
    assert doc["coupling"] == "elastic"
    assert figs.shoulder_pct == pytest.approx(doc["relief"]["shoulder_springs_only"]["mean_pct"],
                                              abs=0.005)  # fmt: skip
    assert figs.elbow_pct == pytest.approx(doc["relief"]["elbow_springs_only"]["mean_pct"],
                                           abs=0.005)  # fmt: skip
    kpa = {c: doc["cuffs"][c]["pressure_kpa"][0] for c in ("upper_arm", "forearm")}
    assert figs.cuff == max(kpa, key=kpa.get)
    assert figs.cuff_kpa == pytest.approx(max(kpa.values()), abs=5e-4)


def test_the_figures_over_a_movement_are_its_mean_relief_and_its_highest_pressure():
    from app.io.report_wearer import ELASTIC_SAMPLES
    from app.studies.movements import paper_movement

    x = paper_movement("mov3").dtheta_rad
    figs = wearer_figures(PAPER, x, Cuffs(), "Mov 3")
    # the report's wearer block reads Mov 3 at ELASTIC_SAMPLES poses: the same figures
    sub = paper_movement("mov3", samples=ELASTIC_SAMPLES).dtheta_rad
    doc = wearer_report(PAPER, sub)
    for part in ("shoulder", "elbow"):
        want = doc["relief"][f"{part}_springs_only"]["mean_pct"]
        assert getattr(figs, f"{part}_pct") == pytest.approx(want, abs=0.005)
    peak = max(max(doc["cuffs"][c]["pressure_kpa"]) for c in ("upper_arm", "forearm"))
    assert figs.cuff_kpa == pytest.approx(peak, abs=5e-4) and figs.movement == "Mov 3"
    # docs/wearer.md, the paper's design: Mov 3's shoulder relief with the springs only, 53%
    assert round(figs.shoulder_pct) == 53


def test_mov_3_is_said_with_the_wearer_notes_elbow():
    """The wearer note: the elbow is bent 16° at the initial pose and 71° at the end of Mov 3;
    the arm rises from 74° to 118° (the report's range of humeral elevation, 74-118°)."""
    from app.studies.movements import paper_movement

    assert describe(PAPER, paper_movement("mov3").dtheta_rad) == (
        "Arm up to 118°, forward; elbow bends to 71°"
    )


# ---- the panel, server side --------------------------------------------------------------------
class _OwnScene:
    """A page's own scene (viser's ``client.scene``) without a browser: the labels it adds, by
    name (a page's own node takes the place of a shared one of the same name for that page)."""

    def __init__(self):
        self.labels: dict[str, _OwnLabel] = {}

    def add_label(self, name: str, text: str, *, visible: bool = True, **_props) -> _OwnLabel:
        self.labels[name] = _OwnLabel(self, name, text, visible)
        return self.labels[name]


class _OwnLabel:
    def __init__(self, scene: _OwnScene, name: str, text: str, visible: bool):
        self.scene, self.name, self.text, self.visible = scene, name, text, visible

    def remove(self) -> None:
        del self.scene.labels[self.name]


def test_demo_mode_shows_one_line_per_movement_and_hides_the_scenes_labels_on_its_page():
    """The scene's labels are shared by every page, and a shared node's visibility is the same
    on every page (viser 1.1.1): a page in demo mode hides them for itself alone, each under a
    hidden label of its own of the same name; the shared labels, and another page's view of
    them, stay as they are."""
    from app.ui.panels.demo import DemoView

    with running_app() as app:
        app.pose.h_joints[5].value = POSE[5]
        app.pose.h_joints[4].value = POSE[4]
        labelled = [j for j, h in app.load.labels.items() if h.visible]
        assert labelled and app.wearer.scene.label.visible  # the designer's view has them
        technical = sorted(
            [f"{app.scene.robot.frame_name(j)}/load_label" for j in app.load.labels]
            + ["/wearer/misalignment_label"]
        )
        assert sorted(app.technical_labels()) == technical
        scene, other_scene = _OwnScene(), _OwnScene()
        page = app.open_page(app.server.gui, scene)  # type: ignore[arg-type]
        other = app.open_page(app.server.gui, other_scene)  # type: ignore[arg-type]
        demo = page.part(DemoView)
        demo.h_switch.value = True
        assert demo.on and not other.part(DemoView).on
        assert sorted(scene.labels) == technical == app.hidden_labels(page)
        assert not any(h.visible for h in scene.labels.values())
        assert other_scene.labels == {}  # the other page sees the shared labels
        assert [j for j, h in app.load.labels.items() if h.visible] == labelled
        assert app.wearer.scene.label.visible
        assert all(r.visible for r in app.load.rings.values())  # the rings stay
        assert set(demo._lines) == set(app.player.movements)
        for name, h in demo._lines.items():
            mov = app.player.movements[name]
            assert _text(h.content) == describe(app.state.design, mov.dtheta_rad)
        html = demo.h_figures.content
        assert "weight" not in _text(html).lower()
        app.pose.h_joints[4].value = 0.0  # an update while the demo is on keeps them hidden
        assert sorted(scene.labels) == technical
        demo.h_switch.value = False
        assert scene.labels == {} and app.hidden_labels(page) == []  # the shared ones again


# ---- the shoulder muscles' figure (issue 26, item 5: the muscles extra) -----------------------
def test_the_muscles_figure_is_the_wearer_tabs_chart_share():
    """Demo's "the shoulder muscles work X% less" against the Wearer tab's route: the JSON
    document of app.wearer.muscles (per muscle: group, force at full activation, activation
    per case) summed by app.ui.readouts.muscles.less_pct."""
    pytest.importorskip("myo_sim", reason="the muscles extra (myo-sim) is not installed")
    from app.ui.readouts.muscles import less_pct
    from app.wearer.muscles import muscles, muscles_doc

    x = np.radians(POSE)[None]
    figs = wearer_figures(PAPER, x, Cuffs(), None, with_muscles=True)
    doc = muscles_doc(muscles(PAPER, x, Cuffs()))[0]
    assert figs.muscles_pct is not None
    # the document rounds activations to 1e-6 (a share of ~0.05: ~1e-3 of a percent at most)
    assert figs.muscles_pct == pytest.approx(less_pct(doc), abs=1e-3)
    text = _text(demo_figures(evaluate(PAPER, x), load_catalogue(), figs))
    said = "less" if figs.muscles_pct >= 0 else "more"
    assert f"the shoulder muscles work {abs(figs.muscles_pct):.0f}% {said}" in text
    assert "not a measurement" in text
    # before the model is loaded the figure says it is being worked out; without the extra,
    # nothing (it is optional)
    waiting = wearer_figures(PAPER, x, Cuffs(), None, with_muscles=False)
    assert waiting.muscles_pct is None and waiting.muscles_note == "working"
    assert "working out" in _text(demo_figures(evaluate(PAPER, x), load_catalogue(), waiting))
    plain = WearerFigures(10.0, 5.0, 3.0, "forearm")
    assert "demo-muscles" not in demo_figures(evaluate(PAPER, x), load_catalogue(), plain)


def test_a_demo_page_gets_the_muscles_figure_once_the_model_is_loaded():
    pytest.importorskip("myo_sim", reason="the muscles extra (myo-sim) is not installed")
    import time

    from app.ui.panels.demo import DemoView

    with running_app() as app:
        view = app.open_page().part(DemoView)
        view.show(True)
        t0 = time.monotonic()
        while 'data-testid="demo-muscles" data-pct="' not in view.h_figures.content or (
            'data-pct=""' in view.h_figures.content
        ):
            assert time.monotonic() - t0 < 120, view.h_figures.content
            time.sleep(0.2)
        shown = re.search(r'demo-muscles" data-pct="(\d+)%"', view.h_figures.content).group(1)
        x = np.radians(app.state.dtheta_deg)[None]
        want = wearer_figures(app.state.design, x, Cuffs(), None, with_muscles=True).muscles_pct
        assert shown == f"{abs(want):.0f}"
