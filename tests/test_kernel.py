"""The two routes to the torques (app.model.kernel): the rule that picks one, the compiled kernel's
sine, its parallel and serial passes, the batch parameters, the batch peaks against per-design
evaluations, the fallback when numba is missing, and the cache tied to the terms' sources. Each
route against the virtual-work derivative: tests/test_routes.py."""

from __future__ import annotations

import os
import subprocess
import sys

import helpers_model as ref
import numpy as np
import pytest

from app import Design, evaluate
from app.model import kernel, springs, terms
from app.model import params as model_params
from app.model.torques import torques_numpy
from app.studies.movements import paper_movements

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# The compiled kernel differs from numpy only in its sine and cosine (a few ulp): torques agree
# to 1e-12 of the torque scale g (m1 + m2) (l1 + l4 + l5), spring torques of max k b c.
RTOL = 1e-12

needs_numba = pytest.mark.skipif(
    not kernel.fast_available(), reason=f"compiled kernel not in use: {kernel.backend()}"
)


@needs_numba
def test_kernel_sine_and_cosine_agree_with_numpy_to_two_ulp():
    from app.model import _kernel_jit

    rng = np.random.default_rng(1)
    x = np.concatenate(
        [
            rng.uniform(-12.0, 12.0, 200_000),
            np.arange(-16, 17) * (np.pi / 4),  # the quadrant boundaries of the reduction
            np.arange(-16, 17) * (np.pi / 4) + 1e-9,
            [0.0, -0.0, 1e-300, np.radians(106.0), np.radians(-38.0)],
        ]
    )
    s, c = np.empty_like(x), np.empty_like(x)
    _kernel_jit.sincos_array(x, s, c)
    ulp = np.spacing(1.0)  # |sin|, |cos| <= 1: an absolute bound of 2 ulp of 1
    assert np.max(np.abs(s - np.sin(x))) <= 2 * ulp
    assert np.max(np.abs(c - np.cos(x))) <= 2 * ulp
    assert np.all(np.abs(s) <= 1.0) and np.all(np.abs(c) <= 1.0)


@needs_numba
def test_parallel_and_serial_compiled_paths_are_bit_identical():
    d = ref.random_design(np.random.default_rng(7))
    n = kernel._PARALLEL_MIN_ROWS + 12_345
    dth = ref.random_increments(d, np.random.default_rng(8), n)
    theta0 = np.radians(d.theta0_deg)
    whole = kernel._outputs(n)
    kernel.torques_into(d, dth, theta0, *whole)  # parallel
    for a, b in ((0, 999), (40_000, n)):
        part = kernel._outputs(b - a)
        kernel.torques_into(d, dth[a:b], theta0, *part)  # serial below the threshold
        if b - a < kernel._PARALLEL_MIN_ROWS:
            for x, y in zip(whole, part, strict=True):
                np.testing.assert_array_equal(x[a:b], y)


def test_batch_parameters_and_stiffness_equal_each_designs_own():
    rng = np.random.default_rng(9)
    designs = [Design.paper(), Design.paper().replace(k4=1.5)] + [
        ref.random_design(rng) for _ in range(6)
    ]
    values = {
        k: np.array([model_params.design_values(d)[k] for d in designs])
        for k in model_params.TORQUE_KEYS
    }
    k_batch = model_params.stiffness_n_per_mm(values)
    for d, row in zip(designs, k_batch, strict=True):
        # Eqs. 42-44 typed again in the helpers (independent of app.model.springs)
        expected = ref.stiffness_eqs_42_44(d)
        for j, kk in enumerate((d.k1, d.k4, d.k5)):
            if kk is not None:
                expected[j] = kk
        np.testing.assert_allclose(row, expected, rtol=1e-14)
        np.testing.assert_array_equal(row, springs.stiffness_n_per_mm(d))
    P = model_params.params_batch(values)
    for d, row in zip(designs, P, strict=True):
        np.testing.assert_array_equal(row, model_params.params(d))


def test_kernel_parameters_are_the_spring_installations_own_numbers():
    # the one statement of a spring (app.springs.geometry.SpringInstallation) packed as is
    rng = np.random.default_rng(13)
    for d in (Design.paper(), ref.random_design(rng), Design.paper().replace(k5=2.0)):
        P = model_params.params(d)
        for block, spring in zip(terms.SPRING_BLOCKS, springs.installations(d), strict=True):
            assert P[block + terms.B2C2] == spring.b2_plus_c2_m2
            assert P[block + terms.TWO_BC] == spring.two_bc_m2
            assert P[block + terms.KBC] == spring.kbc_nm
            assert P[block + terms.D0] == spring.d0_m
            assert P[block + terms.K] == spring.k_n_per_m
            assert P[block + terms.SLACK] == spring.slack_below_m


def _movements():
    movs = list(paper_movements(samples=301).values())
    return np.vstack([m.dtheta_rad for m in movs]), kernel.segment_bounds([len(m) for m in movs])


def _maxima_by_evaluate(d: Design, dth: np.ndarray, bounds: np.ndarray, torques) -> tuple:
    hold, spring, _ = torques(d, dth, np.radians(d.theta0_deg))
    bal = hold.copy()  # balanced by its definition, not the route's own
    bal[:, [1, 4, 5]] -= spring
    segs = [slice(a, b) for a, b in zip(bounds[:-1], bounds[1:], strict=True)]
    return (
        np.array([np.abs(hold[s]).max(axis=0) for s in segs]),
        np.array([np.abs(bal[s]).max(axis=0) for s in segs]),
    )


@pytest.mark.parametrize("path", ["compiled", "numpy"])
def test_batch_peaks_equal_per_design_evaluations(path):
    if path == "compiled" and not kernel.fast_available():
        pytest.skip(kernel.backend())
    kernel.warm_up()  # the compiled path even for this small batch
    rng = np.random.default_rng(11)
    base = ref.random_design(rng)
    designs = [base.replace(b4=float(b), c4=float(c)) for b in (60, 120, 200) for c in (15, 45)]
    designs += [base.replace(d01=0.0, k5=3.0)]
    values = {
        k: np.array([model_params.design_values(d)[k] for d in designs])
        for k in model_params.TORQUE_KEYS
    }
    dth, bounds = _movements()
    pk = kernel.peaks(
        model_params.params_batch(values), np.radians(base.theta0_deg), dth, bounds,
        force_numpy=path == "numpy",
    )  # fmt: skip
    assert pk.holding_max.shape == (len(designs), 3, 6)
    for i, d in enumerate(designs):
        # a candidate's peaks are its own design's per-pose torques' maxima, within 1e-12 of
        # the scale (the batch and the one-design pass are the same terms on either route)
        hold_np, bal_np = _maxima_by_evaluate(d, dth, bounds, torques_numpy)
        k = np.array(springs.stiffness_n_per_mm(d)) * 1e3
        tol = RTOL * max(ref.torque_scale(d), ref.spring_scale(d, k))
        assert np.max(np.abs(pk.holding_max[i] - hold_np)) <= tol
        assert np.max(np.abs(pk.balanced_max[i] - bal_np)) <= tol
        # spring force and stretch from the lengths of the 3D end points (helpers)
        theta = np.radians(d.theta0_deg) + dth
        length = ref.spring_lengths(d, theta)
        stretch = length - np.array([d.d01, d.d04, d.d05]) * 1e-3
        for s, (a, b) in enumerate(zip(bounds[:-1], bounds[1:], strict=True)):
            np.testing.assert_allclose(pk.stretch_min[i, s], stretch[a:b].min(axis=0), atol=1e-12)
            np.testing.assert_allclose(
                pk.force_max[i, s], (k * stretch[a:b]).max(axis=0), rtol=1e-10, atol=1e-9
            )


@needs_numba
def test_parallel_batch_equals_serial_batch_exactly():
    rng = np.random.default_rng(12)
    values = model_params.design_values(Design.paper())
    values = {k: np.full(40, v) for k, v in values.items()}
    values["b4"] = rng.uniform(60, 250, 40)
    values["d04"] = rng.uniform(0, 50, 40)
    P = model_params.params_batch(values)
    dth, bounds = _movements()
    th0 = np.radians(Design.paper().theta0_deg)
    a = kernel.peaks(P, th0, dth, bounds, parallel=True)
    b = kernel.peaks(P, th0, dth, bounds, parallel=False)
    c = kernel.Peaks.concatenate(
        [kernel.peaks(P[i : i + 7], th0, dth, bounds) for i in range(0, 40, 7)]
    )
    for field in ("holding_max", "balanced_max", "force_max", "stretch_min"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field))
        np.testing.assert_array_equal(getattr(a, field), getattr(c, field))


def _run(code: str, env_extra: dict[str, str]) -> str:
    env = {k: v for k, v in os.environ.items() if k != "EXOPROTO_KERNEL"} | env_extra
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True, timeout=120
    )
    assert out.returncode == 0, out.stderr
    return out.stdout


def test_without_numba_evaluate_falls_back_to_numpy_and_says_so():
    # numba made unimportable in a fresh interpreter: the same figures, from the numpy path
    code = (
        "import sys; sys.modules['numba'] = None\n"
        "import numpy as np\n"
        "from app import Design, evaluate\nfrom app.model import kernel\n"
        "ev = evaluate(Design.paper(), np.radians([0, -15, -5, 15, -45, -100]))\n"
        "print(kernel.backend()); print(repr(float(ev.balanced[0, 4])))\n"
    )
    lines = _run(code, {}).splitlines()
    assert lines[0].startswith("numpy (numba unavailable")
    assert "pip install .[fast]" in lines[0]
    d = Design.paper()
    dth = np.radians([[0, -15, -5, 15, -45, -100]])
    hold, spring, _ = torques_numpy(d, dth, np.radians(d.theta0_deg))
    assert float(lines[1]) == hold[0, 4] - spring[0, 1]
    forced = _run(
        "from app.model import kernel; print(kernel.backend())", {"EXOPROTO_KERNEL": "numpy"}
    )
    assert forced.startswith("numpy (EXOPROTO_KERNEL=numpy)")


def test_concurrent_callers_get_the_same_numbers_as_one_caller():
    # the browser app evaluates from several threads at once; numba's parallel kernels must not
    # run concurrently (workqueue layer), so only one takes the pool, the others run serially
    from concurrent.futures import ThreadPoolExecutor

    d = Design.paper()
    dth = ref.random_increments(d, np.random.default_rng(13), kernel._PARALLEL_MIN_ROWS + 5000)
    want = evaluate(d, dth)
    with ThreadPoolExecutor(4) as pool:
        got = list(pool.map(lambda _: evaluate(d, dth), range(8)))
    for ev in got:
        np.testing.assert_array_equal(ev.holding, want.holding)
        np.testing.assert_array_equal(ev.spring, want.spring)


def test_a_small_command_does_not_load_numba():
    code = (
        "import sys, numpy as np\n"
        "from app import Design, evaluate\n"
        "evaluate(Design.paper(), np.zeros((1000, 6)))\n"
        "print('numba' in sys.modules)\n"
    )
    assert _run(code, {}).strip() == "False"


def test_the_route_depends_on_the_install_the_variable_and_the_size_alone(monkeypatch):
    monkeypatch.delenv("EXOPROTO_KERNEL", raising=False)
    small, large = kernel.LOAD_MIN_ROWS - 1, kernel.LOAD_MIN_ROWS
    assert not kernel.compiled_route(small)
    assert kernel.compiled_route(large) == kernel.fast_available()
    assert kernel.compiled_route(small) is False  # also once numba has loaded
    monkeypatch.setenv("EXOPROTO_KERNEL", "numpy")
    assert not kernel.compiled_route(10**9)
    monkeypatch.setenv("EXOPROTO_KERNEL", "numba")
    assert kernel.compiled_route(1) == kernel.fast_available()


@needs_numba
def test_the_compiled_cache_is_keyed_on_the_terms_sources():
    """numba keys its on-disk cache on the cached function's own file and its closure
    variables: the kernels close over a hash of the files whose functions they inline, so an
    edit there cannot load a stale kernel."""
    import hashlib
    from pathlib import Path

    from app.model import _kernel_jit
    from app.springs import law

    text = b"".join(Path(m.__file__).read_bytes() for m in (terms, law))
    assert int(hashlib.sha256(text).hexdigest()[:15], 16) == _kernel_jit.STAMP
    for f in (_kernel_jit.torques_serial, _kernel_jit.peaks_serial, _kernel_jit.peaks_parallel,
              _kernel_jit.pose_table):  # fmt: skip
        cells = [c.cell_contents for c in f.py_func.__closure__]
        assert _kernel_jit.STAMP in cells, f
