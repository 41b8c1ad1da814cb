"""app.studies.objectives against brute force: the objective evaluated directly on a dense grid of
x over each row's interval (independent of the cutting planes), with the grid's own error
bound: the objective is Lipschitz in x with constant L = max |b|, so the true minimum lies
within L h / 2 below the grid's best (h the grid step)."""

import numpy as np
import pytest

from app.core.errors import InputError
from app.studies.objectives import fit_rows, golden_rows, minimise_rows

GRID = 4_001


def direct(a, b, x, objective):
    """The objective of a - x b by its definition, worst over corners: (R,) for x (R,)."""
    res = a - x[:, None, None] * b
    if objective == "max":
        return np.abs(res).max(axis=-1).max(axis=-1)
    return np.sqrt((res * res).mean(axis=-1)).max(axis=-1)


def problems(seed, rows=40, corners=3, poses=60):
    rng = np.random.default_rng(seed)
    a = rng.normal(0.0, 100.0, (rows, corners, poses))
    b = rng.normal(1.0, 1.0, (rows, corners, poses))
    lo = rng.uniform(-80.0, 20.0, rows)
    hi = lo + rng.uniform(0.0, 120.0, rows)
    hi[:3] = lo[:3]  # a point interval
    b[3] = 0.0  # nothing depends on x
    a[4] = 5.0 * b[4] + 1e-3 * rng.normal(size=b[4].shape)  # an almost exact fit inside
    lo[4], hi[4] = -10.0, 30.0
    return a, b, lo, hi


@pytest.mark.parametrize("objective", ["max", "rms"])
@pytest.mark.parametrize("corners", [1, 4])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_fit_rows_reaches_the_dense_grids_minimum(objective, corners, seed):
    a, b, lo, hi = problems(seed, corners=corners)
    x, value = fit_rows(a, b, lo, hi, objective)
    assert np.all((lo - 1e-12 <= x) & (x <= hi + 1e-12))  # inside each interval
    assert value == pytest.approx(direct(a, b, x, objective), rel=1e-12, abs=1e-12)
    t = np.linspace(0.0, 1.0, GRID)
    for r in range(len(lo)):
        xs = lo[r] + t * (hi[r] - lo[r])
        grid = direct(
            np.repeat(a[r : r + 1], GRID, 0), np.repeat(b[r : r + 1], GRID, 0), xs, objective
        )
        h = (hi[r] - lo[r]) / (GRID - 1)
        slack = np.abs(b[r]).max() * h / 2
        scale = max(1.0, float(grid.min()))
        assert value[r] <= grid.min() + 1e-9 * scale, r  # no worse than brute force
        assert value[r] >= grid.min() - slack - 1e-9 * scale, r  # and brute force cannot beat it


def test_fit_rows_takes_two_dimensional_inputs_as_one_corner():
    a, b, lo, hi = problems(5, corners=1)
    _, v2 = fit_rows(a[:, 0], b[:, 0], lo, hi, "max")
    _, v3 = fit_rows(a, b, lo, hi, "max")
    np.testing.assert_array_equal(v2, v3)


def test_an_exact_line_is_found_exactly():
    # r = a - x b vanishes at x = 2.5 for every pose: the worst case there is zero
    b = np.linspace(-3.0, 4.0, 50)[None, :]
    a = 2.5 * b
    for objective in ("max", "rms"):
        x, value = fit_rows(a, b, [0.0], [10.0], objective)
        assert x[0] == pytest.approx(2.5, abs=1e-9) and value[0] == pytest.approx(0.0, abs=1e-8)


def test_the_end_of_the_interval_when_the_minimum_lies_outside():
    b = np.ones((1, 10))
    a = np.full((1, 10), 50.0)  # best x = 50, interval [0, 10]: x = 10, value 40
    x, value = fit_rows(a, b, [0.0], [10.0], "max")
    assert x[0] == 10.0 and value[0] == pytest.approx(40.0)


def test_minimise_rows_converges_on_a_smooth_objective():
    # f(x) = cosh(x - x0): smooth and convex; the bisection safeguard must still close in
    x0 = np.array([0.3, -1.7, 2.2])

    def value_slope(x, rows):
        return np.cosh(x - x0[rows]), np.sinh(x - x0[rows])

    x, f = minimise_rows(value_slope, np.full(3, -5.0), np.full(3, 5.0))
    np.testing.assert_allclose(x, x0, atol=1e-4)
    np.testing.assert_allclose(f, 1.0, rtol=1e-9)


def test_golden_rows_agrees_on_a_parabola():
    x, f = golden_rows(lambda x: (x - 1.25) ** 2 + 3.0, np.array([-4.0]), np.array([4.0]))
    assert x[0] == pytest.approx(1.25, abs=1e-6) and f[0] == pytest.approx(3.0)


def test_an_unknown_objective_is_refused_with_the_choices():
    with pytest.raises(InputError, match="objective.*max.*rms"):
        fit_rows(np.zeros((1, 3)), np.ones((1, 3)), [0.0], [1.0], "mean")


def test_an_open_interval_is_refused_not_answered_with_inf():
    with pytest.raises(ValueError, match="finite"):
        fit_rows(np.zeros((1, 2, 3)), np.ones((1, 2, 3)), [0.0], [np.inf], "rms")
    with pytest.raises(ValueError, match="finite"):
        fit_rows(np.zeros((1, 3)), np.ones((1, 3)), [np.nan], [1.0], "max")
