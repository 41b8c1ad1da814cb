"""``evaluate``: the public API in SI units, its batching and threading, and the paper's figures."""

from __future__ import annotations

import helpers_model as ref
import numpy as np
import pytest

from app import Design, evaluate
from app.model import torques as torque_route
from app.studies.movements import paper_movements

# Sect. 4.3, NZFL springs: |M1,b| 650, |M2| 4500, |M3| 1960, |M4,b| 435, |M5,b| 135 N*mm.
# The paper rounds; the notes (and issue 2) ask for agreement within 1% of each.
PAPER_MAXIMA_NMM = {"M1b": 650.0, "M2": 4500.0, "M3": 1960.0, "M4b": 435.0, "M5b": 135.0}
PAPER_RTOL = 0.01


def test_paper_maxima_over_the_three_movements_within_one_percent():
    d = Design.paper()
    worst = dict.fromkeys(PAPER_MAXIMA_NMM, 0.0)
    for mov in paper_movements().values():
        ev = evaluate(d, mov.dtheta_rad)
        nmm = {
            "M1b": ev.balanced[:, 1],
            "M2": ev.holding[:, 2],
            "M3": ev.holding[:, 3],
            "M4b": ev.balanced[:, 4],
            "M5b": ev.balanced[:, 5],
        }
        for key, values in nmm.items():
            worst[key] = max(worst[key], float(np.max(np.abs(values))) * 1e3)
    for key, paper in PAPER_MAXIMA_NMM.items():
        assert worst[key] == pytest.approx(paper, rel=PAPER_RTOL), key


def test_springs_reduce_the_sprung_torques_on_the_movements():
    # Sect. 4.3: "the springs provided large reductions" at R1, R4, R5 - by at least 3x here
    d = Design.paper()
    for mov in paper_movements().values():
        ev = evaluate(d, mov.dtheta_rad)
        held = np.abs(ev.holding[:, [1, 4, 5]]).max(axis=0)
        left = np.abs(ev.balanced[:, [1, 4, 5]]).max(axis=0)
        assert np.all(left < held / 3), mov.name


NOTES_VECTORS_NMM = {  # model notes, holding torque at the END pose of each movement, N*mm
    "mov1": (0, -2621.07, -4304.54, -1962.35, -5898.27, -998.77),
    "mov2": (0, -2621.07, 4527.65, -1532.21, -6225.02, -1056.09),
    "mov3": (0, -2357.39, 1759.03, -454.54, -5643.42, 169.72),
}


@pytest.mark.parametrize("name", sorted(NOTES_VECTORS_NMM))
def test_test_vectors_through_the_public_api(name):
    # evaluate returns N*m; the notes print N*mm rounded to 0.01 (tolerance 0.011, as in
    # test_statics). The end pose comes from the movement ramp, so this also checks its last row.
    mov = paper_movements(samples=11)[name]
    ev = evaluate(Design.paper(), mov.dtheta_rad[-1])
    np.testing.assert_allclose(ev.holding[0] * 1e3, NOTES_VECTORS_NMM[name], rtol=0, atol=0.011)


def test_shapes_units_and_balanced_definition():
    d = Design.paper()
    dth = ref.random_increments(d, np.random.default_rng(40), 500)
    ev = evaluate(d, dth)
    assert len(ev) == 500
    assert ev.holding.shape == (500, 6)
    assert ev.spring.shape == (500, 3)
    assert ev.balanced.shape == (500, 6)
    assert ev.Q.shape == (500, 3)
    np.testing.assert_array_equal(ev.theta, np.radians(d.theta0_deg) + dth)
    assert np.all(ev.holding[:, 0] == 0.0)  # tau0 = 0 exactly through the batched kernel too
    assert np.all(np.isfinite(ev.balanced))
    # balanced = holding - spring at R1, R4, R5 (Eqs. 48-50), unchanged at R0, R2, R3
    np.testing.assert_array_equal(ev.balanced[:, [0, 2, 3]], ev.holding[:, [0, 2, 3]])
    np.testing.assert_array_equal(ev.balanced[:, [1, 4, 5]], ev.holding[:, [1, 4, 5]] - ev.spring)
    # stiffness in N/m: Eqs. 42-44 give N/mm
    np.testing.assert_allclose(ev.stiffness, ref.stiffness_eqs_42_44(d) * 1e3, rtol=1e-14)


def test_single_pose_equals_the_batch_row():
    d = ref.random_design(np.random.default_rng(41))
    dth = ref.random_increments(d, np.random.default_rng(42), 64)
    batch = evaluate(d, dth)
    for i in range(0, 64, 7):
        one = evaluate(d, dth[i])  # (6,) input
        assert one.holding.shape == (1, 6)
        np.testing.assert_array_equal(one.holding[0], batch.holding[i])
        np.testing.assert_array_equal(one.spring[0], batch.spring[i])
        np.testing.assert_array_equal(one.balanced[0], batch.balanced[i])
        np.testing.assert_array_equal(one.Q[0], batch.Q[i])
    as_list = evaluate(d, [float(x) for x in dth[3]])
    np.testing.assert_array_equal(as_list.holding[0], batch.holding[3])


def test_threaded_path_equals_unthreaded_rows_exactly():
    # N >= _PARALLEL_MIN runs the numpy route on the thread pool in blocks; below it one thread
    # does the same blocks. Elementwise numpy gives bit-identical rows either way, so compare
    # exactly: the threaded result against 3 unthreaded slices (their block boundaries differ
    # from the threaded run's) and against single poses of scattered rows.
    d = Design.paper()
    n = 200_003
    assert n >= torque_route._PARALLEL_MIN  # stays on the threaded path if the threshold moves
    dth = ref.random_increments(d, np.random.default_rng(43), n)
    theta0 = np.radians(d.theta0_deg)
    hold, spring, _ = torque_route.torques_numpy(d, dth, theta0)
    cuts = [0, 70_001, 140_000, n]
    for a, b in zip(cuts[:-1], cuts[1:], strict=True):
        part = torque_route.torques_numpy(d, dth[a:b], theta0)
        np.testing.assert_array_equal(hold[a:b], part[0])
        np.testing.assert_array_equal(spring[a:b], part[1])
    assert np.all(hold[:, 0] == 0.0)
    for i in np.random.default_rng(44).integers(0, n, 200):
        one = torque_route.torques_numpy(d, dth[i : i + 1], theta0)
        np.testing.assert_array_equal(one[0][0], hold[i])
        np.testing.assert_array_equal(one[1][0], spring[i])


def test_float32_and_integer_input_become_float64():
    d = Design.paper()
    dth = np.zeros((3, 6), dtype=np.float32)
    ev = evaluate(d, dth)
    assert ev.holding.dtype == np.float64
    np.testing.assert_array_equal(ev.holding, evaluate(d, np.zeros((3, 6), dtype=int)).holding)


def test_kinematics_property_matches_q():
    d = Design.paper()
    dth = ref.random_increments(d, np.random.default_rng(45), 100)
    ev = evaluate(d, dth)
    np.testing.assert_allclose(ev.kinematics.Q, ev.Q, rtol=0, atol=1e-14)


@pytest.mark.parametrize("n", [1, 7, 100, 1234, 20_000])
def test_the_limit_check_sees_every_pose_whatever_the_batch_length(n):
    # the check reduces blocks of 100 poses laid out as wide rows: a pose out of range in the
    # remainder rows or in a block must be found all the same
    from app.core.errors import InputError
    from app.model.evaluate import _column_extremes

    d = Design.paper()
    lo, hi = np.radians(d.dtheta_min_deg), np.radians(d.dtheta_max_deg)
    x = lo + np.random.default_rng(n).random((n, 6)) * (hi - lo)
    c_min, c_max = _column_extremes(x)
    np.testing.assert_array_equal(c_min, x.min(axis=0))
    np.testing.assert_array_equal(c_max, x.max(axis=0))
    for row in {0, n // 2, n - 1}:
        bad = x.copy()
        bad[row, 3] = hi[3] + 1e-6
        with pytest.raises(InputError, match=rf"dtheta\[{row}, 3\]"):
            evaluate(d, bad)
