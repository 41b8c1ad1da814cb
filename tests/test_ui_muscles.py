"""The Wearer tab's muscle chart, server side (a real ViserServer, no browser): every bar's
figure against an independent call of app.wearer.muscles for the shown pose (the array route,
MuscleResult.group_activation, to the display's rounding), the chart following the pose, the
plain figure, and the tab without the optional extra."""

from __future__ import annotations

import html
import re

import numpy as np
import pytest
from helpers_ui import running_app

from app import Design

pytest.importorskip(
    "myo_sim", reason="the optional muscles extra (myo-sim) is not installed: "
    "pip install 'exoproto[muscles]'"
)  # fmt: skip

from app.ui.readouts.muscles import SHOULDER, slug  # noqa: E402
from app.wearer.muscles import CASES, GROUPS, muscles  # noqa: E402
from app.wearer.muscles.model import ABSENT_GROUPS, MUSCLES  # noqa: E402

PAPER = Design.paper()


def _bars(html: str) -> dict[tuple[str, str], float]:
    return {
        (g, c): float(v)
        for g, c, v in re.findall(
            r'data-testid="muscle-([a-z-]+)-(unassisted|springs_only|motors_on)"[^>]*>([\d.]+)%',
            html,
        )
    }


def _check(proto, dtheta_deg):
    page = proto.wearer.h_muscles.content
    shown = _bars(page)
    res = muscles(PAPER, np.radians(dtheta_deg))
    for case in CASES:
        ref = res.group_activation(case)
        for g in GROUPS:
            if g in ABSENT_GROUPS:
                assert ref[g] is None
                continue
            assert shown[(slug(g), case)] == pytest.approx(100 * ref[g][0], abs=0.051), (g, case)
    # the plain figure: the deltoid's and the rotator cuff's force-weighted share
    sel = [j for j, (_, g) in enumerate(MUSCLES) if g in SHOULDER]
    f = res.force[0, sel]
    alone = res.activation["unassisted"][0, sel] @ f / f.sum()
    springs = res.activation["springs_only"][0, sel] @ f / f.sum()
    less = re.search(r'data-testid="wearer-muscles-less">([^<]*)<', page).group(1)
    assert (
        less
        == f"the shoulder muscles work {100 * (1 - springs / alone):.0f}% less with the springs"
    )
    assert "model activation, not EMG" in page
    assert "not in MyoArm" in page  # the trapezius: said, not drawn


def test_the_chart_follows_the_pose():
    with running_app(PAPER) as proto:
        proto.wearer.wait()
        _check(proto, (0.0,) * 6)
        pose = (0.0, -10.0, 10.0, 10.0, -20.0, -40.0)
        proto.apply(lambda s: s.with_pose(pose), sync="joints")
        proto.wearer.wait()
        _check(proto, pose)


def test_without_the_extra_the_tab_says_how_to_install(monkeypatch):
    import app.wearer.muscles as mus

    monkeypatch.setattr(mus, "available", lambda: False)
    with running_app(PAPER) as proto:
        proto.wearer.wait()
        text = html.unescape(proto.wearer.h_muscles.content)
        assert "To see the muscles: pip install 'exoproto[muscles]'" in text
        assert 'data-testid="wearer"' in proto.wearer.h_readout.content  # the rest works
