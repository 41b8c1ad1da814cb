"""Every route to the torques against one independent reference: d(V + U)/dth by complex step.

The routes: the numpy route (app.model.torques), the compiled kernel (app.model._kernel_jit),
the front door ``evaluate``, the design studies' peaks on both routes (each pose its own
segment, so a peak is the pose's |torque|), and the engines on a fresh export of the design:
Pinocchio (URDF), MuJoCo (MJCF) and OpenSim. The reference is written from the paper and the
notes in tests/helpers_model.py: V from the printed A matrices and the mass positions (plus
every device mass and the payload), U = sum k/2 (d - d0)^2 with d from 3D end points.

Contract between the model's routes: 1e-12 of the torque scale g (m1 + m2) (l1 + l4 + l5)
(they differ only in their sine and cosine). The engines integrate their own kinematics in
floating point through closed loops and a solver: 1e-9 of the scale for Pinocchio and MuJoCo,
1e-8 for OpenSim (its assembly solver; the crosscheck's 1e-3 N*mm tolerance is far above both).
"""

from __future__ import annotations

import helpers_model as ref
import numpy as np
import pytest

from app import Design, evaluate
from app.export.crosscheck import engine_balanced_nm
from app.model import kernel, springs
from app.model.params import params
from app.model.torques import torques_numpy

MODEL_TOL = 1e-12
ENGINE_TOL = {"pinocchio": 1e-9, "mujoco": 1e-9, "opensim": 1e-8}


def _designs() -> dict[str, Design]:
    return {
        "paper": Design.paper(),
        "random": ref.random_design(np.random.default_rng(5)).replace(k4=0.9),  # an override
        "loaded": ref.loaded_design(1.5),  # links, motors, payload; springs carry the device
    }


DESIGNS = _designs()


def _reference(design: Design, dq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(holding dV/dth, balanced d(V + U)/dth), N*m, (N, 6), by complex step."""
    theta = np.radians(design.theta0_deg) + dq
    k = np.array(springs.stiffness_n_per_mm(design)) * 1e3

    def total(t):
        return ref.total_potential(design, t) + ref.spring_energy(design, t, k)

    return (
        ref.complex_step_gradient(lambda t: ref.total_potential(design, t), theta),
        ref.complex_step_gradient(total, theta),
    )


def _numpy(design, dq):
    hold, _, bal = torques_numpy(design, dq, np.radians(design.theta0_deg))
    return hold, bal


def _compiled(design, dq):
    if not kernel.fast_available():
        pytest.skip(f"compiled kernel not in use: {kernel.backend()}")
    n = len(dq)
    out = (np.empty((n, 6)), np.empty((n, 3)), np.empty((n, 6)))
    kernel.torques_into(design, dq, np.radians(design.theta0_deg), *out)
    return out[0], out[2]


def _evaluate(design, dq):
    ev = evaluate(design, dq)
    return ev.holding, ev.balanced


def _peaks(force_numpy: bool):
    def run(design, dq, monkeypatch):
        if not force_numpy:
            if not kernel.fast_available():
                pytest.skip(f"compiled kernel not in use: {kernel.backend()}")
            monkeypatch.setenv("EXOPROTO_KERNEL", "numba")  # compiled for any size
        P = params(design)[None, :]
        bounds = np.arange(len(dq) + 1)  # one segment per pose
        out = kernel.peaks(P, np.radians(design.theta0_deg), dq, bounds, force_numpy=force_numpy)
        return out.holding_max[0], out.balanced_max[0]

    return run


ROUTES = {
    "numpy": _numpy,
    "compiled": _compiled,
    "evaluate": _evaluate,
    "peaks-numpy": _peaks(True),
    "peaks-compiled": _peaks(False),
}


@pytest.mark.parametrize("name", DESIGNS)
@pytest.mark.parametrize("route", ROUTES)
def test_every_model_route_is_the_derivative_of_the_potential(route, name, monkeypatch):
    design = DESIGNS[name]
    dq = ref.random_increments(design, np.random.default_rng(11), 400)
    fn = ROUTES[route]
    hold, bal = fn(design, dq, monkeypatch) if route.startswith("peaks") else fn(design, dq)
    want_hold, want_bal = _reference(design, dq)
    if route.startswith("peaks"):  # peaks are magnitudes
        want_hold, want_bal = np.abs(want_hold), np.abs(want_bal)
    scale = ref.torque_scale(design)
    assert np.abs(hold - want_hold).max() <= MODEL_TOL * scale
    assert np.abs(bal - want_bal).max() <= MODEL_TOL * scale
    # the springs do work: balanced differs from holding by far more than the tolerance
    assert np.abs(bal - hold).max() > 1e3 * MODEL_TOL * scale


@pytest.mark.parametrize("name", ["paper", "loaded"])
@pytest.mark.parametrize("engine", ENGINE_TOL)
def test_every_engine_is_the_derivative_of_the_potential(engine, name):
    if engine != "pinocchio":
        pytest.importorskip(engine)
    design = DESIGNS[name]
    dq = ref.random_increments(design, np.random.default_rng(12), 94)[-30:]  # 30 inside the box
    balanced = engine_balanced_nm(design, dq, engine)
    want = _reference(design, dq)[1]
    assert np.abs(balanced - want).max() <= ENGINE_TOL[engine] * ref.torque_scale(design)
