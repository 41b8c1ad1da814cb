"""The one-page HTML report (app.io.report_html, ``report --html F``): it parses, holds every
section, prints evaluate's torques at the pose, a unit beside every number, the springs' check
words as their outcomes say, and a picture whose points are the kinematics' points."""

from __future__ import annotations

import copy
import datetime as dt
import json
import re
from html.parser import HTMLParser

import numpy as np
import pytest

from app.cli.main import main
from app.core.units import NMM_PER_NM
from app.design.design import JOINTS, SPRING_JOINTS, Design
from app.design.fields import UNITS
from app.design.kinematics import end_effector, forward, theta_rad
from app.io.report import report
from app.io.report_html import motor_section, report_html, spring_section
from app.model.evaluate import evaluate
from app.model.springs import endpoints, spring_checks
from app.springs.parts import FAILED, PASSED, check_outcome

VOID = {"meta", "br", "hr", "img", "input", "link"}
POSE = (0.0, -15.0, -5.0, 15.0, -45.0, -100.0)  # deg, inside Table 2's ranges
SECTIONS = ("pose", "torques", "springs", "motors", "wearer", "design")


class Node:
    def __init__(self, tag: str, attrs: dict[str, str | None]):
        self.tag, self.attrs = tag, attrs
        self.children: list[Node] = []
        self.parts: list[str] = []

    @property
    def text(self) -> str:
        return "".join(self.parts)

    def walk(self):
        yield self
        for c in self.children:
            yield from c.walk()

    def classes(self) -> set[str]:
        return set((self.attrs.get("class") or "").split())


class Tree(HTMLParser):
    """html.parser into a tree; every start tag must be closed in order (a well-formed page)."""

    def __init__(self, page: str):
        super().__init__(convert_charrefs=True)
        self.root = Node("#root", {})
        self.stack = [self.root]
        self.feed(page)
        self.close()
        assert [n.tag for n in self.stack] == ["#root"], "unclosed elements"

    def handle_starttag(self, tag, attrs):
        node = Node(tag, dict(attrs))
        self.stack[-1].children.append(node)
        if tag not in VOID:
            self.stack.append(node)

    def handle_startendtag(self, tag, attrs):
        self.stack[-1].children.append(Node(tag, dict(attrs)))

    def handle_endtag(self, tag):
        assert self.stack[-1].tag == tag, f"</{tag}> closes <{self.stack[-1].tag}>"
        self.stack.pop()

    def handle_data(self, data):
        for n in self.stack:
            n.parts.append(data)

    def by(self, key: str, value: str) -> Node:
        found = [n for n in self.root.walk() if n.attrs.get(key) == value]
        assert len(found) == 1, f"{key}={value}: {len(found)} elements"
        return found[0]

    def all(self, tag: str) -> list[Node]:
        return [n for n in self.root.walk() if n.tag == tag]


@pytest.fixture(scope="module")
def paper() -> Design:
    return Design()


@pytest.fixture(scope="module")
def rep(paper) -> dict:
    return report(paper)


@pytest.fixture(scope="module")
def page(rep, paper) -> str:
    return report_html(rep, paper, POSE, name="test design", date=dt.date(2026, 12, 22))


@pytest.fixture(scope="module")
def tree(page) -> Tree:
    return Tree(page)


def number(text: str) -> float:
    return float(re.match(r"\s*(-?\d+(?:\.\d+)?)", text).group(1))


def test_the_page_parses_and_holds_every_section(tree, page):
    for key in SECTIONS:
        assert tree.by("id", key).tag == "section"
    assert tree.by("data-testid", "design-name").text == "test design"
    assert tree.by("data-testid", "report-date").text == "2026-12-22"
    # self-contained and print-ready: no external asset, A4 portrait, print rules
    assert not re.search(r"""(src|href)\s*=|url\(|@import""", page)
    assert "size: A4 portrait" in page and "@media print" in page


def test_the_torque_table_is_evaluates_at_the_pose(tree, paper):
    ev = evaluate(paper, np.radians(POSE))
    spring = dict(zip(SPRING_JOINTS, ev.spring[0] * NMM_PER_NM, strict=True))
    for i, j in enumerate(JOINTS):
        for kind, value in (
            ("holding", ev.holding[0, i] * NMM_PER_NM),
            ("balanced", ev.balanced[0, i] * NMM_PER_NM),
        ):
            cell = tree.by("data-testid", f"torque-{j}-{kind}").text
            assert cell.endswith("N·mm")
            assert number(cell) == pytest.approx(value, abs=0.05 + 1e-9), (j, kind)  # 1 decimal
        cell = tree.by("data-testid", f"torque-{j}-spring").text
        if j in spring:
            assert number(cell) == pytest.approx(spring[j], abs=0.05 + 1e-9)
        else:
            assert cell == "no spring"


def test_the_initial_pose_prints_the_typed_torques(rep, paper):
    """At the initial pose the paper's design holds R4 with -6149.0 N*mm, its spring gives
    -6335.8 N*mm and 186.8 N*mm is left (the model's figures, typed in)."""
    tree = Tree(report_html(rep, paper, name="paper", date="2026-12-22"))
    got = {k: tree.by("data-testid", f"torque-R4-{k}").text for k in ("holding", "spring")}
    assert got == {"holding": "-6149.0\u202fN·mm", "spring": "-6335.8\u202fN·mm"}
    assert tree.by("data-testid", "torque-R4-balanced").text == "186.8\u202fN·mm"
    assert tree.by("data-testid", "elbow-flexion").text == "16.0\u202fdeg"  # 106 - 90
    assert tree.by("data-testid", "pose-R1").text == "0.0\u202fdeg"


def test_every_number_cell_has_a_unit(tree):
    cells = [n for n in tree.root.walk() if n.tag == "td" and re.match(r"\s*-?\d", n.text)]
    assert len(cells) > 60
    for cell in cells:
        units = [c for c in cell.walk() if "u" in c.classes()]
        assert len(units) == 1 and units[0].text.strip(), cell.text
    # the design's parameters: every field of the file, each number with its unit
    fields = json.loads(Design().to_json())
    shown = {n.attrs["data-field"]: n for n in tree.root.walk() if "data-field" in n.attrs}
    assert set(shown) == set(fields)
    for key, value in fields.items():
        if isinstance(value, (int, float, list)) and not isinstance(value, bool):
            unit = [c.text for c in shown[key].walk() if "u" in c.classes()]
            assert unit == ["\u202f" + ("fraction" if UNITS[key] == "-" else UNITS[key])], key


def test_the_spring_check_word_follows_the_checks_outcome():
    """d04 = 120 mm is longer than the R4 spring ever gets over R4's range (110.5 mm at its
    shortest in the paper's design): it would be pushed, and the report must not say OK."""
    for d04, word in ((50.0, "OK"), (120.0, "NOT BUILDABLE")):
        design = Design().replace(d04=d04)
        tree = Tree(f"<div>{spring_section(design)}</div>")
        cell = tree.by("data-testid", "check-R4")
        assert cell.text == word
        chk = {c.joint: c for c in spring_checks(design)}["R4"]
        assert (
            cell.attrs["data-outcome"] == check_outcome(chk) == (PASSED if word == "OK" else FAILED)
        )
        assert ("cannot be built" in tree.by("data-testid", "plain-springs").text) == (word != "OK")


def test_the_motor_verdict_says_none_fits_where_none_does(rep):
    tree = Tree(f"<div>{motor_section(rep['motors'])}</div>")
    assert [tree.by("data-testid", f"motor-{j}").text for j in rep["motors"]["joints"]] == [
        "fits x1.25"
    ] * 4
    motors = copy.deepcopy(rep["motors"])
    motors["all_fit"] = False
    motors["joints"]["R2"] |= {"actuator": None, "shortfall": "short by 900 N*mm"}
    tree = Tree(f"<div>{motor_section(motors)}</div>")
    assert tree.by("data-testid", "motor-R2").text == "NONE FITS"
    assert tree.by("data-testid", "motor-R3").text == "fits x1.25"
    assert "short by 900 N*mm" in tree.by("data-testid", "plain-motors").text


def test_the_wearer_block_names_its_reading_and_the_threshold(tree, rep):
    w = rep["wearer"]
    assert w["coupling"] == "elastic"
    assert tree.by("data-testid", "wearer-coupling").attrs["data-coupling"] == "elastic"
    words = tree.by("data-testid", "plain-wearer").text
    assert "elastic cuffs" in words and "13.7\u202fkPa" in words
    assert "Kermavnar" in tree.by("data-testid", "threshold").text
    for mode, cuffs in w["cuffs"]["support"].items():
        for cuff, c in cuffs.items():
            cell = tree.by("data-testid", f"cuff-{mode}-{cuff}").text
            assert cell.endswith("kPa") and number(cell) == pytest.approx(
                c["peak_pressure_kpa"], abs=0.05 + 1e-9
            )


def test_the_pictures_points_are_the_kinematics_points(tree, paper):
    th = theta_rad(paper, np.radians(POSE)[None, :])
    k = forward(paper, th)
    ends = endpoints(paper, k.T_base_frame, th)[0] * 1e3
    want = {"S": k.S[0] * 1e3, "elbow": k.elbow[0] * 1e3, "Q": end_effector(paper, th)[0] * 1e3}
    want |= {f"frame{i}": k.T_base_frame[0, i, :3, 3] * 1e3 for i in range(6)}
    for s, j in enumerate(SPRING_JOINTS):
        want |= {f"{j}-anchor": ends[s, 0], f"{j}-attachment": ends[s, 1]}
    views = [n for n in tree.root.walk() if "data-view" in n.attrs]
    assert [v.attrs["data-axis"] for v in views] == ["x", "y"]
    for view in views:
        h = "xy".index(view.attrs["data-axis"])
        scale = float(view.attrs["data-scale-px-per-mm"])
        ox, oy = map(float, view.attrs["data-origin-px"].split())
        dots = {n.attrs["data-point"]: n for n in view.walk() if "data-point" in n.attrs}
        assert set(dots) == set(want)
        for name, p in want.items():
            a = dots[name].attrs
            got = [float(a[f"data-{c}-mm"]) for c in "xyz"]
            np.testing.assert_allclose(got, p, atol=0.05 + 1e-9, err_msg=name)  # 0.1 mm printed
            # the drawn point: px = origin + scale * (h, -z), printed to 0.1 px
            assert float(a["cx"]) == pytest.approx(ox + scale * p[h], abs=0.06), name
            assert float(a["cy"]) == pytest.approx(oy - scale * p[2], abs=0.06), name


def test_the_cli_writes_the_file(tmp_path, capsys):
    out = tmp_path / "r.html"
    assert main(["report", "--html", str(out), "--pose", *map(str, POSE)]) == 0
    assert capsys.readouterr().out == f"wrote {out}\n"
    tree = Tree(out.read_text(encoding="utf-8"))
    ev = evaluate(Design(), np.radians(POSE))
    assert number(tree.by("data-testid", "torque-R4-holding").text) == pytest.approx(
        ev.holding[0, 4] * NMM_PER_NM, abs=0.05 + 1e-9
    )


@pytest.mark.parametrize(
    ("argv", "said"),
    [
        (["--html", "/nowhere/at/all/r.html"], "--html /nowhere/at/all/r.html is invalid"),
        (["--html", "{tmp}", "--pose", "1", "2"], "--pose: expected 6 numbers"),
        (["--html", "{tmp}/r.html", "--pose", "0", "0", "0", "0", "0", "5"], "--pose D5 = 5"),
        (["--pose", "0", "0", "0", "0", "0", "0"], "--pose is only for the --html report"),
    ],
)
def test_the_cli_refuses_bad_input_in_one_line(argv, said, tmp_path, capsys):
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    assert main(["report", *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and said in err, err
    assert not (tmp_path / "r.html").exists()


def test_the_files_tab_sends_the_report_of_the_pose_shown():
    from helpers_ui import running_app

    with running_app() as proto:
        proto.apply(lambda s: s.with_pose(POSE), sync="all")
        pose = proto.state.dtheta_deg
        assert pose == POSE
        tree = Tree(proto.files.report_html().decode())
    ev = evaluate(Design(), np.radians(pose))
    assert number(tree.by("data-testid", "torque-R4-holding").text) == pytest.approx(
        ev.holding[0, 4] * NMM_PER_NM, abs=0.05 + 1e-9
    )
    assert tree.by("data-testid", "design-name").text == "the design in the browser"


def test_a_part_that_breaks_a_rule_says_so_and_names_the_rule():
    """examples/springs-parts.json: each part stays in its span but its anchor c = 10 mm is
    closer to the joint than the coil's clearance allows (spring_clearance_mm)."""
    from pathlib import Path

    design = Design.load(Path(__file__).parent.parent / "examples" / "springs-parts.json")
    tree = Tree(f"<div>{spring_section(design)}</div>")
    for chk in spring_checks(design):
        cell = tree.by("data-testid", f"check-{chk.joint}")
        assert (cell.text, cell.attrs["data-outcome"]) == ("RULE NOT MET", check_outcome(chk))
    assert tree.root.text.count("(spring_clearance_mm") == 3
    assert "installation rule is not met" in tree.by("data-testid", "plain-springs").text
