"""Benchmark of the wearer's muscles (issue 26, app.wearer.muscles). A script, not a timed test.

Prints, with the machine (CPU, cores, load) first:
1. the model's first load (MyoArm compiled in MuJoCo, once per process);
2. the live readout, one pose at a time (what a slider asks): the muscles for the three cases,
   moment arms included (the posture on the model's coordinates, the tendons' lengths and moment
   arms, force-length, gravity, the device's wrenches, static optimisation, the glenohumeral
   reaction), given the device's equilibria (the Wearer tab has them already: wearer_report
   finds them); and beside it the equilibria themselves (app.wearer.coupled), for the total;
3. batched: poses/s of the same over ``--poses`` poses of Mov 1 and Mov 3, given the equilibria,
   and the equilibria's own rate;
4. the engine cross-check on 5 poses: the net moments against MuJoCo's mj_inverse (on a model
   compiled here, constraints off, the device's and the payload's forces by mj_applyFT), the
   activations against scipy's SLSQP, moment equality of the module's activations.

The machine is shared: the best of ``--repeats`` rounds is reported, with the median, and the
muscles' CPU time beside their wall time (on a loaded machine the wall time waits for a core).

Run: .venv/bin/python benchmarks/bench_muscles.py [--poses 1000] [--repeats 5]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from app import Design  # noqa: E402
from app.design.kinematics import theta_rad  # noqa: E402
from app.studies.movements import paper_movements  # noqa: E402
from app.wearer import coupled  # noqa: E402
from app.wearer.cuffs import Cuffs  # noqa: E402
from benchmarks.bench_model import machine  # noqa: E402


def _poses(n: int) -> np.ndarray:
    """``n`` poses of Mov 1 and Mov 3 (Mov 2 leaves the model's plane of elevation)."""
    mov = paper_movements(max(n // 2, 2))
    return np.vstack([mov["mov1"].dtheta_rad, mov["mov3"].dtheta_rad])[:n]


def _equilibria(design: Design, x: np.ndarray) -> dict:
    return {m: coupled.equilibrium(design, x, m) for m in ("off", "on")}


def _best(times: list[float]) -> str:
    return f"best {min(times):.2f}, median {statistics.median(times):.2f}"


def cross_check(design: Design, x: np.ndarray) -> list[str]:
    """The engine's route on the poses ``x`` (see the module); one line per check."""
    import mujoco
    from myo_sim.build.compose import build_spec
    from scipy.optimize import minimize

    from app.wearer.muscles import CASES, muscles
    from app.wearer.muscles.model import COORDINATES, MODEL

    res = muscles(design, x)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        m = build_spec(MODEL).compile()
    d = mujoco.MjData(m)
    m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)
    adr = [m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, c + "_r")]
           for c in COORDINATES]  # fmt: skip

    def full(q4):
        qpos = np.zeros(m.nq)
        qpos[adr] = q4
        for e in range(m.neq):  # the rhythm: q1 = c0 + c1 q2
            c = m.eq_data[e]
            qpos[m.jnt_qposadr[m.eq_obj1id[e]]] = c[0] + c[1] * qpos[m.jnt_qposadr[m.eq_obj2id[e]]]
        return qpos

    proj = np.stack([full(np.eye(4)[k]) - full(np.zeros(4)) for k in range(4)], axis=1)
    body = {n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, n)
            for n in ("torso", "humphant_r", "humerus_r", "ulna_r", "thirdmc_r")}  # fmt: skip
    mujoco.mj_kinematics(m, d)
    to_model = d.xmat[body["torso"]].reshape(3, 3) @ np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0]])
    th = theta_rad(design, x)
    k, rho = coupled.cuff_springs(Cuffs(), coupled.TORSION_NM_PER_DEG)
    arm = coupled.wearer_arm(design, th, Cuffs(), rho, "initial")
    eqs = {"springs_only": coupled.equilibrium(design, x, "off"),
           "motors_on": coupled.equilibrium(design, x, "on")}  # fmt: skip
    th0 = np.radians(design.theta0_deg)
    moment_err = activation_err = balance_err = 0.0
    for i in range(len(x)):
        d.qpos[:] = full(res.q[i])
        d.qvel[:] = 0.0
        d.qacc[:] = 0.0
        mujoco.mj_inverse(m, d)
        pay = np.zeros(m.nv)
        mujoco.mj_applyFT(m, d, np.array([0, 0, -9.81 * design.payload_kg]), np.zeros(3),
                          d.xipos[body["thirdmc_r"]].copy(), body["thirdmc_r"], pay)  # fmt: skip
        for case in CASES:
            dev = np.zeros(m.nv)
            if case in eqs:
                p_dev = coupled.device_points(design, eqs[case].dtheta[i : i + 1] + th0,
                                              Cuffs(), rho)[0]  # fmt: skip
                f = k[:, None] * (p_dev - arm.points[i])
                for j in range(6):
                    seg, joint, origin = (("humerus_r", "humphant_r", arm.centre[i]) if j < 3
                                          else ("ulna_r", "ulna_r", arm.elbow[i]))  # fmt: skip
                    torque = to_model @ np.cross(arm.points[i, j] - origin, f[j])
                    mujoco.mj_applyFT(m, d, to_model @ f[j], torque,
                                      d.xpos[body[joint]].copy(), body[seg], dev)  # fmt: skip
            engine = proj.T @ (d.qfrc_inverse - pay - dev)
            moment_err = max(moment_err, float(np.abs(engine - res.net_nm[case][i]).max()))
            a_mat = res.moment_arm[i] * res.force[i][None, :]
            a = res.activation[case][i]
            balance_err = max(balance_err, float(np.abs(a_mat @ a - engine).max()))
            ref = minimize(
                lambda z: z @ z, np.full(len(a), 0.1), jac=lambda z: 2 * z, method="SLSQP",
                bounds=[(0.0, 1.0)] * len(a),
                constraints=[{"type": "eq", "fun": lambda z, A=a_mat, b=engine: A @ z - b,
                              "jac": lambda z, A=a_mat: A}],
                options={"ftol": 1e-12, "maxiter": 1000},
            )  # fmt: skip
            activation_err = max(activation_err, float(np.abs(ref.x - a).max()))
    return [
        f"  net moments vs mj_inverse, largest difference: {moment_err:.2e} N*m (limit 1e-6)",
        f"  activations vs scipy SLSQP, largest difference: {activation_err:.2e} (limit 0.02)",
        f"  moment equality of the activations (against the engine's moments): "
        f"{balance_err:.2e} N*m (limit 1e-6)",
        f"  ({len(x)} poses x {len(CASES)} cases, the design's payload {design.payload_kg:g} kg)",
    ]


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--poses", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args(argv)
    from app.wearer.muscles import available, muscles
    from app.wearer.muscles.model import PACKAGE, load

    print(f"machine: {machine()}")
    if not available():
        print(f"the muscles extra ({PACKAGE}) is not installed: nothing to measure")
        return
    design = Design()
    t = time.perf_counter()
    arm = load()
    print(f"model: MyoArm ({PACKAGE} {arm.version}), first load {time.perf_counter() - t:.2f} s")

    one = _poses(40)
    eqs1 = [_equilibria(design, one[i : i + 1]) for i in range(len(one))]
    muscles(design, one[:1], equilibria=eqs1[0])  # warm
    live, eq_live, live_cpu = [], [], []
    for _ in range(args.repeats):
        for i in range(len(one)):
            t = time.perf_counter()
            _equilibria(design, one[i : i + 1])
            t1, c1 = time.perf_counter(), time.process_time()
            muscles(design, one[i : i + 1], equilibria=eqs1[i])
            t2, c2 = time.perf_counter(), time.process_time()
            eq_live.append((t1 - t) * 1e3)
            live.append((t2 - t1) * 1e3)
            live_cpu.append((c2 - c1) * 1e3)
    print("live readout, one pose (ms per pose; target <= 20 ms, moment arms included):")
    print(f"  muscles, three cases, given the equilibria: {_best(live)} "
          f"(CPU time: median {statistics.median(live_cpu):.2f})")  # fmt: skip
    print(f"  the device's two equilibria (app.wearer.coupled): {_best(eq_live)}")
    total = [a + b for a, b in zip(live, eq_live, strict=True)]
    print(f"  together: {_best(total)}")

    x = _poses(args.poses)
    eqs = _equilibria(design, x)
    rates, eq_rates, cpu_rates = [], [], []
    for _ in range(args.repeats):
        t, c = time.perf_counter(), time.process_time()
        muscles(design, x, equilibria=eqs)
        rates.append(len(x) / (time.perf_counter() - t))
        cpu_rates.append(len(x) / (time.process_time() - c))
        t = time.perf_counter()
        _equilibria(design, x)
        eq_rates.append(len(x) / (time.perf_counter() - t))
    print(f"batched, {len(x)} poses of Mov 1 and Mov 3 (poses/s; target >= 1000):")
    print(f"  muscles, three cases, given the equilibria: best {max(rates):.0f}, "
          f"median {statistics.median(rates):.0f} "
          f"(per CPU second: best {max(cpu_rates):.0f})")  # fmt: skip
    print(f"  the device's two equilibria: best {max(eq_rates):.0f}, "
          f"median {statistics.median(eq_rates):.0f}")  # fmt: skip

    print("engine cross-check (MuJoCo's inverse dynamics and an independent minimiser):")
    check = _poses(10)[[0, 2, 4, 6, 9]]
    for line in cross_check(Design(payload_kg=1.0), check):
        print(line)


if __name__ == "__main__":
    main()
