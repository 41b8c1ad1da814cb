"""The Wearer tab, the wearer in the scene, the range-of-motion limit on the pose sliders and
demo mode's relief, server side: a real ViserServer without a browser, driven through its GUI
handles (setting a handle's value fires its callbacks as a browser change does). Every number
shown is compared with an independent call of app.wearer.wearer_report / app.evaluate for the
same pose, to the display's rounding. Also the one new function of app.wearer.anatomy,
``joint_rom_intervals``, against its closed form and a dense independent scan of within_rom."""

from __future__ import annotations

import re

import numpy as np
import pytest
from helpers_ui import running_app

from app import Design, evaluate
from app.design.kinematics import forward, theta_rad
from app.ui.panels.demo import DemoView
from app.ui.readouts.wearer import PRESSURE_RGB
from app.wearer import anatomy, moments, shoulder, wearer_report
from app.wearer.anatomy import joint_rom_intervals, within_rom

PAPER = Design.paper()
POSES = (  # increments, deg: initial; raised and bent; arm swung in and lowered
    (0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    (0.0, -10.0, 30.0, 20.0, -40.0, -80.0),
    (5.0, -20.0, -30.0, 40.0, 30.0, -120.0),
)


@pytest.fixture
def fresh():
    """A fresh app per test (tests/helpers_ui.py): the initial pose, follow off, the demo off,
    its wearer readout computed."""
    with running_app(PAPER) as proto:
        proto.wearer.wait()
        assert proto.state.dtheta_deg == (0.0,) * 6
        assert proto.wearer.h_follow.value is False
        yield proto


def _cell(html: str, testid: str) -> str:
    m = re.search(rf'data-testid="{testid}"[^>]*>([^<]*)<', html)
    assert m, f"{testid} not in readout"
    return m.group(1)


def _number(html: str, testid: str) -> float:
    return float(re.match(r"\s*(-?[\d.]+)", _cell(html, testid)).group(1))


def _show(app, dtheta_deg) -> None:
    app.apply(lambda s: s.with_pose(dtheta_deg), sync="joints")  # the API: not limited
    app.wearer.wait()


# ---- joint_rom_intervals ------------------------------------------------------------------
def test_elbow_limit_is_the_closed_form():
    """R5's interval given R4 is [th4 - 150, th4 - 0] deg (the flexion th4 - th5 in AAOS's
    0-150 deg) cut to Table 2; R4's given R5 is [th5 + 0, th5 + 150] deg, exactly."""
    th0 = np.radians(PAPER.theta0_deg)
    lo_t, hi_t = np.radians(PAPER.dtheta_min_deg), np.radians(PAPER.dtheta_max_deg)
    for d4 in (-60.0, -20.0, 0.0, 35.0, 70.0):
        x = np.radians([0, 0, 0, 0, d4, -50.0])
        (lo, hi), *rest = joint_rom_intervals(PAPER, x, 5)
        assert rest == []
        th4 = th0[4] + x[4]
        assert lo == pytest.approx(max(lo_t[5], th4 - np.radians(150) - th0[5]), abs=1e-12)
        assert hi == pytest.approx(min(hi_t[5], th4 - th0[5]), abs=1e-12)
    x = np.radians([0, 0, 0, 0, 0, -100.0])
    ((lo, hi),) = joint_rom_intervals(PAPER, x, 4)
    th5 = th0[5] + x[5]
    assert lo == pytest.approx(max(lo_t[4], th5 - th0[4]), abs=1e-12)
    assert hi == pytest.approx(min(hi_t[4], th5 + np.radians(150) - th0[4]), abs=1e-12)


def _random_poses(n, seed):
    rng = np.random.default_rng(seed)
    return np.radians(rng.uniform(PAPER.dtheta_min_deg, PAPER.dtheta_max_deg, (n, 6)))


@pytest.mark.parametrize("rom", [None, "male", "female"])
def test_intervals_agree_with_a_dense_scan_of_within_rom(rom):
    """Inside the intervals every scanned value is wearable, outside none is (away from the
    ends by 1e-6 rad), for every joint at random poses; the ends themselves are wearable and a
    step of 1e-7 rad past an end that is not Table 2's is not."""
    checked_edges = 0
    for x in _random_poses(25, seed=3):
        for j in range(6):
            intervals = joint_rom_intervals(PAPER, x, j, rom)
            lo, hi = np.radians(PAPER.dtheta_min_deg[j]), np.radians(PAPER.dtheta_max_deg[j])
            grid = np.linspace(lo, hi, 4001)
            poses = np.repeat(x[None, :], len(grid), 0)
            poses[:, j] = grid
            ok = within_rom(PAPER, poses, rom)
            inside = np.zeros(len(grid), bool)
            near = np.zeros(len(grid), bool)
            for a, b in intervals:
                assert lo <= a <= b <= hi
                inside |= (grid >= a) & (grid <= b)
                near |= (np.abs(grid - a) < 1e-6) | (np.abs(grid - b) < 1e-6)
                for end, outward in ((a, -1e-7), (b, 1e-7)):
                    p = x.copy()
                    p[j] = end
                    assert within_rom(PAPER, p, rom)[0], (j, end)
                    if lo < end + outward < hi:
                        p[j] = end + outward
                        assert not within_rom(PAPER, p, rom)[0], (j, end)
                        checked_edges += 1
            assert np.array_equal(ok[~near], inside[~near]), j
    assert checked_edges > 20  # the ends inside Table 2 were really tried


def test_intervals_refuse_a_bad_joint():
    with pytest.raises(Exception, match="joint"):
        joint_rom_intervals(PAPER, np.zeros(6), 6)


# ---- the tab's numbers --------------------------------------------------------------------
@pytest.mark.parametrize("pose", POSES)
def test_every_number_equals_wearer_report(fresh, pose):
    app = fresh
    _show(app, pose)
    html = app.wearer.h_readout.content
    x = np.radians(pose)
    doc = wearer_report(PAPER, x)  # an independent call, the defaults the tab uses
    ev = evaluate(PAPER, x)
    flex = float(np.degrees(ev.theta[0, 4] - ev.theta[0, 5]))  # th4 - th5, from evaluate
    assert _number(html, "wearer-elbow-deg") == pytest.approx(flex, abs=0.5 + 1e-9)
    assert _number(html, "wearer-elevation-deg") == pytest.approx(
        doc["humeral_elevation_deg"][0], abs=0.5 + 1e-9
    )
    for part in ("shoulder", "elbow"):
        for k in ("unassisted", "springs_only", "device"):
            shown = _number(html, f"wearer-{part}-{k}")
            assert shown == pytest.approx(doc[f"{part}_moment_nmm"][k][0], abs=0.5 + 1e-6)
        pct = doc["relief"][f"{part}_springs_only"]["mean_pct"]
        m = re.search(rf'data-testid="wearer-relief-{part}" data-pct="([^"]*)"', html)
        assert m and float(m.group(1)) == pytest.approx(pct, abs=0.5 + 1e-9)
    un = moments.unassisted(PAPER, x).shoulder_magnitude_nmm[0]  # and through moments
    assert _number(html, "wearer-shoulder-unassisted") == pytest.approx(un, abs=0.5 + 1e-6)
    mis = doc["misalignment_mm"][0]
    assert _number(html, "wearer-misalignment-mm") == pytest.approx(mis, abs=0.05 + 1e-9)
    for cuff in ("upper_arm", "forearm"):
        c = doc["cuffs"][cuff]
        assert _number(html, f"wearer-{cuff}-force") == pytest.approx(c["force_n"][0], abs=0.05)
        kpa = _number(html, f"wearer-{cuff}-pressure")
        assert kpa == pytest.approx(c["pressure_kpa"][0], abs=0.05 + 1e-9)
        assert f'data-level="{c["level"][0]}"' in html
    inside = bool(doc["within_rom"][0])
    assert f'data-inside="{int(inside)}"' in html
    assert _cell(html, "wearer-elbow-range").startswith("(normal 0-150°)")


def test_outside_the_range_is_marked(fresh):
    """A pose from the API that over-flexes the elbow is computed and marked, not altered."""
    pose = (0.0, 0.0, 0.0, 0.0, 60.0, -130.0)  # flexion 166 + 60 - 90 ... = 206 deg
    _show(fresh, pose)
    assert fresh.state.dtheta_deg == pose
    html = fresh.wearer.h_readout.content
    assert 'data-inside="0"' in html and "⚠ outside" in html
    assert not within_rom(PAPER, np.radians(pose))[0]


def test_scene_cuffs_and_misalignment_line(fresh):
    app = fresh
    pose = POSES[2]
    _show(app, pose)
    x = np.radians(pose)
    doc = wearer_report(PAPER, x)
    for cuff, handle in app.wearer.scene.cuffs.items():
        assert tuple(handle.color) == PRESSURE_RGB[doc["cuffs"][cuff]["level"][0]]
    th = theta_rad(PAPER, x[None, :])
    # the device drawn where it rests against the arm (motors on: the cuffs' default support)
    rest = np.radians(doc["equilibrium"]["motors_on"]["dtheta_deg"])
    kin = forward(PAPER, np.radians(PAPER.theta0_deg) + rest)
    S = app.scene.to_world(kin.S[0])
    centre = app.scene.to_world(shoulder.centre_m(PAPER, th)[0])
    seg = np.asarray(app.wearer.scene.misalignment.points)[0]
    assert np.allclose(seg[0], S, atol=1e-6) and np.allclose(seg[1], centre, atol=1e-6)
    assert np.linalg.norm(seg[1] - seg[0]) * 1e3 == pytest.approx(
        doc["misalignment_mm"][0], abs=1e-3
    )
    assert (
        app.wearer.scene.label.text == f"shoulder misalignment {doc['misalignment_mm'][0]:.0f} mm"
    )
    # the upper-arm cuff sits on the arm line at its position from S
    up = np.asarray(app.wearer.scene.cuffs["upper_arm"].position)
    u4 = (kin.elbow[0] - kin.S[0]) / (PAPER.l4 * 1e-3)
    want = app.scene.to_world(kin.S[0] + doc["cuffs"]["upper_arm"]["position_mm"] * 1e-3 * u4)
    assert np.allclose(up, want, atol=2e-5)


# ---- the sliders keep to the range of motion ------------------------------------------------
def test_r5_slider_stops_at_full_flexion(fresh):
    app = fresh
    app.pose.h_joints[4].value = 40.0  # th4 = 146 deg
    app.pose.h_joints[5].value = -140.0  # th5 = -50: the elbow would bend to 196 deg
    # the limit: flexion th4 - th5 = 150 deg -> th5 = -4 deg -> increment -94 deg, exactly
    assert app.state.dtheta_deg[4] == 40.0
    assert app.state.dtheta_deg[5] == pytest.approx(-94.0, abs=1e-9)
    assert app.pose.h_joints[5].value == pytest.approx(-94.0, abs=1e-9)
    ev = evaluate(app.state.design, np.radians(app.state.dtheta_deg))
    assert np.degrees(ev.theta[0, 4] - ev.theta[0, 5]) == pytest.approx(150.0, abs=1e-9)
    assert within_rom(app.state.design, np.radians(app.state.dtheta_deg))[0]
    note = app.pose.h_error.content
    assert "R5: -140° would bend the elbow to 196° (normal 0-150°)" in note
    assert "stopped at -94.0°, the limit" in note
    app.wearer.wait()
    html = app.wearer.h_readout.content
    assert _cell(html, "wearer-elbow-deg") == "150°" and 'data-inside="1"' in html


def test_r4_slider_stops_at_full_extension(fresh):
    app = fresh
    app.pose.h_joints[4].value = -75.0  # R5 at 0 (th5 = 90): th4 = 31 would hyperextend
    assert app.state.dtheta_deg[4] == pytest.approx(-16.0, abs=1e-9)
    assert "straighten the elbow" in app.pose.h_error.content
    assert anatomy.angles(PAPER, np.radians(app.state.dtheta_deg)).elbow_flexion_deg[
        0
    ] == pytest.approx(0.0, abs=1e-9)
    app.pose.h_joints[5].value = -60.0  # a wearable change clears the note
    assert app.pose.h_error.content == '<div data-testid="joints-error"></div>'


def test_elevation_limit_behind_the_body(fresh):
    """R3 swinging the raised arm in and back stops at the table's elevation limit there (no
    closed form: the boundary narrowed to 1e-12 rad); the note says why."""
    app = fresh
    start = (17.0, 0.0, 39.0, 0.0, 25.0, -79.0)
    app.apply(lambda s: s.with_pose(start), sync="joints")
    x = np.radians(start)
    assert within_rom(PAPER, x)[0]
    p = np.array(start)
    p[3] = 80.0
    assert not within_rom(PAPER, np.radians(p))[0]  # the end of Table 2 is not wearable
    intervals = joint_rom_intervals(PAPER, x, 3)
    ends = np.degrees([e for pair in intervals for e in pair])
    app.pose.h_joints[3].value = 80.0
    got = app.state.dtheta_deg[3]
    assert 0.0 < got < 80.0
    assert got == pytest.approx(min(ends, key=lambda e: abs(e - 80.0)), abs=1e-8)
    assert within_rom(PAPER, np.radians(app.state.dtheta_deg))[0]
    p[3] = got + 1e-6
    assert not within_rom(PAPER, np.radians(p))[0]  # the limit, not short of it
    assert "raise the upper arm" in app.pose.h_error.content
    assert "stopped at" in app.pose.h_error.content


# ---- follow the shoulder --------------------------------------------------------------------
def test_follow_lowers_the_misalignment_readout(fresh):
    app = fresh
    app.pose.h_joints[5].value = -60.0
    app.pose.h_joints[4].value = 60.0  # the arm raised far: the wearer's shoulder rises
    start = app.state.dtheta_deg
    assert start == (0.0, 0.0, 0.0, 0.0, 60.0, -60.0)  # the elbow bent 136 deg
    app.wearer.wait()
    shown = _number(app.wearer.h_readout.content, "wearer-misalignment-mm")
    # without follow the tab shows the device at rest against the arm (elastic cuffs)
    elastic = wearer_report(PAPER, np.radians(start))["misalignment_mm"][0]
    assert shown == pytest.approx(elastic, abs=0.05 + 1e-9)
    before = shoulder.misalignment(PAPER, np.radians(start)).mm[0]  # R0, R1 left as they are
    assert before > 10.0
    app.wearer.h_follow.value = True
    app.wearer.wait()
    # following the shoulder is the rigid reading's bound, and it lowers that reading
    after = _number(app.wearer.h_readout.content, "wearer-misalignment-mm")
    assert after < before - 5.0
    x = np.radians(app.state.dtheta_deg)
    assert after == pytest.approx(shoulder.misalignment(PAPER, x).mm[0], abs=0.05 + 1e-9)
    f = shoulder.follow(PAPER, np.radians(start))
    assert np.allclose(app.state.dtheta_deg, np.degrees(f.dtheta_rad[0]), atol=1e-8)
    note = app.wearer.h_follow_note.content
    assert 'data-on="1"' in note and f"{after:.1f} mm" in note
    for line in f.ran_out():
        assert line in note
    # the arm keeps its direction and the elbow its bend
    a0 = anatomy.angles(PAPER, np.radians(start))
    a1 = anatomy.angles(PAPER, x)
    assert a1.elbow_flexion_deg[0] == pytest.approx(a0.elbow_flexion_deg[0], abs=1e-6)
    # a later slider change is followed too; moving R0 by hand turns following off
    app.pose.h_joints[3].value = 10.0
    assert app.state.follow_shoulder
    app.pose.h_joints[0].value = 0.0
    assert not app.state.follow_shoulder and app.wearer.h_follow.value is False
    assert "following the shoulder is off" in app.pose.h_error.content


# ---- demo mode leads with the relief ---------------------------------------------------------
def test_demo_leads_with_the_shoulder_relief(fresh):
    app = fresh
    pose = POSES[1]
    _show(app, pose)
    demo = app.open_page().part(DemoView)  # a stand-in page: demo mode is each page's own
    assert not demo.on  # off when a page opens
    demo.h_switch.value = True
    html = demo.h_figures.content
    x = np.radians(pose)
    doc = wearer_report(PAPER, x)  # the Wearer tab's reading: the device at rest on the arm
    un = doc["shoulder_moment_nmm"]["unassisted"][0]
    so = doc["shoulder_moment_nmm"]["springs_only"][0]
    pct = 100.0 * (1.0 - so / un)
    assert html.index("demo-shoulder") < html.index("demo-elbow")  # the first
    assert _cell(html, "demo-shoulder-pct") == f"{pct:.0f}%"
    assert "less effort here" in re.sub(r"<[^>]+>", "", html)
