"""The shoulder relief map (app.studies.relief_map) and its words (app.ui.readouts.relief): the
map's numbers against the wearer report for the same poses (app.wearer.wearer_report, the other
call path into the coupled model), its classes against the thresholds typed in here, and the
legend's counts against the map's reliefs counted here."""

from __future__ import annotations

import re

import numpy as np
import pytest

from app import Design
from app.model.evaluate import evaluate
from app.studies import relief_map as rm
from app.studies.workspace import sample_wearable_increments, wearable
from app.ui.readouts.relief import (
    RELIEF_CLASSES,
    hinder_picture,
    hinder_where,
    overhead_sentence,
    relief_legend,
    relief_rgb,
)
from app.wearer import wearer_report

N = 120


@pytest.fixture(scope="module")
def paper_map() -> rm.ReliefMap:
    return rm.relief_map(Design.paper(), N)


def test_map_equals_the_wearer_report_at_the_same_poses(paper_map):
    d = Design.paper()
    # the poses: the first N wearable draws of seed 0, all wearable
    np.testing.assert_array_equal(paper_map.dtheta_rad, sample_wearable_increments(d, N, seed=0))
    assert wearable(d, paper_map.dtheta_rad).all()
    doc = wearer_report(d, paper_map.dtheta_rad)  # the elastic reading, springs only at rest
    alone = np.asarray(doc["shoulder_moment_nmm"]["unassisted"])
    springs = np.asarray(doc["shoulder_moment_nmm"]["springs_only"])
    # the report rounds to 0.001 N*mm
    np.testing.assert_allclose(paper_map.alone_nmm, alone, atol=6e-4, rtol=0)
    np.testing.assert_allclose(paper_map.springs_nmm, springs, atol=6e-4, rtol=0)
    # per pose relief from the report's moments; >= 300 N*mm unassisted here, so the rounding
    # moves it by < 100 * 1e-3 / 300 %
    assert alone.min() > 300.0
    np.testing.assert_allclose(paper_map.relief_pct, 100 * (1 - springs / alone), atol=1e-3)
    # the report's mean relief is the relief of the mean moments over the same poses
    mean = 100 * (1 - paper_map.springs_nmm.mean() / paper_map.alone_nmm.mean())
    assert doc["relief"]["shoulder_springs_only"]["mean_pct"] == pytest.approx(mean, abs=0.006)
    # the hand's points are the model's end effector Q at those poses
    np.testing.assert_allclose(paper_map.Q_m, evaluate(d, paper_map.dtheta_rad).Q, atol=1e-12)


def test_map_in_chunks_equals_one_call(monkeypatch, paper_map):
    seen = []
    monkeypatch.setattr(rm, "CHUNK", 50)
    m = rm.relief_map(Design.paper(), N, progress=seen.append)
    assert seen == pytest.approx([50 / N, 100 / N, 1.0])
    # each pose settles on its own (within coupled.TOL_NM, 0.01 N*mm, whatever its batch)
    np.testing.assert_allclose(m.springs_nmm, paper_map.springs_nmm, atol=0.01, rtol=0)
    np.testing.assert_array_equal(m.alone_nmm, paper_map.alone_nmm)


def test_classes_against_the_thresholds():
    assert (rm.HELPS_PCT, rm.HINDERS_PCT) == (10.0, -10.0)
    relief = [25.0, 10.0, 9.99, 0.0, -9.99, -10.0, -250.0, np.nan]
    want = ["helps", "helps", "same", "same", "same", "hinders", "hinders", "same"]
    assert rm.classify(relief).tolist() == want
    np.testing.assert_array_equal(
        relief_rgb(np.array(want))[[0, 2, 5]], [[25, 113, 194], [173, 181, 189], [232, 89, 12]]
    )


def test_the_legend_counts_the_classes_and_states_the_thresholds(paper_map):
    r = paper_map.relief_pct
    helps, hinders = int((r >= 10).sum()), int((r <= -10).sum())
    assert helps > 0 and hinders > 0 and helps + hinders < N  # every class appears
    html = relief_legend(paper_map.counts(), len(paper_map))
    assert f'data-n="{N}"' in html
    assert f'data-helps="{helps}"' in html and f'data-hinders="{hinders}"' in html
    assert f'data-same="{N - helps - hinders}"' in html
    for name, words in (("helps", "the device helps here"), ("hinders", "it gets in the way")):
        row = re.search(rf'data-testid="relief-class-{name}">(.*?)</div>', html).group(1)
        assert words in row and RELIEF_CLASSES[name][1] in row
    assert "at least 10% less than with no device" in html
    assert "at least 10% more than with no device" in html
    assert "within ±10% of no device" in html
    assert f"one of {N} poses a wearer can take" in html and "springs only" in html


def test_demo_picture_and_words():
    q = np.array([[0.1, 0.0, 0.0], [0.2, -0.1, 0.1], [0.3, 0.1, -0.2]])
    red = np.array([True, False, True])
    svg = hinder_picture(q, red, np.zeros(3))
    assert 'data-red="2"' in svg
    paths = re.findall(r'data-testid="hinder-points" d="([^"]*)"', svg)
    assert len(paths) == 2 and all(p.count("M") == 2 for p in paths)  # two views, 2 red each
    # where it gets in the way most often: bands of >= 20 poses only
    elev = np.r_[np.full(20, 10.0), np.full(20, 45.0), np.full(5, 100.0)]
    elbow = np.r_[np.full(20, 90.0), np.full(25, 10.0)]
    hinders = np.r_[np.ones(15, bool), np.zeros(30, bool)]  # 15 of the 20 low, bent poses
    where = hinder_where(elev, elbow, hinders)
    assert "the arm low, below 30° (75% of those poses)" in where
    assert "the elbow bent past 80° (75% of those poses)" in where
    assert hinder_where(elev, elbow, np.zeros(45, bool)) == ""
    heights = {90: 88.5, 120: 72.4, 150: -164.8}
    s = overhead_sentence(35.59, heights, svg, 2, 3, where)
    assert 'data-pct="36"' in s and 'data-state="ready"' in s and ">36%<" in s
    assert "relieves the shoulder by" in s and "2 of 3 poses" in s
    # one mean must not hide a height where the device adds to the effort: each is said
    assert "88% less effort with the arm raised 90°" in s  # 88.5 rounds half to even
    assert "72% less effort with the arm raised 120°" in s
    assert "2.6 times the effort with the arm raised 150°" in s  # 1 + 1.648
    assert "adds to the effort of" in overhead_sentence(-12.4, {}, None)
    assert 'data-state="working"' in overhead_sentence(-12.4, {}, None)
