"""The device's masses and payload in the torques' one pass: both routes (numpy and compiled)
write holding, spring and balanced with every mass in them. Checked against Pinocchio's
generalized gravity on the design's URDF (app.export.dynamics), against the potential of every
mass (helpers_model.total_potential, complex step), and the batch peaks against the per-pose
torques."""

from __future__ import annotations

import helpers_model as ref
import numpy as np
import pinocchio as pin
import pytest

from app import Design
from app.core.paths import example
from app.design import bodies
from app.export import dynamics
from app.model import kernel, terms
from app.model.params import params
from app.model.torques import torques_numpy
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


def _route(route: str, design: Design, dtheta: np.ndarray):
    if route == "numpy":
        return torques_numpy(design, dtheta, np.radians(design.theta0_deg))
    if not kernel.fast_available():
        pytest.skip(f"compiled kernel not in use: {kernel.backend()}")
    return _compiled(design, dtheta)


@pytest.mark.parametrize("route", ["numpy", "compiled"])
@pytest.mark.parametrize("name", DESIGNS)
def test_both_routes_and_pinocchio_give_the_same_holding_torque(name, route):
    design = DESIGNS[name]()
    assert bodies.has_extra_masses(design)
    device = slice(terms.DEVICE, terms.DEVICE + terms.N_DEVICE)
    assert np.any(params(design)[device] != 0.0)
    dth = _poses(design, seed=len(name))
    hold, spring, bal = _route(route, design, dth)
    # Pinocchio's generalized gravity on the generated URDF, every mass of app.design.bodies
    gravity = _pinocchio_gravity(design, dth)
    _assert_close(hold, gravity, f"{route} route vs Pinocchio")
    # the potential of every mass, written from the A chain in the helpers (complex step)
    theta = np.radians(design.theta0_deg) + dth[:200]
    tau = ref.complex_step_gradient(lambda t: ref.total_potential(design, t), theta)
    _assert_close(hold[:200], tau, f"{route} route vs virtual work")
    # the masses are in the holding torque: without them the torques would miss by far
    bare = torques_numpy(design.replace(payload_kg=0.0, motor_masses=False,
                                        **{f"link{i}_kg": 0.0 for i in range(1, 6)}),
                         dth, np.radians(design.theta0_deg))[0]  # fmt: skip
    assert np.abs(bare - gravity).max() > 1e3 * REL * np.abs(gravity).max()
    # balanced: holding - spring at R1, R4, R5 (terms.balanced), holding elsewhere
    expected = hold.copy()
    expected[:, [1, 4, 5]] -= spring
    np.testing.assert_array_equal(bal, expected)


@pytest.mark.parametrize("route", ["compiled", "numpy"])
def test_batch_peaks_of_a_loaded_design_equal_its_per_pose_torques(route, monkeypatch):
    """The batch (peaks) and the per-pose pass are the same terms: the maxima of the per-pose
    torques on the same route to a few ulp of the torque scale."""
    if route == "compiled":
        if not kernel.fast_available():
            pytest.skip(kernel.backend())
        monkeypatch.setenv("EXOPROTO_KERNEL", "numba")
    design = ref.loaded_design()
    movs = list(paper_movements(samples=301).values())
    dth = np.vstack([m.dtheta_rad for m in movs])
    bounds = kernel.segment_bounds([len(m) for m in movs])
    theta0 = np.radians(design.theta0_deg)
    pk = kernel.peaks(params(design)[None, :], theta0, dth, bounds, force_numpy=route == "numpy")
    hold, _, bal = _route(route, design, dth)
    tol = 1e-14 * ref.torque_scale(design)
    for s, (a, b) in enumerate(zip(bounds[:-1], bounds[1:], strict=True)):
        assert np.abs(pk.holding_max[0, s] - np.abs(hold[a:b]).max(axis=0)).max() <= tol
        assert np.abs(pk.balanced_max[0, s] - np.abs(bal[a:b]).max(axis=0)).max() <= tol
