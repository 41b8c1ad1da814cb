"""The browser's spring optimiser is the CLI's (issue 29, item 2): for the same design file and
task the Design tools tab returns the design ``python -m app optimize-springs`` writes, with the
CLI's defaults (catalogue parts, the installation rules), and idealised springs only when
picked; an idealised result is labelled so in the result table, in the applied design's
readouts and in the report of that design. A real ViserServer without a browser, driven through
its GUI handles; the CLI runs as a subprocess, an independent route to the same function."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import pytest
from helpers_ui import running_app

from app import Design
from app.io.report import report
from app.io.report_text import format_report
from app.ui.panels.tools import KINDS
from app.ui.readouts.tools import optimiser_result_html

IDEAL = next(k for k, v in KINDS.items() if v == "ideal")
# a design other than the paper's, so that "the same inputs" means the design file too
START = Design.paper().replace(d04=40.0, payload_kg=0.5)


def _cli(tmp_path, design: Design, *flags: str) -> tuple[Design, dict]:
    """Run the CLI on ``design`` (written to a file): the design it writes and its JSON."""
    src, out = tmp_path / "start.json", tmp_path / "out.json"
    design.save(src)
    proc = subprocess.run(
        [sys.executable, "-m", "app", "optimize-springs", "--design", str(src), "--out", str(out)]
        + [*flags, "--json"],
        capture_output=True,
        text=True,
        timeout=300,
        check=True,
    )
    return Design.load(out), json.loads(proc.stdout)


def _browser(app, kind: str | None = None):
    if kind is not None:
        app.tools.h_kind.value = kind
    app.tools.start()
    app.tools.wait(300)
    assert app.tools.result is not None, app.tools.h_result.content
    return app.tools.result


def _cells(html: str, prefix: str) -> dict[str, str]:
    return dict(re.findall(rf"data-testid=.{prefix}-(R\d).[^>]*>(.*?)</td>", html))


@pytest.mark.parametrize("ideal", [False, True], ids=["parts", "ideal"])
def test_the_browser_returns_what_the_cli_writes_for_the_same_design(tmp_path, ideal):
    written, doc = _cli(tmp_path, START, *(["--ideal"] if ideal else []))
    with running_app(START) as app:
        result = _browser(app, IDEAL if ideal else None)
        # the same design, field for field (the CLI's went through a file and back)
        assert result.design.to_dict() == written.to_dict()
        assert result.idealised is ideal
        parts = [written.spring_part(j)[0] for j in ("R1", "R4", "R5")]
        assert all(p is None for p in parts) if ideal else all(p is not None for p in parts)
        # the table's figures are the CLI's, to the table's rounding
        html = app.tools.h_result.content
        shown = _cells(html, "opt")
        for row in doc["springs"]:
            value = float(re.match(r"<b>(-?\d+)</b>", shown[row["joint"]]).group(1))
            assert value == pytest.approx(row["after_nmm"], abs=0.5)
        # the notes: R4 is no better on parts (the CLI's note), said in the page too
        worse = [r["joint"] for r in doc["springs"] if r["after_nmm"] > r["before_nmm"]]
        notes = re.findall(r"data-testid=.optimiser-note.>(R\d):", html)
        assert notes == worse


def test_the_default_is_catalogue_parts_and_apply_sets_them_all():
    with running_app() as app:
        assert KINDS[app.tools.h_kind.value] == "parts"
        before = app.state.design
        result = _browser(app)
        assert 'data-kind="parts"' in app.tools.h_result.content
        app.tools.apply()
        assert app.state.design == result.design  # every spring key, parts and adjusters too
        springs = app.live.h_springs.content
        for j in ("R1", "R4", "R5"):
            part = result.design.spring_part(j)[0]
            assert re.search(rf'data-testid="kind-{j}" title="{part.part}"[^>]*>part<', springs)
        app.tools.undo()
        assert app.state.design == before


def test_an_idealised_run_is_labelled_in_the_table_the_readouts_and_the_report():
    with running_app() as app:
        result = _browser(app, IDEAL)
        html = app.tools.h_result.content
        assert 'data-kind="ideal"' in html and "Idealised springs" in html
        assert len(re.findall(r"→ idealised<", html)) == 3
        what = _cells(html, "opt-what")
        for j in ("R1", "R4", "R5"):
            # c on its 10 mm bound stretches each spring past 4.5 times: a warning, never OK
            assert what[j].startswith("idealised spring · ") and "WARNING: stretched" in what[j]
            assert "OK" not in what[j]
        app.tools.apply()
        springs = app.live.h_springs.content
        kinds = re.findall(r'data-testid="kind-(R\d)"[^>]*>([a-z]+)<', springs)
        assert kinds == [("R1", "idealised"), ("R4", "idealised"), ("R5", "idealised")]
        text = format_report(report(app.state.design))
    assert app.state.design == result.design
    for n in "145":
        assert re.search(rf"k{n} = [\d.]+  \(idealised: no catalogue part\)", text)
    table = text[text.index("Springs over the whole") :]
    assert len(re.findall(r"\n  R\d +idealised ", table)) >= 3
    assert "OK:" not in table.split("Stock tolerances")[0]


def test_the_result_table_says_the_kind_and_each_check_as_typed_in():
    """optimiser_result_html of typed-in rows: the heading and the arrow say the kind; a part's
    row names the part and its adjuster; a check's word and colour are its outcome's."""
    row = {
        "joint": "R4",
        "b": (250.0, 283.3),
        "c": (30.0, 43.2),
        "d0": (50.0, 139.6),
        "k": (2.0, 1.087),
        "motor": (433.9, 481.8),
        "cable": 15.1,
    }
    parts = optimiser_result_html(
        [{**row, "part": "ES-3.20-35.2-30", "verdict": "OK", "outcome": "passed",
          "words": "within its working span"}],
        "peak", 3003, idealised=False, notes=["R4: no better"],
    )  # fmt: skip
    assert 'data-kind="parts"' in parts and "→ optimised<" in parts and "idealised" not in parts
    what = _cells(parts, "opt-what")["R4"]
    assert what.startswith("part ES-3.20-35.2-30, adjuster 15.1 mm · ")
    assert "OK: within its working span" in what and "#2f9e44" in what
    assert re.search(r"opt-R4.>(.*?)</td>", parts).group(1) == "<b>482</b> (+11%)"
    assert "R4: no better" in parts
    ideal = optimiser_result_html(
        [{**row, "part": None, "verdict": "WARNING", "outcome": "warning",
          "words": "stretched to 5.7 times its free length"}],
        "peak", 3003, idealised=True,
    )  # fmt: skip
    assert 'data-kind="ideal"' in ideal and "→ idealised<" in ideal
    what = _cells(ideal, "opt-what")["R4"]
    assert what.startswith("idealised spring · ") and "WARNING: stretched" in what
    assert "#2f9e44" not in what  # not the colour of a passed check
