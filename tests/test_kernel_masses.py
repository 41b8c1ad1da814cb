"""The device's masses and payload in the kernel's one pass (issue 21): the compiled per-pose
kernel and its numpy twin write holding, spring and balanced with every mass in them, and
``evaluate`` no longer adds ``bodies.extra_holding`` after them. Checked against Pinocchio's
generalized gravity on the design's URDF (app.export.dynamics), against the pure-numpy reference
route (app.model.statics + app.design.bodies, what evaluate falls back to without the kernel) and
against the virtual work of every mass (helpers_model.total_potential, complex step)."""

from __future__ import annotations

import helpers_model as ref
import numpy as np
import pinocchio as pin
import pytest

from app import Design, evaluate
from app.core.paths import example
from app.design import bodies
from app.export import dynamics
from app.model import evaluate as model
from app.model import kernel, statics
from app.studies.movements import paper_movements

# Pinocchio's RNEA and the closed forms round differently: ~1e-15 of the torque measured
REL = 1e-9
DESIGNS = {
    "realistic + 1.2 kg": lambda: Design.load(example("realistic.json")).replace(payload_kg=1.2),
    "paper + 1.2 kg": lambda: Design.paper().replace(payload_kg=1.2),
    "every kind of mass": ref.loaded_design,
}
N_POSES = 3000

needs_numba = pytest.mark.skipif(
    not kernel.fast_available(), reason=f"compiled kernel not in use: {kernel.backend()}"
)


def _poses(design: Design, seed: int) -> np.ndarray:
    """Random increments within Table 2 (the corners of the range box first)."""
    return ref.random_increments(design, np.random.default_rng(seed), N_POSES)


def _compiled(design: Design, dtheta: np.ndarray):
    """The compiled kernel, whatever the batch size (kernel.torques_into never takes numpy)."""
    out = kernel._outputs(dtheta.shape[0])
    kernel.torques_into(design, dtheta, np.radians(design.theta0_deg), *out)
    return out


def _pinocchio_gravity(design: Design, dtheta: np.ndarray) -> np.ndarray:
    """computeGeneralizedGravity per pose on the design's URDF (q = the increments), N*m."""
    rb = dynamics.rigid_body_model(design, gravity=True)
    data = rb.model.createData()
    out = np.empty((dtheta.shape[0], 6))
    q = np.zeros(6)
    for k, dq in enumerate(dtheta):
        q[rb.iq] = dq
        out[k] = pin.computeGeneralizedGravity(rb.model, data, q)[rb.iv]
    return out


def _assert_close(got: np.ndarray, want: np.ndarray, what: str) -> None:
    """Per joint R1..R5: |got - want| <= REL x the largest |want| of that joint; R0 exactly 0."""
    assert np.all(got[:, 0] == 0.0), what
    scale = np.abs(want[:, 1:]).max(axis=0)
    assert np.all(scale > 0.1), scale  # every joint carries a load: the comparison can fail
    err = np.abs(got[:, 1:] - want[:, 1:]).max(axis=0) / scale
    assert np.all(err <= REL), f"{what}: relative error per joint {err}"


@needs_numba
@pytest.mark.parametrize("name", DESIGNS)
def test_compiled_twin_and_pinocchio_give_the_same_holding_torque(name, monkeypatch):
    design = DESIGNS[name]()
    assert bodies.has_extra_masses(design)
    assert np.any(kernel.params(design)[kernel.N_TWO_MASS :] != 0.0)
    dth = _poses(design, seed=len(name))
    theta0 = np.radians(design.theta0_deg)
    hold_c, spring_c, bal_c = _compiled(design, dth)
    hold_t, spring_t, bal_t = kernel.torques_kernel_numpy(design, dth, theta0)
    # the numpy twin repeats the compiled operations: the same bits, masses included
    np.testing.assert_array_equal(hold_t, hold_c)
    np.testing.assert_array_equal(spring_t, spring_c)
    np.testing.assert_array_equal(bal_t, bal_c)
    # Pinocchio's generalized gravity on the generated URDF, every mass of app.design.bodies
    gravity = _pinocchio_gravity(design, dth)
    _assert_close(hold_c, gravity, "compiled kernel vs Pinocchio")
    _assert_close(hold_t, gravity, "numpy twin vs Pinocchio")
    # the reference route: statics' closed forms plus bodies' extra masses, app.core.trig's sine
    reference = statics.holding_torques(design, theta0 + dth)
    _assert_close(hold_c, reference, "compiled kernel vs app.model.statics + bodies")
    # the masses are in the holding torque: without them the kernel would miss them by far
    bare = model.torques_numpy(design, dth, theta0)[0]
    assert np.abs(bare - gravity).max() > 1e3 * REL * np.abs(gravity).max()
    # balanced: exactly holding - spring (R1, R4, R5), the spring itself as on the bare route
    expected = hold_c.copy()
    expected[:, [1, 4, 5]] -= spring_c
    np.testing.assert_array_equal(bal_c, expected)
    np.testing.assert_allclose(spring_c, model.torques_numpy(design, dth, theta0)[1], atol=1e-12)
    # evaluate with the compiled kernel forced: its numbers, nothing added after the pass
    monkeypatch.setenv("EXOPROTO_KERNEL", "numba")
    ev = evaluate(design, dth)
    np.testing.assert_array_equal(ev.holding, hold_c)
    np.testing.assert_array_equal(ev.balanced, bal_c)


@pytest.mark.parametrize("name", DESIGNS)
def test_evaluate_on_either_route_carries_every_mass_once(name, monkeypatch):
    """The kernel route (compiled, or its twin below kernel.LOAD_MIN_ROWS) and the fallback
    without the kernel (torques_numpy + bodies.extra_holding, kept as the reference) agree, and
    both equal the virtual work of every mass (complex step of the whole potential)."""
    design = DESIGNS[name]()
    dth = _poses(design, seed=40 + len(name))
    fast = evaluate(design, dth)
    with monkeypatch.context() as m:
        m.setattr(kernel, "torques", lambda *args: None)  # no kernel: the numpy reference route
        slow = evaluate(design, dth)
    theta0 = np.radians(design.theta0_deg)
    hold, spring, bal = model.torques_numpy(design, dth, theta0)
    extra = bodies.extra_holding(design, theta0, dth)
    np.testing.assert_array_equal(slow.holding, hold + extra)
    np.testing.assert_array_equal(slow.balanced, bal + extra)
    np.testing.assert_array_equal(slow.spring, spring)
    _assert_close(fast.holding, slow.holding, "kernel route vs numpy route")
    _assert_close(fast.balanced, slow.balanced, "kernel route vs numpy route (balanced)")
    theta = theta0 + dth[:200]
    tau = ref.complex_step_gradient(lambda t: ref.total_potential(design, t), theta)
    _assert_close(fast.holding[:200], tau, "kernel route vs virtual work")


@pytest.mark.parametrize("path", ["compiled", "numpy"])
def test_batch_peaks_of_a_loaded_design_equal_its_per_pose_torques(path):
    """The batch (peaks) and the per-pose pass share one statement of the extra masses
    (_kernel_jit._extra_torques; kernel_numpy.extra_torques): the same bits on the same path."""
    if path == "compiled" and not kernel.fast_available():
        pytest.skip(kernel.backend())
    kernel.warm_up()
    design = ref.loaded_design()
    movs = list(paper_movements(samples=301).values())
    dth = np.vstack([m.dtheta_rad for m in movs])
    bounds = kernel.segment_bounds([len(m) for m in movs])
    theta0 = np.radians(design.theta0_deg)
    pk = kernel.peaks(kernel.params(design)[None, :], theta0, dth, bounds,
                      force_numpy=path == "numpy")  # fmt: skip
    if path == "compiled":
        hold, _, bal = _compiled(design, dth)
    else:
        hold, _, bal = kernel.torques_kernel_numpy(design, dth, theta0)
    for s, (a, b) in enumerate(zip(bounds[:-1], bounds[1:], strict=True)):
        np.testing.assert_array_equal(pk.holding_max[0, s], np.abs(hold[a:b]).max(axis=0))
        np.testing.assert_array_equal(pk.balanced_max[0, s], np.abs(bal[a:b]).max(axis=0))
