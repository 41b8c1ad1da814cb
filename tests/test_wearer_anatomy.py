"""The wearer's angles (app.wearer.anatomy) against an independent route through the chain's
points (S, elbow, wrist from app.design.kinematics.forward), typed-in poses, and the ROM flags."""

from __future__ import annotations

import numpy as np
import pytest

from app.core.errors import InputError
from app.design.design import Design
from app.design.kinematics import forward, theta_rad
from app.studies.movements import TABLE3_DEG
from app.studies.workspace import sample_increments
from app.wearer import anatomy

PAPER = Design.paper()
TOL_DEG = 0.01


def _points(design, dtheta):
    """S, elbow, wrist (m) and the elbow's axis y3 from the chain's forward kinematics."""
    kin = forward(design, theta_rad(design, dtheta))
    y3 = kin.T_base_frame[:, 3, :3, 1]
    wrist = kin.Q + design.r2 * 1e-3 * y3  # Q is the exoskeleton's wrist, r2 lateral of the arm
    return kin.S, kin.elbow, wrist, y3


def _unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _from_points(design, dtheta):
    S, E, W, y3 = _points(design, dtheta)
    a, f = _unit(E - S), _unit(W - E)
    lateral = -y3
    flex = np.degrees(np.arctan2(np.einsum("ni,ni->n", np.cross(a, f), lateral), (a * f).sum(1)))
    elevation = np.degrees(np.arccos(-a[:, 2]))
    plane = np.degrees(np.arctan2(a[:, 0], -a[:, 1]))
    fore_el = np.degrees(np.arccos(-f[:, 2]))
    fore_plane = np.degrees(np.arctan2(f[:, 0], -f[:, 1]))
    # swing-twist: the shortest rotation from the hanging arm (-z) to a, applied to the
    # hanging arm's lateral elbow axis (-y); the twist is the angle from it to the actual axis
    down = np.array([0.0, 0.0, -1.0])
    axis = np.cross(down, a)
    s = np.linalg.norm(axis, axis=1)
    c = a @ down
    k = axis / s[:, None]
    v = np.array([0.0, -1.0, 0.0])
    z_ref = v * c[:, None] + np.cross(k, v) * s[:, None] + k * (k @ v)[:, None] * (1 - c)[:, None]
    yh = -a
    twist = np.degrees(
        np.arctan2(np.einsum("ni,ni->n", np.cross(z_ref, lateral), yh), (z_ref * lateral).sum(1))
    )
    return flex, elevation, plane, fore_el, fore_plane, twist


def _wrapped_diff(x, y):
    return np.abs((np.asarray(x) - np.asarray(y) + 180.0) % 360.0 - 180.0)


def test_angles_equal_the_chain_points():
    dtheta = sample_increments(PAPER, 5000, all_joints=True, seed=3)
    a = anatomy.angles(PAPER, dtheta)
    flex, elevation, plane, fore_el, fore_plane, twist = _from_points(PAPER, dtheta)
    assert _wrapped_diff(a.elbow_flexion_deg, flex).max() < TOL_DEG
    assert np.abs(a.humeral_elevation_deg - elevation).max() < TOL_DEG
    lifted = elevation > 1.0  # the plane of elevation is undefined with the arm hanging
    assert _wrapped_diff(a.plane_of_elevation_deg, plane)[lifted].max() < TOL_DEG
    assert np.abs(a.forearm_elevation_deg - fore_el).max() < TOL_DEG
    fore_lifted = fore_el > 1.0
    assert _wrapped_diff(a.forearm_plane_deg, fore_plane)[fore_lifted].max() < TOL_DEG
    ok = elevation < 179.0  # the swing is undefined straight overhead
    assert _wrapped_diff(a.humeral_rotation_deg, twist)[ok].max() < TOL_DEG


def test_isb_angles_rebuild_the_humerus_frame():
    """Ry(plane) Rx(-elevation) Ry(axial) is the humerus frame built from the chain's points."""
    dtheta = sample_increments(PAPER, 500, all_joints=True, seed=4)
    S, E, _, y3 = _points(PAPER, dtheta)
    yh = _unit(S - E)
    zh = -y3
    xh = np.cross(yh, zh)
    thorax = np.array([[1.0, 0, 0], [0, 0, 1.0], [0, -1.0, 0]])  # rows X_t, Y_t, Z_t (global)
    R = np.einsum("ij,njk->nik", thorax, np.stack([xh, yh, zh], axis=-1))
    a = anatomy.angles(PAPER, dtheta)

    def ry(t):
        c, s = np.cos(t), np.sin(t)
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])

    def rx(t):
        c, s = np.cos(t), np.sin(t)
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])

    for n in range(len(dtheta)):
        p, e, g = np.radians(
            [a.plane_of_elevation_deg[n], a.humeral_elevation_deg[n], a.isb_axial_rotation_deg[n]]
        )
        np.testing.assert_allclose(ry(p) @ rx(-e) @ ry(g), R[n], atol=1e-9)


def test_typed_in_poses():
    deg = np.radians
    # the paper's initial pose (Table 2): th4 - th5 = 106 - 90 = 16 deg, arm 74 deg forward
    a = anatomy.angles(PAPER, np.zeros(6))
    assert a.elbow_flexion_deg[0] == pytest.approx(16.0, abs=1e-9)
    assert a.humeral_elevation_deg[0] == pytest.approx(180.0 - 106.0, abs=1e-9)
    assert a.plane_of_elevation_deg[0] == pytest.approx(90.0, abs=1e-9)  # forward flexion
    assert a.humeral_rotation_deg[0] == pytest.approx(0.0, abs=1e-9)
    assert a.forearm_elevation_deg[0] == pytest.approx(90.0, abs=1e-9)  # forearm horizontal
    assert a.forearm_plane_deg[0] == pytest.approx(90.0, abs=1e-9)  # pointing forward
    # end of Mov 3: th4 - th5 = (106 - 45) - (90 - 100) = 71 deg (the notes)
    a = anatomy.angles(PAPER, deg(TABLE3_DEG["mov3"]))
    assert a.elbow_flexion_deg[0] == pytest.approx(71.0, abs=1e-9)
    # arm hanging straight (th4 = th5 = 180 deg)
    a = anatomy.angles(PAPER, deg([0, 0, 0, 0, 74, 90]))
    assert a.humeral_elevation_deg[0] == pytest.approx(0.0, abs=1e-6)
    assert a.elbow_flexion_deg[0] == pytest.approx(0.0, abs=1e-9)
    assert a.forearm_elevation_deg[0] == pytest.approx(0.0, abs=1e-6)
    # arm horizontal to the side (th3 = -90, th4 = 90), forearm up (th5 = 0): 90 deg of
    # abduction in the frontal plane, elbow at 90, the forearm turned up = 90 deg lateral rotation
    a = anatomy.angles(PAPER, deg([0, 0, 0, -90, -16, -90]))
    assert a.humeral_elevation_deg[0] == pytest.approx(90.0, abs=1e-9)
    assert a.plane_of_elevation_deg[0] == pytest.approx(0.0, abs=1e-9)
    assert a.elbow_flexion_deg[0] == pytest.approx(90.0, abs=1e-9)
    assert a.humeral_rotation_deg[0] == pytest.approx(-90.0, abs=1e-9)
    assert a.forearm_elevation_deg[0] == pytest.approx(180.0, abs=1e-6)
    # the same arm across the body (th3 = +90): plane of elevation 180
    a = anatomy.angles(PAPER, deg([0, 0, 0, 90, -16, 0]))
    assert abs(a.plane_of_elevation_deg[0]) == pytest.approx(180.0, abs=1e-9)


def _flags_from_points(design, dtheta, table):
    flex, elevation, plane, *_ = _from_points(design, dtheta)
    lo, hi = table.elbow_flexion_deg
    # flexion from points is wrapped to (-180, 180]; the chain's th4 - th5 reaches 231 deg
    flex = np.where(flex < -90.0, flex + 360.0, flex)
    limit = np.interp(
        plane,
        [-90.0, 0.0, 90.0],
        [table.shoulder_extension_deg, table.shoulder_abduction_deg, table.shoulder_flexion_deg],
    )
    return (flex < lo) | (flex > hi) | (elevation > limit)


@pytest.mark.parametrize("which", [None, "male", "female_p5"])
def test_every_pose_outside_the_rom_is_flagged(which):
    table = anatomy.rom_table(which)
    dtheta = sample_increments(PAPER, 20000, all_joints=True, seed=5)
    outside = _flags_from_points(PAPER, dtheta, table)
    inside = anatomy.within_rom(PAPER, dtheta, which)
    # poses within 0.01 deg of a bound may fall either way between the two routes
    flex = anatomy.angles(PAPER, dtheta)
    near = (
        np.minimum(
            np.abs(flex.elbow_flexion_deg - table.elbow_flexion_deg[0]),
            np.abs(flex.elbow_flexion_deg - table.elbow_flexion_deg[1]),
        )
        < TOL_DEG
    )
    assert np.array_equal(inside[~near], ~outside[~near])
    assert outside.any() and (~outside).any()
    # typed in: hyperextended and over-flexed elbows, and a wearable one
    pose = np.zeros((3, 6))
    pose[0, 5] = np.radians(16.0 - table.elbow_flexion_deg[0] + 1.0)  # flexion lo - 1
    pose[1, 5] = np.radians(16.0 - table.elbow_flexion_deg[1] - 1.0)  # flexion hi + 1
    assert anatomy.within_rom(PAPER, pose, which).tolist() == [False, False, True]


def test_share_of_table2_poses_with_impossible_elbows():
    """Issue 18: of uniform poses inside Table 2, about 8% hyperextend the elbow and 16% flex it
    past 150 deg. Exactly: th4 - th5 with th4 in [31, 181], th5 in [-50, 90] (uniform) is below
    0 with probability 59^2 / 2 / (150 * 140) = 8.29% and above 150 with 81^2 / 2 / 21000
    = 15.62%."""
    dtheta = sample_increments(PAPER, 200_000, all_joints=True, seed=6)
    v = anatomy.rom_violations(PAPER, dtheta)
    flex = anatomy.angles(PAPER, dtheta).elbow_flexion_deg
    assert (flex < 0).mean() == pytest.approx(59**2 / 2 / 21000, abs=0.003)
    assert (flex > 150).mean() == pytest.approx(81**2 / 2 / 21000, abs=0.003)
    assert v["elbow_flexion"].mean() == pytest.approx((59**2 + 81**2) / 2 / 21000, abs=0.004)
    assert flex.min() > -59.0 and flex.max() < 231.0


def test_paper_movements_are_wearable():
    for name, inc in TABLE3_DEG.items():
        u = np.linspace(0, 1, 101)[:, None]
        assert anatomy.within_rom(PAPER, np.radians(u * np.asarray(inc))).all(), name


def test_bad_inputs_get_one_clear_message():
    with pytest.raises(InputError, match="rom = 'elderly' is invalid: expected one of 'aaos'"):
        anatomy.rom_table("elderly")
    pose = np.zeros((4, 6))
    pose[2, 5] = np.radians(40.0)  # elbow flexion 16 - 40 = -24 deg: hyperextended
    with pytest.raises(InputError, match=r"dtheta\[2\] \(elbow flexion\) = -24.0 is invalid"):
        anatomy.check_within_rom(PAPER, pose)
    anatomy.check_within_rom(PAPER, np.zeros((2, 6)))  # wearable: no error
    with pytest.raises(InputError, match="dtheta shape"):
        anatomy.angles(PAPER, np.zeros((3, 5)))


def test_rom_table_lists_its_source():
    d = anatomy.rom_table("female_p5").to_dict()
    assert d["elbow_flexion_deg"] == [-2.0, 149.0]
    assert "Macedo" in d["source"]
    assert anatomy.rom_table().elbow_flexion_deg == (0.0, 150.0)


# ---- the closed form against rotation matrices built pose by pose -----------------------------
TOL_RAD = 1e-12  # both routes round differently; arccos near the hanging arm amplifies it most
HUMERUS_IN_FRAME3_AT_ZERO = np.array([[-1.0, 0, 0], [0, 0, -1.0], [0, -1.0, 0]])  # X_h Y_h Z_h
THORAX = np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]])  # columns X_t, Y_t, Z_t (global)


def _explicit(theta):
    """Per pose, with scipy's Rotation: R3 = Z-X-Z Euler (th0, th2, th3), the humerus turned by
    th4 about the frame's y (its axes at th4 = 0: X_h = -x3, Y_h = -z3, Z_h = -y3), then seen in
    thorax axes; and the forearm's direction R3 Ry(th5) z."""
    from scipy.spatial.transform import Rotation

    R, u5 = np.empty((len(theta), 3, 3)), np.empty((len(theta), 3))
    for n, t in enumerate(theta):
        r3 = Rotation.from_euler("ZXZ", [t[0], t[2], t[3]])
        arm = (r3 * Rotation.from_euler("Y", t[4])).as_matrix()
        R[n] = THORAX.T @ arm @ HUMERUS_IN_FRAME3_AT_ZERO
        u5[n] = (r3 * Rotation.from_euler("Y", t[5])).apply([0.0, 0.0, 1.0])
    return R, u5


def _wrapped_rad(x_deg, y_deg):
    return np.radians(_wrapped_diff(x_deg, y_deg))


def test_closed_form_equals_rotation_matrices_per_pose():
    """The elementwise closed form against matrices built per pose, over random poses within
    Table 2: R_h/t entry by entry, the ISB Y-X-Y angles against scipy's own Euler extraction
    (its Ry(a) Rx(b) Ry(c) with b in [0, 180] is Ry(a + 180) Rx(-b) Ry(c + 180)), and the
    forearm's angles from its direction, all to 1e-12 rad."""
    import warnings

    from scipy.spatial.transform import Rotation

    dtheta = sample_increments(PAPER, 3000, all_joints=True, seed=11)
    th = theta_rad(PAPER, dtheta)
    R, u5 = _explicit(th)
    np.testing.assert_allclose(anatomy.humerus_in_thorax(th), R, rtol=0, atol=1e-12)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no pose here is at scipy's gimbal lock
        a_, b_, c_ = np.degrees(Rotation.from_matrix(R).as_euler("YXY")).T
    a = anatomy.angles(PAPER, dtheta)
    assert a.humeral_elevation_deg.min() > 0.1 and a.humeral_elevation_deg.max() < 179.0
    assert np.abs(np.radians(a.humeral_elevation_deg - b_)).max() < TOL_RAD
    assert _wrapped_rad(a.plane_of_elevation_deg, a_ + 180.0).max() < TOL_RAD
    assert _wrapped_rad(a.isb_axial_rotation_deg, c_ + 180.0).max() < TOL_RAD
    assert _wrapped_rad(a.humeral_rotation_deg, a_ + c_).max() < TOL_RAD
    assert np.abs(np.radians(a.elbow_flexion_deg) - (th[:, 4] - th[:, 5])).max() < TOL_RAD
    fore_el = np.degrees(np.arccos(np.clip(-u5[:, 2], -1.0, 1.0)))
    assert np.abs(np.radians(a.forearm_elevation_deg - fore_el)).max() < TOL_RAD
    fore_plane = np.degrees(np.arctan2(u5[:, 0], -u5[:, 1]))
    assert _wrapped_rad(a.forearm_plane_deg, fore_plane).max() < TOL_RAD


@pytest.mark.parametrize("twist_deg", [0.0, 30.0, -55.0])
def test_closed_form_at_the_hanging_arm(twist_deg):
    """The degenerate pose: th4 = 180 deg with th2 = 0 hangs the arm straight down, where ISB's
    plane and axial rotation are undefined (both 0 here) and R_h/t is a turn about the vertical
    by the humeral rotation (R3 turned by th0 + th3): checked against the matrix built per
    pose and its rotation vector."""
    from scipy.spatial.transform import Rotation

    x = np.radians([0.0, 0.0, 0.0, twist_deg, 74.0, 90.0])
    th = theta_rad(PAPER, x[None, :])
    R, u5 = _explicit(th)
    np.testing.assert_allclose(anatomy.humerus_in_thorax(th), R, rtol=0, atol=1e-12)
    a = anatomy.angles(PAPER, x)
    assert a.humeral_elevation_deg[0] < np.degrees(TOL_RAD)
    assert a.plane_of_elevation_deg[0] == 0.0 and a.isb_axial_rotation_deg[0] == 0.0
    rotvec = Rotation.from_matrix(R[0]).as_rotvec()
    assert np.abs(rotvec[[0, 2]]).max() < TOL_RAD  # a turn about Y_t only
    assert _wrapped_rad(a.humeral_rotation_deg, np.degrees(rotvec[1]))[0] < TOL_RAD
    # th3 turns the hanging arm about the vertical, forward toward the body: internal, +
    assert a.humeral_rotation_deg[0] == pytest.approx(twist_deg, abs=1e-9)
    assert a.forearm_elevation_deg[0] < 1e-6  # the forearm hangs straight too


def test_angles_are_read_only_and_computed_once():
    a = anatomy.angles(PAPER, np.zeros((2, 6)))
    assert a.humeral_elevation_deg is a.humeral_elevation_deg  # kept once computed
    with pytest.raises(AttributeError):
        a.humeral_elevation_deg = np.zeros(2)
