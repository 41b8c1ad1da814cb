"""The worn device at rest, by an engine (issue 25 item 1): MuJoCo settles the exported device
against the wearer's arm through six zero-length cuff tendons (app/export/settle.py), and the
result agrees with app.wearer.coupled's equilibrium.

Independent route: MuJoCo's forward dynamics, joint limits, loop constraints, tendon springs and
gravity on the written MJCF, damped to rest from the aligned pose; none of coupled's Newton
solve, stop handling or energy. Shared inputs only: the posture's six points on the arm and the
springs' stiffness (the cuff model's own parameters), and the moment formula
(``coupled.wearer_moments``, fed MuJoCo's tendon forces; the formula is checked elsewhere).
The motors' torque comes from MuJoCo's mj_inverse on the unmodified export.

Tolerances (the issue's): positions of the six device-side cuff points 0.1 mm; the wearer's
shoulder moment (the vector's norm) and elbow moment 0.5% of coupled's. A relative check needs a
moment away from zero: the postures are chosen so that every moment is at least
MOMENT_FLOOR_NM (asserted). The same 0.5% bounds the cuff forces (of the larger cuff's force)
and the torque a stop carries. Measured over the cases below (mujoco 3.x): points within
2e-3 mm, moments within 1e-4 (0.01%), cuff forces within 7e-5, stop torques within 1.3e-4, loop
ties within 2e-7 m; the largest errors sit where a joint rests on MuJoCo's soft limit (sunk in
by up to 2e-5 rad). A cuff 5% stiffer in the engine alone moves the points by 0.4-1.1 mm and the
moments by 2-7% (1% stiffer: the shoulder's by 0.9-1.1%).

Where the equilibrium is not unique (``BASIN``, motors on), MuJoCo from the aligned pose comes to
rest in the nearest minimum and coupled's Newton steps reach a lower one 28 mm away: the
comparison there starts the engine at coupled's answer (it stays: a stable rest), and the
settling from the aligned pose is an expected failure until the lead decides which rest the
model reports.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

import numpy as np
import pytest

from app import Design
from app.design.kinematics import as_batch, theta_rad
from app.export import q_all
from app.model.tree import T_world_base
from app.wearer import coupled
from app.wearer.anatomy import within_rom
from app.wearer.cuffs import Cuffs

mujoco = pytest.importorskip("mujoco")
from app.export.settle import CUFF_TENDONS, cuff_model_xml, settle_in_mujoco  # noqa: E402

POS_TOL_M = 1e-4
MOMENT_REL_TOL = 5e-3
MOMENT_FLOOR_NM = 0.04  # the smallest moment a relative check is asked of (Mov 3's elbow)
LOOP_TOL_M = 1e-6
ON_STOP_RAD = 1e-3  # MuJoCo's soft limit: a joint this close to (or past) its stop is on it

REPO = Path(__file__).resolve().parent.parent
DESIGNS = {
    "paper": Design.paper(),
    # links, motors and a 0.5 kg payload: the device's own weight acts, the payload is the
    # wearer's and must come off the engine's device
    "device-masses": Design.load(REPO / "examples" / "realistic.json").replace(payload_kg=0.5),
}
# increments, deg: Table 2's initial pose, the end of Mov 3, and wearable poses drawn by
# app.studies.workspace.sample_wearable_increments (all_joints, rounded to 0.1 deg) where
# coupled's paper-design equilibrium has no joint at a stop, motors off and on; "r5" does (R4)
POSTURES_DEG = {
    "initial": (0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    "mov3-end": (0.0, -15.0, -5.0, 15.0, -45.0, -100.0),
    "free-a": (-8.1, -8.2, 34.7, 21.0, -46.3, -123.5),
    "free-b": (20.0, -26.9, 41.9, 20.9, 45.9, -51.8),
    "free-c": (10.1, -17.3, -26.2, 33.8, -4.8, -96.4),
    "free-d": (15.5, -26.2, 7.4, -10.1, 16.9, -112.5),
    "stop-r4": (-12.0, -28.2, 36.2, 17.3, -60.9, -79.4),
}
CASES = [("paper", p, m) for p in POSTURES_DEG for m in coupled.MOTORS]
CASES += [("device-masses", p, m) for p in ("initial", "free-b") for m in coupled.MOTORS]


def _posture(name: str) -> np.ndarray:
    return np.radians(POSTURES_DEG[name])


@cache
def _compare(design_id: str, posture: str, motors: str, scale: float = 1.0) -> dict:
    """MuJoCo's rest against coupled's equilibrium: the errors and the figures behind them."""
    design, dq = DESIGNS[design_id], _posture(posture)
    cuffs = Cuffs()
    rest = settle_in_mujoco(design, dq, motors, stiffness_scale=scale)
    eq = coupled.equilibrium(design, dq, motors=motors)
    _, rho = coupled.cuff_springs(cuffs, coupled.TORSION_NM_PER_DEG)
    arm = coupled.wearer_arm(design, theta_rad(design, as_batch(dq)), cuffs, rho, "initial")
    th_eq = eq.dtheta + np.radians(design.theta0_deg)
    p_eq = coupled.device_points(design, th_eq, cuffs, rho)
    f_mj = rest["force_on_device_n"]
    shoulder, elbow = coupled.wearer_moments(design, arm, -f_mj[None])
    cuff_mj = f_mj.reshape(2, 3, 3).sum(axis=1)
    lo, hi = np.radians(design.dtheta_min_deg), np.radians(design.dtheta_max_deg)
    q = rest["dtheta_rad"]
    on_stop = ((q - lo < ON_STOP_RAD) & (rest["net_nm"] > 0)) | (
        (hi - q < ON_STOP_RAD) & (rest["net_nm"] < 0)
    )
    stops = eq.at_stop[0]
    stop_err = np.abs(rest["net_nm"] - eq.stop_torque_nm[0])[stops]
    stop_ref = np.abs(eq.stop_torque_nm[0])[stops]
    return {
        "rest": rest,
        "eq": eq,
        "arm_points_err_m": float(np.abs(rest["arm_points_m"] - arm.points[0]).max()),
        "pos_err_m": float(np.linalg.norm(rest["device_points_m"] - p_eq, axis=1).max()),
        "shoulder_nm": float(np.linalg.norm(eq.shoulder_nm[0])),
        "elbow_nm": float(abs(eq.elbow_nm[0])),
        "shoulder_rel": float(
            np.linalg.norm(shoulder[0] - eq.shoulder_nm[0]) / np.linalg.norm(eq.shoulder_nm[0])
        ),
        "elbow_rel": float(abs(elbow[0] - eq.elbow_nm[0]) / abs(eq.elbow_nm[0])),
        "force_rel": float(
            np.abs(cuff_mj - eq.cuff_force_n[0]).max()
            / np.linalg.norm(eq.cuff_force_n[0], axis=1).max()
        ),
        "on_stop_mj": on_stop,
        "stop_rel": float((stop_err / stop_ref).max(initial=0.0)),
    }


def _ids(case) -> str:
    return "-".join(case)


@pytest.mark.parametrize("case", CASES, ids=[_ids(c) for c in CASES])
def test_mujoco_settles_where_the_coupled_model_does(case):
    r = _compare(*case)
    rest, eq = r["rest"], r["eq"]
    what = (
        f"{_ids(case)}: points {r['pos_err_m'] * 1e3:.2e} mm, shoulder {r['shoulder_rel']:.2e},"
        f" elbow {r['elbow_rel']:.2e}, cuff forces {r['force_rel']:.2e}, stops {r['stop_rel']:.2e}"
    )
    assert rest["max_speed_rad_s"] < 1e-8, f"not at rest after {rest['seconds']:.1f} s"
    assert rest["loop_gap_m"] < LOOP_TOL_M, f"loop residual {rest['loop_gap_m']:.3g} m"
    assert r["arm_points_err_m"] < 1e-12, "the wearer's sites are not the posture's points"
    assert min(r["shoulder_nm"], r["elbow_nm"]) >= MOMENT_FLOOR_NM, "a moment too small to compare"
    assert r["pos_err_m"] < POS_TOL_M, what
    assert r["shoulder_rel"] < MOMENT_REL_TOL and r["elbow_rel"] < MOMENT_REL_TOL, what
    assert r["force_rel"] < MOMENT_REL_TOL, what
    assert r["on_stop_mj"].tolist() == eq.at_stop[0].tolist(), what
    assert r["stop_rel"] < MOMENT_REL_TOL, what


def test_the_cases_cover_free_joints_stops_and_both_motor_settings():
    """The comparison is asked where every joint is free and where a joint rests on a stop."""
    free = [c for c in CASES if not _compare(*c)["eq"].at_stop.any()]
    held = [c for c in CASES if _compare(*c)["eq"].at_stop.any()]
    assert {c[2] for c in free} == {c[2] for c in held} == set(coupled.MOTORS)
    assert len(free) >= 8 and len(held) >= 4
    assert within_rom(DESIGNS["paper"], np.radians(list(POSTURES_DEG.values()))).all()
    moved = max(
        float(np.abs(_compare(*c)["rest"]["dtheta_rad"] - _posture(c[1])).max()) for c in CASES
    )
    assert moved > np.radians(10.0), "the device should move away from the aligned pose"


@pytest.mark.parametrize("motors", coupled.MOTORS)
def test_a_stiffer_cuff_in_the_engine_alone_is_caught(motors):
    """The check can fail: the engine's cuff tendons 5% stiffer than the cuffs say."""
    r = _compare("paper", "free-a", motors, 1.05)
    worst = max(r["pos_err_m"] / POS_TOL_M, r["elbow_rel"] / MOMENT_REL_TOL)
    assert worst > 1.0, r


@pytest.mark.parametrize("design_id", list(DESIGNS))
def test_the_wearer_masses_are_off_the_engine_device_and_the_sites_sit_on_the_cuffs(design_id):
    """At the aligned pose the device's sites are coupled's device-side points (written in the
    human segment bodies' frames from the cuff positions alone), and the mass left on the
    device is that of coupled's device bodies (no arm, no payload)."""
    design = DESIGNS[design_id]
    dq = _posture("free-b")
    cuffs = Cuffs()
    k, rho = coupled.cuff_springs(cuffs, coupled.TORSION_NM_PER_DEG)
    th = theta_rad(design, as_batch(dq))
    arm = coupled.wearer_arm(design, th, cuffs, rho, "initial")
    m = mujoco.MjModel.from_xml_string(cuff_model_xml(design, arm.points[0], cuffs, rho, k))
    d = mujoco.MjData(m)
    d.qpos[:] = q_all([m.joint(i).name for i in range(m.njnt)], dq[None])[0]
    mujoco.mj_forward(m, d)
    sites = (
        np.array([d.site(f"{n}_device").xpos for n in CUFF_TENDONS]) - T_world_base(design)[:3, 3]
    )
    assert np.abs(sites - coupled.device_points(design, th, cuffs, rho)).max() < 1e-12
    assert [m.tendon_stiffness[m.tendon(n).id] for n in CUFF_TENDONS] == pytest.approx(k, 1e-15)
    rest = _compare(design_id, "free-b", "off")["rest"]
    want = sum(b.mass_kg for b in coupled.device_bodies(design))
    assert rest["device_mass_kg"] == pytest.approx(want, rel=1e-12, abs=1e-15)
    assert design_id == "paper" or want > 1.0  # the loaded design's device has its weight


# A posture where the total potential has two minima near the aligned pose (motors on):
# coupled's Newton step lands in the lower (R1, R2, R3 on their stops, E 0.23 J lower), the
# damped engine in the nearer one (R1 on its stop), 28 mm apart at the cuffs, at any damping.
BASIN = np.radians([-4.6, -2.9, 26.7, -37.2, 49.5, -47.9])


def _points_err_m(design, dq, rest, eq) -> float:
    _, rho = coupled.cuff_springs(Cuffs(), coupled.TORSION_NM_PER_DEG)
    th_eq = eq.dtheta + np.radians(design.theta0_deg)
    p_eq = coupled.device_points(design, th_eq, Cuffs(), rho)
    return float(np.linalg.norm(rest["device_points_m"] - p_eq, axis=1).max())


def test_the_coupled_rest_is_a_rest_of_the_engine_where_two_minima_compete():
    design = DESIGNS["paper"]
    eq = coupled.equilibrium(design, BASIN, motors="on")
    rest = settle_in_mujoco(design, BASIN, "on", start_rad=eq.dtheta[0])
    err = _points_err_m(design, BASIN, rest, eq)
    assert rest["max_speed_rad_s"] < 1e-8 and err < POS_TOL_M, f"{err * 1e3:.3g} mm"


def test_from_the_aligned_pose_the_engine_settles_where_coupled_does_where_two_minima_compete():
    design = DESIGNS["paper"]
    eq = coupled.equilibrium(design, BASIN, motors="on")
    rest = settle_in_mujoco(design, BASIN, "on")
    assert _points_err_m(design, BASIN, rest, eq) < POS_TOL_M
