"""The browser prototype's server side: a real ViserServer, driven through its GUI handles.

Setting a handle's value from Python fires its callbacks, as a browser change does; the readouts
are then compared with ``evaluate`` for the same state (an independent call of the model).
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from helpers_ui import running_app

from app import Design, evaluate


@pytest.fixture
def app():
    """A fresh app per test (tests/helpers_ui.py): nothing a test changes reaches the next."""
    with running_app() as proto:
        yield proto


def _cell(html: str, testid: str, quote: str = '"') -> str:
    m = re.search(rf"data-testid={quote}{testid}{quote}[^>]*>([^<]*)<", html)
    assert m, f"{testid} not in readout"
    return m.group(1)


def _holding_nmm(app, joint: str) -> float:
    return float(_cell(app.live.h_torques.content, f"holding-{joint}"))


def _balanced_nmm(app, joint: str) -> float:
    return float(_cell(app.live.h_torques.content, f"balanced-{joint}"))


def test_ready_signal_after_start(app):
    assert 'data-ready="1"' in app.live.h_status.content


def test_joint_slider_updates_readouts_to_evaluate(app):
    # R5 first: the sliders keep to the wearer's range of motion, and R4 at -45 with R5 at 0
    # would straighten the elbow past straight
    app.pose.h_joints[5].value = -100.0
    app.pose.h_joints[4].value = -45.0
    ev = evaluate(app.state.design, np.radians(app.state.dtheta_deg))
    assert app.state.dtheta_deg[4:] == (-45.0, -100.0)
    for i, j in enumerate(("R0", "R1", "R2", "R3", "R4", "R5")):
        # the table shows whole N*mm: agreement to the rounding of the display
        assert _holding_nmm(app, j) == pytest.approx(ev.holding[0, i] * 1e3, abs=0.5)
        assert _balanced_nmm(app, j) == pytest.approx(ev.balanced[0, i] * 1e3, abs=0.5)


def test_spring_slider_changes_stiffness_readout(app):
    app.springs.h_fields["d04"].value = 40.0
    expected = Design.paper().replace(d04=40.0)
    from app.model.springs import stiffness_n_per_mm

    k4 = float(_cell(app.live.h_springs.content, "k-R4").split()[0])
    assert k4 == pytest.approx(stiffness_n_per_mm(expected)[1], abs=5e-4)


def test_invalid_spring_shows_message_and_keeps_readouts(app):
    before = app.live.h_torques.content
    design_before = app.state.design
    app.springs.h_fields["d01"].value = 150.0  # >= sqrt(b1^2 + c1^2) = 67.5 mm
    assert app.state.design == design_before
    err = app.springs.h_errors["R1"].content  # in the R1 spring's folder, by its slider
    assert "d01" in err and "150" in err and "d01" not in app.springs.h_errors["R4"].content
    assert app.live.h_torques.content == before
    # a change that takes elsewhere in the panel (R4) clears it: the design it was about moved
    app.springs.h_fields["d04"].value = 25.0
    assert "d01" not in app.springs.h_errors["R1"].content
    app.springs.h_fields["d01"].value = 150.0
    app.springs.h_fields["d01"].value = 20.0
    assert "d01" not in app.springs.h_errors["R1"].content


def test_geometry_change_reloads_the_robot(app):
    gen = app.scene.generation
    app.body.h_fields["l4"].value = 330.0
    assert app.scene.generation == gen + 1
    assert app.state.design.l4 == 330.0


def test_optimiser_apply_and_undo(app):
    before = app.state.design
    app.tools.start()
    app.tools.wait(60)
    res = app.tools.result
    assert res is not None and 'data-testid="opt-R1"' in app.tools.h_result.content.replace(
        "'", '"'
    )
    app.tools.apply()
    # every spring key (catalogue parts by default: part, adjuster, b, c) is the result's
    assert app.state.design == res.design and app.state.design != before
    assert app.state.design.spring_part("R4")[0] is not None
    # readouts follow the optimised springs
    ev = evaluate(app.state.design, np.radians(app.state.dtheta_deg))
    assert _balanced_nmm(app, "R4") == pytest.approx(ev.balanced[0, 4] * 1e3, abs=0.5)
    app.tools.undo()
    assert app.state.design == before


def test_body_preset_scales_segments(app):
    from app.design.body import PRESETS

    p = PRESETS["female_p5"]
    app.body.h_preset.value = p.label
    assert app.state.design.l4 == pytest.approx(307.0 * p.height_m / 1.8)
    assert app.state.design.m1 == pytest.approx(2.1 * p.body_mass_kg / 80.0)
    assert app.body.h_height.value == pytest.approx(p.height_m)
    app.body.h_preset.value = PRESETS["male_p50"].label
    assert app.state.design == Design.paper()


def test_workspace_overlay_colours_and_filters(app):
    from app.studies import workspace as ws
    from app.ui.panels.workspace import WorkspaceView

    page = app.open_page()  # a stand-in page: the cloud is each page's own
    view = page.part(WorkspaceView)
    assert view.cloud is None  # off when a page opens
    view.h_n.value = "10000"
    view.h_show.value = True
    cloud = view.cloud
    assert cloud is not None and cloud.visible and len(cloud.points) == 10000
    legend = view.h_legend.content
    assert "Arm weight carried by springs" in legend and "%" in legend
    # points are the model's Q moved into the world frame; viser stores them as float16, whose
    # spacing is 2^-10 m for coordinates in [1, 2) m: rounding within 1 mm
    sample = ws.sample(app.state.design, 10000)
    T = app.scene.T_world_base
    np.testing.assert_allclose(cloud.points, sample.Q @ T[:3, :3].T + T[:3, 3], atol=1e-3)
    # the sample keeps to wearable poses (app.studies.workspace, issue 18): none is grey
    assert ws.wearable(app.state.design, sample.dtheta_rad).all()
    assert "grey" not in legend
    # the bench switch: every pose of Table 2, those a wearer cannot take grey and counted
    view.h_bench.value = True
    bench = ws.sample_increments(app.state.design, 10000)
    grey = ~ws.wearable(app.state.design, bench)
    assert 0 < grey.sum() < 10000
    cloud = view.cloud
    q_bench = ws.sample(app.state.design, 10000, bench=True).Q @ T[:3, :3].T + T[:3, 3]
    np.testing.assert_allclose(cloud.points, q_bench, atol=1e-3)
    np.testing.assert_array_equal(np.all(cloud.colors == 150, axis=1), grey)
    assert f"grey: {int(grey.sum())} poses a wearer cannot take" in view.h_legend.content
    view.h_colour.value = "Motor effort still needed"
    assert "N·mm" in view.h_legend.content
    view.h_bench.value = False
    assert len(view.cloud.points) == 10000
    assert "grey" not in view.h_legend.content
    view.h_show.value = False
    assert not view.cloud.visible


def test_playing_mov3_ends_at_its_end_pose_and_switching_does_not_stall(app):
    import time

    from app.studies.movements import TABLE3_DEG

    app.player.h_select.value = "Mov 1"
    app.player.play()
    time.sleep(0.3)
    t0 = time.perf_counter()
    app.player.h_select.value = "Mov 3"  # while playing: must not wait for the thread
    assert time.perf_counter() - t0 < 1.0
    assert not app.player.playing
    app.player._index = len(app.player.movement) - 40  # near the end: 40 samples = 0.2 s
    app.player.play()
    deadline = time.time() + 10
    while app.player.playing and time.time() < deadline:
        time.sleep(0.05)
    assert app.state.dtheta_deg == pytest.approx(TABLE3_DEG["mov3"], abs=1e-9)
    ev = evaluate(app.state.design, np.radians(TABLE3_DEG["mov3"]))
    assert _holding_nmm(app, "R2") == pytest.approx(ev.holding[0, 2] * 1e3, abs=0.5)


def test_dragging_the_hand_solves_ik_and_readouts_follow(app):
    """The gizmo's drag path (``HandGizmo.drag_to``, what its callback calls) moves the joint
    sliders to a pose whose Q (forward kinematics, independent of the solver) is the target,
    and the torque readouts to ``evaluate`` of that pose."""
    from app.design.kinematics import end_effector, theta_rad

    app.apply(lambda s: s.with_pose((0, -10, 20, 15, -30, -60)), sync="joints")
    d = app.state.design
    q0 = app.state.evaluation().Q[0]
    # a reachable target: the wrist of a nearby pose (forward kinematics)
    near = np.radians([2, -7, 15, 19, -24, -68])[None]
    target = end_effector(d, theta_rad(d, near))[0]
    assert np.linalg.norm(target - q0) > 0.03
    app.hand.drag_to(app.scene.to_world(target))
    pose = np.array(app.state.dtheta_deg)
    assert [h.value for h in app.pose.h_joints] == pytest.approx(list(pose), abs=1e-9)
    Q = end_effector(d, theta_rad(d, np.radians(pose)[None]))[0]
    assert np.linalg.norm(Q - target) < 1e-3
    ev = evaluate(d, np.radians(pose))
    for i, j in enumerate(("R0", "R1", "R2", "R3", "R4", "R5")):
        assert _balanced_nmm(app, j) == pytest.approx(ev.balanced[0, i] * 1e3, abs=0.5)
    assert 'data-miss-mm="0"' in app.hand.h_reach.content
    # the gizmo sits at the hand
    np.testing.assert_allclose(app.hand.h_gizmo.position, app.scene.to_world(Q), atol=1e-6)
    # out of reach: the panel says by how much
    app.hand.drag_to(app.scene.to_world(q0 + np.array([1.0, 0.0, 0.0])))
    miss = float(re.search(r'data-miss-mm="(\d+)"', app.hand.h_reach.content).group(1))
    Q = app.state.evaluation().Q[0]
    assert miss == pytest.approx(np.linalg.norm(Q - (q0 + [1.0, 0, 0])) * 1e3, abs=0.5)
    assert miss > 100 and "cannot reach" in app.hand.h_reach.content
    # and why: a metre beyond the hand is out of the device's reach, wearer or not
    assert "cannot reach there: out of the device's reach within Table 2's limits" in (
        app.hand.h_reach.content
    )
    # a slider move afterwards clears the message
    app.pose.h_joints[0].value = 1.0
    assert 'data-miss-mm="0"' in app.hand.h_reach.content


def test_load_rings_show_the_motor_torque_of_evaluate(app):
    """Ring radius grows with |torque| (evaluate, independently), colour follows the motor-use
    level of the readout table, and the hardest-working joints carry a label in N*m."""
    from app.design.actuators import motor_use, use_level
    from app.ui.panels.load import RING_MIN_M, RING_PER_NM_M, _hex_rgb
    from app.ui.readouts.common import LEVEL_COLOURS

    pose = (0.0, -10.0, 30.0, 20.0, -40.0, -80.0)
    app.apply(lambda s: s.with_pose(pose), sync="joints")
    ev = evaluate(app.state.design, np.radians(pose))
    rings, labels = app.load.rings, app.load.labels
    use = motor_use(ev.balanced, app.catalogue)[0]
    for i, j in enumerate(("R0", "R1", "R2", "R3", "R4", "R5")):
        tau = abs(ev.balanced[0, i])
        assert rings[j].scale == pytest.approx(RING_MIN_M + RING_PER_NM_M * tau, abs=6e-4)
        if i >= 2:
            assert tuple(rings[j].color) == _hex_rgb(LEVEL_COLOURS[use_level(use[i - 2])])
    hardest = ("R0", "R1", "R2", "R3", "R4", "R5")[int(np.argmax(np.abs(ev.balanced[0])))]
    assert labels[hardest].visible and f"{abs(ev.balanced[0]).max():.1f} N·m" in (
        labels[hardest].text
    )
    # two labels: the higher joint's 6 cm straight up in the world (text above it), the lower
    # joint's 6 cm straight down (text below), whichever way the arm turns their frames
    from app.design.kinematics import forward, theta_rad

    shown = [j for j in labels if labels[j].visible]
    assert len(shown) == 2
    robot = app.scene.robot
    T = {j: robot.link_pose(robot.urdf.joint_map[j].child) for j in shown}
    # the frames are at the joints of this pose: the axes of R2, R3, R4 pass through the
    # shoulder centre S and R5's through the elbow (app.design.kinematics, independently)
    kin = forward(app.state.design, theta_rad(app.state.design, np.radians(pose)[None]))
    centre = {"R2": kin.S[0], "R3": kin.S[0], "R4": kin.S[0], "R5": kin.elbow[0]}
    for j in set(shown) & set(centre):
        axis = T[j][:3, :3] @ np.array(robot.urdf.joint_map[j].axis)
        gap = app.scene.to_world(centre[j]) - T[j][:3, 3]
        assert np.linalg.norm(gap - (gap @ axis) * axis) < 1e-6, j
    upper, lower = sorted(shown, key=lambda j: -T[j][2, 3])
    for j, dz, anchor in ((upper, 0.06, "bottom-right"), (lower, -0.06, "top-right")):
        offset_world = T[j][:3, :3] @ np.array(labels[j].position)
        np.testing.assert_allclose(offset_world, [0.0, 0.0, dz], atol=2e-3)
        assert labels[j].anchor == anchor
    # the switch is each page's own: a stand-in page (sharing the scene) sets the shared one
    from app.ui.panels.load import LoadView

    view = app.open_page().part(LoadView)
    view.h_mode.value = "Holding torque (no springs)"
    assert rings["R4"].scale == pytest.approx(
        RING_MIN_M + RING_PER_NM_M * abs(ev.holding[0, 4]), abs=6e-4
    )
    view.h_mode.value = "Spring help"
    assert not rings["R2"].visible and rings["R1"].visible
    assert view.own_nodes == []  # a stand-in page draws on the shared nodes themselves


def test_keep_as_a_then_change_b_shows_both_and_their_difference(app):
    """The A/B table equals two independent evaluate calls; the ghost and the chart overlay
    appear with A and go with it."""
    pose = (0.0, -10.0, 30.0, 20.0, -40.0, -80.0)
    app.apply(lambda s: s.with_pose(pose), sync="joints")
    design_a = app.state.design
    app.apply(lambda s: s.with_a(True))  # what "Keep this design as A" does
    assert app.scene.ghost is not None
    app.springs.h_fields["d04"].value = 40.0
    design_b = design_a.replace(d04=40.0)
    assert app.state.design == design_b and app.state.design_a == design_a
    html = app.compare.h_table.content
    ea, eb = evaluate(design_a, np.radians(pose)), evaluate(design_b, np.radians(pose))
    for i, j in enumerate(("R0", "R1", "R2", "R3", "R4", "R5")):
        a = float(_cell(html, f"ab-A-balanced-{j}"))
        b = float(_cell(html, f"ab-B-balanced-{j}"))
        d = float(_cell(html, f"ab-size-balanced-{j}"))
        assert a == pytest.approx(ea.balanced[0, i] * 1e3, abs=0.5)
        assert b == pytest.approx(eb.balanced[0, i] * 1e3, abs=0.5)
        # issue 29: the change in size of the numbers shown, |B| - |A|
        shown_a, shown_b = round(ea.balanced[0, i] * 1e3), round(eb.balanced[0, i] * 1e3)
        assert d == abs(shown_b) - abs(shown_a)
    assert "d04 50.0 → 40.0 mm" in html
    # the Movements tab's figures over Mov 1-3 compare B with A (not with the paper)
    from app.studies.movements import paper_movements

    maxima = app.player.h_maxima.content
    assert "data-against='A'" in maxima
    movs = paper_movements().values()
    m4b_a = max(np.abs(evaluate(design_a, m.dtheta_rad).balanced[:, 4]).max() for m in movs)
    m4b_b = max(np.abs(evaluate(design_b, m.dtheta_rad).balanced[:, 4]).max() for m in movs)
    assert float(_cell(maxima, "a-max-M4b", quote="'")) == round(m4b_a * 1e3)
    assert float(_cell(maxima, "paper-max-M4b", quote="'")) == round(m4b_b * 1e3)
    size = _cell(maxima, "ab-size-M4b", quote="'").split()[0]
    assert float(size) == round(m4b_b * 1e3) - round(m4b_a * 1e3)
    # the movement charts carry A's line (R4 has a spring: t, holding, after the springs,
    # inertial, required, A, marker); at the paper's 5 s linear ramps the inertial part is tiny
    r4 = app.player.h_plots[3]
    assert len(r4.data) == 7 and r4.series[5]["label"].startswith("A:")
    from app.ui.colours import A_HEX
    from app.ui.panels.movements import INERTIAL_RGB

    assert r4.series[5]["stroke"] == A_HEX != INERTIAL_RGB  # A's own colour
    mov = app.player.movement
    ev_a = evaluate(design_a, mov.dtheta_rad, mov.velocity_rad_s, mov.acceleration_rad_s2)
    np.testing.assert_allclose(r4.data[5], ev_a.required[app.player._plot_idx, 4] * 1e3)
    csv_text = app.compare.file_bytes("csv").decode()
    assert "balanced_nmm,R4" in csv_text and "d04" in csv_text
    app.apply(lambda s: s.with_a(False))  # "Forget A"
    assert app.scene.ghost is None and len(app.player.h_plots[3].data) == 6
    assert "data-against='A'" not in app.player.h_maxima.content  # the paper's figures again


def test_trajectory_uploads_above_the_cap_or_malformed_change_nothing(app):
    from app.io.tables import MAX_UPLOAD_BYTES

    before = tuple(app.player.movements)
    header = b"t;dtheta0;dtheta1;dtheta2;dtheta3;dtheta4;dtheta5\n"
    big = header + b"0;0;0;0;0;0;0\n" * (MAX_UPLOAD_BYTES // 14 + 10)  # just over the cap
    msg = app.player.upload("huge", big)
    assert msg is not None and "at most 64 MiB" in msg
    msg = app.player.upload("bad", header + b"0;0;0;ten;0;0;0\n")
    assert msg is not None and "row 2, dtheta2 = 'ten' is not a number" in msg
    assert tuple(app.player.movements) == before  # nothing added, the selection kept
    # a semicolon file with a time column is a valid upload (and then listed)
    assert app.player.upload("reach", header + b"0;0;0;0;0;0;0\n0.5;1;-2;3;-4;5;-6\n") is None
    assert "Upload: reach" in app.player.movements


def test_the_browser_torque_download_reads_back_as_a_trajectory(app):
    from app.io.trajectory import parse_trajectory_csv

    app.player.h_select.value = "Mov 2"
    data = app.player.csv_bytes()
    mov = parse_trajectory_csv(data, app.state.design, name="download")
    np.testing.assert_allclose(mov.dtheta_deg, app.player.movement.dtheta_deg, rtol=0, atol=5e-7)
    np.testing.assert_allclose(mov.t_s, app.player.movement.t_s, rtol=0, atol=5e-7)
    cells = [c for line in data.decode().splitlines()[1:] for c in line.split(",")]
    assert len(cells) == 34 * len(mov)  # t, 6 angles, 6 holding, 3 spring, 6 x 3 torques
    assert not [c for c in cells if c.startswith("-0") and float(c) == 0.0]


# ---- issue 10: the whole load in the browser ---------------------------------------------------
POSE = (0.0, -10.0, 30.0, 20.0, -40.0, -80.0)
JOINTS = ("R0", "R1", "R2", "R3", "R4", "R5")


def test_payload_slider_changes_readouts_to_evaluate_and_draws_the_tool(app):
    """The holding torques follow evaluate() of the design with that payload, and their change
    is p g dz_Q/dtheta (virtual work of a point mass at Q: central differences of Q's height,
    forward kinematics only), to the display's rounding."""
    from app.design.kinematics import end_effector, theta_rad

    app.apply(lambda s: s.with_pose(POSE), sync="joints")
    before = {j: _holding_nmm(app, j) for j in JOINTS}
    app.device.h_fields["payload_kg"].value = 1.5
    design = Design.paper().replace(payload_kg=1.5)
    assert app.state.design == design
    ev = evaluate(design, np.radians(POSE))
    d0 = np.radians(POSE)
    h = 1e-6
    for i, j in enumerate(JOINTS):
        assert _holding_nmm(app, j) == pytest.approx(ev.holding[0, i] * 1e3, abs=0.5)
        step = np.zeros(6)
        step[i] = h
        z = [end_effector(design, theta_rad(design, (d0 + s)[None]))[0, 2] for s in (step, -step)]
        dz = (z[0] - z[1]) / (2 * h)  # m/rad
        assert _holding_nmm(app, j) - before[j] == pytest.approx(1.5 * 9.81 * dz * 1e3, abs=1.0)
    assert abs(_holding_nmm(app, "R4") - before["R4"]) > 500  # a change far above the rounding
    tool = app.device.h_tool
    assert tool.visible
    np.testing.assert_allclose(tool.position, app.scene.to_world(ev.Q[0]), atol=1e-6)
    side = (1.5 / 2700.0) ** (1 / 3)  # an aluminium cube of 1.5 kg
    np.testing.assert_allclose(tool.dimensions, (side, side, side), rtol=1e-9)
    app.device.h_fields["payload_kg"].value = 0.0
    assert not tool.visible and app.state.design == Design.paper()


def test_device_switch_applies_realistic_keys_and_round_trips_to_the_paper(app):
    import json
    from pathlib import Path

    data = json.loads((Path(__file__).parent.parent / "examples" / "realistic.json").read_text())
    device = {k: v for k, v in data.items() if k != "payload_kg"}
    app.apply(lambda s: s.with_pose(POSE), sync="joints")
    app.body.h_fields["m1"].value = 2.5  # the user's own change, kept through the switch
    app.device.h_fields["payload_kg"].value = 1.0
    mine = Design.paper().replace(m1=2.5, payload_kg=1.0)
    assert app.state.design == mine
    app.device.h_device.value = "Realistic device (links and motors)"
    realistic = mine.replace(**device)
    assert app.state.design == realistic and realistic.motor_masses
    ev = evaluate(realistic, np.radians(POSE))
    for i, j in enumerate(JOINTS):
        assert _holding_nmm(app, j) == pytest.approx(ev.holding[0, i] * 1e3, abs=0.5)
    assert "4.62 kg" in app.device.h_note.content  # links 0.98 kg + motors (catalogue)
    app.device.h_device.value = "Paper: massless device"
    assert app.state.design == mine
    app.device.h_fields["payload_kg"].value = 0.0
    app.body.h_fields["m1"].value = 2.1
    assert app.state.design == Design.paper()
    # a design file with device masses of its own shows as such; the switch still works
    app.apply(lambda s: s.with_design(Design.paper().replace(link4_kg=0.5)))
    assert app.device.h_device.value.startswith("Custom")
    app.device.h_device.value = "Paper: massless device"
    assert app.state.design == Design.paper()


def _min_jerk(final_deg, T, t):
    """Closed-form minimum-jerk position, speed and acceleration (deg, deg/s, deg/s^2), typed
    in from s(u) = 10u^3 - 15u^4 + 6u^5."""
    u = t / T
    s = 10 * u**3 - 15 * u**4 + 6 * u**5
    ds = 30 * u**2 * (1 - u) ** 2 / T
    dds = 60 * u * (1 - u) * (1 - 2 * u) / T**2
    f = np.asarray(final_deg)
    return s * f, ds * f, dds * f


def test_duration_and_profile_change_the_inertial_column(app):
    """The table's inertial column during playback equals evaluate(..., velocity,
    acceleration) of the movement sample shown; the charts and the duty follow the timing."""
    from app.studies.movements import TABLE3_DEG

    p = app.player
    p.h_select.value = "Mov 3"
    p.h_time.value = 0.3
    html5 = app.live.h_torques.content  # 5 s, linear: slow
    slow = {j: float(_cell(html5, f"inertial-{j}")) for j in JOINTS}
    p.h_duration.value = 1.0
    p.h_profile.value = "Minimum-jerk (smooth, as people move)"
    assert float(p.movement.t_s[-1]) == 1.0 and float(p.h_time.max) == 1.0
    p.h_time.value = 0.3
    t = float(p.movement.t_s[p._index])
    assert t == pytest.approx(0.3, abs=1e-9)
    pos, vel, acc = _min_jerk(TABLE3_DEG["mov3"], 1.0, t)
    ev = evaluate(Design.paper(), np.radians(pos), np.radians(vel), np.radians(acc))
    html = app.live.h_torques.content
    for i, j in enumerate(JOINTS):
        assert float(_cell(html, f"inertial-{j}")) == pytest.approx(
            ev.inertial[0, i] * 1e3, abs=0.5
        )
        assert _balanced_nmm(app, j) == pytest.approx(ev.balanced[0, i] * 1e3, abs=0.5)
    assert abs(float(_cell(html, "inertial-R4"))) > 10 * abs(slow["R4"]) + 100
    # motor use at this instant counts the motion: |balanced + inertial| / continuous rating
    from app.design.actuators import load_catalogue

    for j in ("R2", "R3", "R4", "R5"):
        rating = load_catalogue().fitted_actuator(j).continuous_torque_nm
        use = float(_cell(html, f"use-{j}").split("%")[0])
        assert use == pytest.approx(abs(ev.required[0, int(j[1])]) / rating * 100, abs=0.5)
    # the charts: inertial and required lines of the whole movement (R4: index 3 and 4)
    r4 = p.h_plots[3]
    idx = p._plot_idx
    t_all = p.movement.t_s[idx]
    pos, vel, acc = _min_jerk(TABLE3_DEG["mov3"], 1.0, t_all[:, None])
    ev_all = evaluate(Design.paper(), np.radians(pos), np.radians(vel), np.radians(acc))
    np.testing.assert_allclose(r4.data[3], ev_all.inertial[:, 4] * 1e3, atol=1e-6)
    np.testing.assert_allclose(r4.data[4], ev_all.required[:, 4] * 1e3, atol=1e-6)
    assert "N·mm" in r4.series[3]["label"] and "inertial" in r4.series[3]["label"]
    # the duty: each motor's binding use; the RMS by the trapezoid rule over the dense movement
    from app.design.actuators import load_catalogue

    cat = load_catalogue()
    m = p.movement
    full = evaluate(Design.paper(), m.dtheta_rad, m.velocity_rad_s, m.acceleration_rad_s2)
    duty = p.h_duty.content
    for j in ("R2", "R3", "R4", "R5"):
        k = int(j[1])
        a = cat.fitted_actuator(j)
        uses = {
            "peak torque": np.abs(full.required[:, k]).max() / a.peak_torque_nm,
            "RMS torque": np.sqrt(np.trapezoid(full.required[:, k] ** 2, m.t_s) / 1.0)
            / a.continuous_torque_nm,
            "speed": np.abs(m.velocity_rad_s[:, k]).max() / a.max_speed_rad_s,
        }
        binding = max(uses, key=uses.get)
        tag = re.search(rf'data-testid="duty-{j}" data-binding="([^"]+)" data-use="([^"]+)"', duty)
        assert tag and tag.group(1) == binding
        assert float(tag.group(2)) == pytest.approx(uses[binding], rel=1e-3)
    assert "of its continuous rating (RMS)" in duty or "of its top speed" in duty
    # playing again from a still pose: the inertial column goes when the pose is set by hand
    app.pose.h_joints[0].value = 1.0
    assert "inertial-R4" not in app.live.h_torques.content


def test_the_browser_names_the_motors_of_the_one_verdict(app):
    # issue 19: the duty readout, the load rings and the tools' sizing read
    # app.studies.sizing.motor_verdict; a design no motor fits at R2 is shown so everywhere
    from app.studies.sizing import motor_verdict
    from app.ui.panels.load import LEVEL_COLOURS, _hex_rgb

    app.apply(lambda s: s.with_design_values("body", l4=350.0, m2=1.5), sync="all")
    design = app.state.design
    p = app.player
    verdict = motor_verdict(design, p.duration_s, p.profile)
    assert not verdict.joints["R2"].fits and verdict.joints["R4"].fits
    duty = p.h_duty.content
    for j, v in verdict.joints.items():
        tag = re.search(rf'data-testid="duty-{j}"[^>]*data-motor="([^"]+)" data-fits="(\w+)"', duty)
        assert tag and tag.groups() == (v.chosen.model, str(v.fits).lower())
    assert 'data-testid="duty-unfit-R2"' in duty and "no catalogue motor fits" in duty
    # in the browser's typography, and the R2 line says why it is red, whatever its use
    # over this movement
    assert "N·m ×1.25 =" in duty and "N*m" not in duty
    r2 = re.search(r'data-testid="duty-R2".*?</div>', duty).group(0)
    assert f"but none fits {verdict.task} (⚠ below)" in r2 and "fine" not in r2
    assert 'data-testid="duty-unfit-R4"' not in duty
    sizing = app.tools.h_sizing.content
    assert _size(sizing, "R2") == "NONE FITS"
    assert _size(sizing, "R4") == verdict.joints["R4"].actuator.model
    # the ring at R2 is red (no motor fits), whatever its use of the strongest motor
    ring = app.load.rings["R2"]
    assert tuple(ring.color) == _hex_rgb(LEVEL_COLOURS["over"])
    # back to the paper's body: the readouts name the fitted motor again
    app.apply(
        lambda s: s.with_design_values("body", l4=Design.paper().l4, m2=Design.paper().m2),
        sync="all",
    )
    assert app.state.design == Design.paper()
    assert _size(app.tools.h_sizing.content, "R2") == "FLA-14A-100FB"


def _size(html: str, joint: str) -> str:
    return re.search(rf"data-testid='size-{joint}'[^>]*>([^<]*)<", html).group(1)


def test_a_page_whose_view_starts_after_the_demo_moved_the_camera_is_moved_then(app):
    """``?demo=1`` ticks the page's switch while it loads: a page whose 3D view starts after
    the demo's camera move missed it, and its first camera report (the old view) gets the
    demo view; later reports (the user turning the view) are left alone. Another page's
    camera is not moved."""
    from app.ui.panels.demo import DemoView
    from app.ui.server import DEMO_CAMERA_SHIFT_M

    class Camera:
        def __init__(self, look_at):
            self.look_at, self.position = np.asarray(look_at, float), np.zeros(3)
            self.aspect = 16 / 9  # a landscape page (each page's camera is framed for it)
            self.callbacks = []

        def on_update(self, cb):
            self.callbacks.append(cb)

    class Client:  # a page on the shared GUI and scene, with a camera of its own
        def __init__(self, client_id, look_at):
            self.client_id, self.gui, self.scene = client_id, app.server.gui, app.server.scene
            self.camera = Camera(look_at)

    undemo_view = app.default_view(0.0)
    np.testing.assert_allclose(app.server.initial_camera.look_at, undemo_view[0])
    page, other = Client(1, undemo_view[0]), Client(2, undemo_view[0])
    app._client_connected(page)
    app._client_connected(other)
    with app.lock:
        app.pages[1].part(DemoView).show(True)
    look_at, position = app.default_view(DEMO_CAMERA_SHIFT_M)
    np.testing.assert_allclose(page.camera.look_at, look_at)  # moved at once
    np.testing.assert_allclose(other.camera.look_at, undemo_view[0])  # its own view
    # the demo view is the default one moved DEMO_CAMERA_SHIFT_M sideways, same height
    assert np.linalg.norm(look_at - undemo_view[0]) == pytest.approx(DEMO_CAMERA_SHIFT_M)
    assert look_at[2] == pytest.approx(undemo_view[0][2])
    page.camera.look_at = undemo_view[0]  # the move was sent before its 3D view started
    (reported,) = page.camera.callbacks
    reported(page.camera)  # its first report: still the old view
    np.testing.assert_allclose(page.camera.look_at, look_at)
    np.testing.assert_allclose(page.camera.position, position)
    page.camera.look_at = np.array([9.0, 9.0, 9.0])  # the user turns the view
    reported(page.camera)
    np.testing.assert_allclose(page.camera.look_at, [9.0, 9.0, 9.0])
    (reported_other,) = other.camera.callbacks
    reported_other(other.camera)  # not in demo mode: left where it is
    np.testing.assert_allclose(other.camera.look_at, undemo_view[0])
