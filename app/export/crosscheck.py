"""Cross-check of exported files against the design: ExoProto's model against the engines.

    crosscheck(design)                                   # fresh exports in a temporary folder
    crosscheck(design, mjcf="m/exoskeleton.xml", osim="o/exoskeleton.osim",
               urdf="u/exoskeleton_mannequin.urdf", dynamics=True)     # the files you have

For each engine the file (given, or freshly exported) is read by the engine itself and checked:

- statics: at a set of poses (Mov 1-3 and uniform random poses within Table 2) the balanced
  torque (holding - spring, N*m) against ``evaluate``:
  ``pinocchio`` generalized gravity of the URDF with mimic joints, minus the design's springs
  (k, d0, anchor c, attachment b) placed on the URDF's own link frames, so a wrong link length
  shows in the springs too; ``mujoco`` mj_inverse at qvel = qacc = 0 (contact off: the model
  knows none; the poses where the arm is in contact are counted), projected through the loops,
  G^T qfrc_inverse; ``opensim`` InverseDynamicsSolver at udot = 0, projected the same way;
- the loop ties: the distance between each auxiliary link's far end and the coupler's pivot
  (the design's points on the file's bodies) on the closed loop, at every pose;
- the file's parameters against the design (``filecheck``): masses, centres of mass,
  inertias, joint ranges, motor limits, spring stiffness, free length and end points, and the
  export's own numerical aids (armature, the link bodies);
- with ``dynamics``: at random states (pose, speed <= 1.5 rad/s, acceleration <= 6 rad/s^2)
  the engine's inverse dynamics, projected, against ``evaluate(design, q, v, a).required``,
  with the export's forward-simulation aids taken out (armature, link bodies' inertia); the
  difference as exported is reported beside it.

The verdict (``within_tolerance``) fails on a torque difference above TOLERANCE_NMM, a loop
residual above LOOP_TOL_M or any finding. An engine whose package is missing is ``skipped``,
never passed.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from app.core.units import NMM_PER_NM
from app.design.design import JOINTS, SPRING_JOINTS, Design
from app.export import (
    filecheck,
    project_to_independent,
    q_all,
    write_mjcf_folder,
    write_osim_folder,
)
from app.export.mjcf import LOOPS
from app.model.evaluate import evaluate
from app.studies.movements import paper_movements
from app.studies.workspace import sample_wearable_increments

ENGINES = ("pinocchio", "mujoco", "opensim")
TOLERANCE_NMM = 1e-3
LOOP_TOL_M = 1e-9
SPEED_RAD_S, ACCEL_RAD_S2 = 1.5, 6.0  # bounds of the random states of the dynamics part
FD_STEP_RAD = 1e-3  # 4-point central differences of the spring lengths on the URDF (O(h^4))


def poses(design: Design, n_random: int = 200, per_movement: int = 21, seed: int = 0) -> np.ndarray:
    """(3 per_movement + n_random, 6) increments in rad: Mov 1-3 sampled evenly, then uniform
    random poses within the design's permitted increments that a wearer can take."""
    movs = [m.dtheta_rad for m in paper_movements(samples=per_movement).values()]
    rand = (
        sample_wearable_increments(design, n_random, all_joints=True, seed=seed)
        if n_random
        else np.empty((0, 6))
    )
    return np.concatenate([*movs, rand])


def random_states(design: Design, n: int, seed: int) -> tuple[np.ndarray, ...]:
    """(q, v, a), each (n, 6): poses within the ranges, speeds and accelerations uniform."""
    rng = np.random.default_rng(seed + 1)
    lo, hi = np.radians(design.dtheta_min_deg), np.radians(design.dtheta_max_deg)
    q = lo + rng.random((n, 6)) * (hi - lo)
    return (
        q,
        rng.uniform(-SPEED_RAD_S, SPEED_RAD_S, (n, 6)),
        rng.uniform(-ACCEL_RAD_S2, ACCEL_RAD_S2, (n, 6)),
    )


@dataclass
class EngineResult:
    """One engine's answer: status 'ok', 'skipped' (package missing) or 'error'."""

    engine: str
    status: str
    detail: str = ""
    file: str = ""
    balanced_nm: np.ndarray | None = None  # (N, 6)
    loop_residual_m: float | None = None
    findings: list[str] = field(default_factory=list)
    max_diff_nmm: dict[str, float] = field(default_factory=dict)
    dynamics: dict[str, Any] | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    def verdict(self) -> bool:
        ok = max(self.max_diff_nmm.values()) <= TOLERANCE_NMM and not self.findings
        ok = ok and (self.loop_residual_m is None or self.loop_residual_m <= LOOP_TOL_M)
        return bool(ok and (self.dynamics is None or self.dynamics.get("within_tolerance", True)))

    def as_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"engine": self.engine, "status": self.status}
        if self.detail:
            out["detail"] = self.detail
        if self.file:
            out["file"] = self.file
        if self.status == "ok":
            out["max_diff_nmm"] = self.max_diff_nmm
            out["worst_nmm"] = max(self.max_diff_nmm.values())
            out["loop_residual_m"] = self.loop_residual_m
            out["findings"] = self.findings
            if self.dynamics is not None:
                out["dynamics"] = self.dynamics
            out.update(self.extra)
            out["within_tolerance"] = self.verdict()
        return out


def _dynamics_report(diff_nm: np.ndarray, exported_nm: np.ndarray | None, ev) -> dict[str, Any]:
    worst = np.abs(diff_nm).max(axis=0) * NMM_PER_NM
    out: dict[str, Any] = {
        "n": int(len(diff_nm)),
        "max_diff_nmm": {j: float(v) for j, v in zip(JOINTS, worst, strict=True)},
        "max_abs_inertial_nmm": float(np.abs(ev.inertial).max() * NMM_PER_NM),
        "within_tolerance": bool(worst.max() <= TOLERANCE_NMM),
    }
    if exported_nm is not None:
        out["as_exported_max_diff_nmm"] = float(np.abs(exported_nm).max() * NMM_PER_NM)
    return out


# ---- Pinocchio (URDF) -------------------------------------------------------------------------
def _pinocchio(design, dq, ev, path: Path, want, dyn) -> EngineResult:
    import pinocchio as pin

    from app.export.urdf import ACTUATED_JOINTS

    model = pin.buildModelFromUrdf(str(path), mimic=True)
    data = model.createData()
    iq = [model.idx_qs[model.getJointId(n)] for n in ACTUATED_JOINTS]
    iv = [model.idx_vs[model.getJointId(n)] for n in ACTUATED_JOINTS]
    sites = want.sites
    frame = {b: model.getFrameId(b) for b, _ in sites.values()}
    k = np.array([want.springs[j][0] for j in SPRING_JOINTS])
    d0 = np.array([want.springs[j][1] for j in SPRING_JOINTS])

    def points(q6: np.ndarray) -> dict[str, np.ndarray]:
        q = np.zeros(model.nq)
        q[iq] = q6
        pin.framesForwardKinematics(model, data, q)
        return {n: data.oMf[frame[b]].act(np.asarray(p, float)) for n, (b, p) in sites.items()}

    def lengths(q6: np.ndarray) -> np.ndarray:
        p = points(q6)
        return np.array(
            [np.linalg.norm(p[f"{j}_anchor"] - p[f"{j}_attach"]) for j in SPRING_JOINTS]
        )

    out = np.empty_like(dq)
    resid = 0.0
    q = np.zeros(model.nq)
    for n in range(len(dq)):
        q[iq] = dq[n]
        holding = pin.computeGeneralizedGravity(model, data, q)[iv]
        p = points(dq[n])
        resid = max(
            resid,
            *(float(np.linalg.norm(p[f"{j}_loop_aux"] - p[f"{j}_loop_coupler"])) for j in LOOPS),
        )
        force = k * (lengths(dq[n]) - d0)  # N, tension of each spring
        grad = np.empty((3, 6))
        for i in range(6):
            e = np.zeros(6)
            e[i] = FD_STEP_RAD
            grad[:, i] = (
                lengths(dq[n] - 2 * e)
                - 8 * lengths(dq[n] - e)
                + 8 * lengths(dq[n] + e)
                - lengths(dq[n] + 2 * e)
            ) / (12 * FD_STEP_RAD)
        out[n] = holding + force @ grad  # holding - spring, spring = -k (d - d0) dd/dq
    res = EngineResult(
        "pinocchio",
        "ok",
        f"pinocchio {pin.__version__}: URDF with mimic joints (nq = {model.nq}); the design's"
        " springs on the URDF's link frames",
        str(path),
        out,
        resid,
        filecheck.check_urdf(path, want),
        extra={
            "springs_from": "exoproto's spring parameters on the file's geometry (URDF has none)"
        },
    )
    if dyn is not None:
        qd, vd, ad, evd = dyn
        tau = np.empty_like(qd)
        for n in range(len(qd)):
            qq, vv, aa = np.zeros(model.nq), np.zeros(model.nv), np.zeros(model.nv)
            qq[iq], vv[iv], aa[iv] = qd[n], vd[n], ad[n]
            tau[n] = pin.rnea(model, data, qq, vv, aa)[iv]
        res.dynamics = _dynamics_report(tau - (evd.holding + evd.inertial), None, evd)
    return res


# ---- MuJoCo -----------------------------------------------------------------------------------
def _mujoco(design, dq, ev, path: Path, want, dyn) -> EngineResult:
    import mujoco

    m = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(m)
    names = [m.joint(i).name for i in range(m.njnt)]
    if any(m.jnt_qposadr[i] != i or m.jnt_dofadr[i] != i for i in range(m.njnt)):
        raise RuntimeError("MJCF joints are not one hinge per qpos / dof in order")
    in_contact = 0
    for q in q_all(names, dq):
        d.qpos[:] = q
        mujoco.mj_forward(m, d)
        in_contact += int(d.ncon > 0)
    m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT  # the model knows no contact
    tau = np.empty((len(dq), m.nv))
    resid = 0.0
    for n, q in enumerate(q_all(names, dq)):
        d.qpos[:], d.qvel[:], d.qacc[:] = q, 0.0, 0.0
        mujoco.mj_inverse(m, d)
        tau[n] = d.qfrc_inverse
        eq = d.efc_type[: d.nefc] == mujoco.mjtConstraint.mjCNSTR_EQUALITY
        gaps = [
            np.linalg.norm(d.site(f"{j}_loop_aux").xpos - d.site(f"{j}_loop_coupler").xpos)
            for j in LOOPS
        ]
        resid = max(
            resid, float(np.abs(d.efc_pos[: d.nefc][eq]).max(initial=0.0)), *map(float, gaps)
        )
    res = EngineResult(
        "mujoco",
        "ok",
        f"mujoco {mujoco.__version__}: mj_inverse, G^T qfrc_inverse",
        str(path),
        project_to_independent(names, tau),
        resid,
        filecheck.check_mjcf(m, want),
        extra={"poses_in_contact": in_contact},
    )
    if dyn is not None:
        qd, vd, ad, evd = dyn

        def inverse() -> np.ndarray:
            out = np.empty((len(qd), m.nv))
            for n, (q, v, a) in enumerate(
                zip(q_all(names, qd), q_all(names, vd), q_all(names, ad), strict=True)
            ):
                d.qpos[:], d.qvel[:], d.qacc[:] = q, v, a
                mujoco.mj_inverse(m, d)
                out[n] = d.qfrc_inverse
            return project_to_independent(names, out)

        exported = inverse() - evd.required
        aids = m.body_gravcomp == 1.0
        m.dof_armature[:] = 0.0
        m.body_mass[aids] = 1e-9  # not 0: MuJoCo warns of a singular mass matrix
        m.body_inertia[aids] = 1e-13
        res.dynamics = _dynamics_report(inverse() - evd.required, exported, evd)
    return res


# ---- OpenSim ----------------------------------------------------------------------------------
def _opensim(design, dq, ev, path: Path, want, dyn) -> EngineResult:
    import opensim

    from app.export import osim as osim_export
    from app.export.osim import LINK_KG

    opensim.Logger.setLevelString("warn")  # its "[info] Loaded model" goes to stdout
    opensim.Logger.removeFileSink()  # and everything to ./opensim.log

    def load(without_aids: bool):
        model = opensim.Model(str(path))
        if without_aids:
            bodies = model.getBodySet()
            for i in range(bodies.getSize()):
                if bodies.get(i).getMass() == LINK_KG:
                    bodies.get(i).setInertia(opensim.Inertia(0.0, 0.0, 0.0))
        state = model.initSystem()
        cs = model.getCoordinateSet()
        # the solver answers in mobility order, the order of the coordinates' bodies
        coords = sorted(
            (cs.get(i) for i in range(cs.getSize())), key=lambda c: int(c.getBodyIndex())
        )
        return model, state, coords, opensim.InverseDynamicsSolver(model)

    def solve(loaded, q6, v6=None, a6=None) -> tuple[np.ndarray, float]:
        model, state, coords, solver = loaded
        names = [c.getName() for c in coords]
        qs = q_all(names, q6)
        vs = q_all(names, v6) if v6 is not None else np.zeros_like(qs)
        acc = q_all(names, a6) if a6 is not None else np.zeros_like(qs)
        tau, resid = np.empty_like(qs), 0.0
        for n in range(len(qs)):
            for c, x, xd in zip(coords, qs[n], vs[n], strict=True):
                c.setValue(state, float(x), False)
                c.setSpeedValue(state, float(xd))
            model.realizeVelocity(state)
            qerr = state.getQErr()
            resid = max(
                resid,
                osim_export.loop_gap_m(model, state, design),
                *(abs(qerr[i]) for i in range(state.getNQErr())),
            )
            udot = opensim.Vector(state.getNU(), 0.0)
            for i, x in enumerate(acc[n]):
                udot.set(i, float(x))
            out = solver.solve(state, udot)
            tau[n] = [out[i] for i in range(out.size())]
        return project_to_independent(names, tau), resid

    loaded = load(False)
    balanced, resid = solve(loaded, dq)
    res = EngineResult(
        "opensim",
        "ok",
        f"opensim {opensim.GetVersion()}: InverseDynamicsSolver, G^T tau",
        str(path),
        balanced,
        resid,
        filecheck.check_osim(path, want),
    )
    if dyn is not None:
        qd, vd, ad, evd = dyn
        exported = solve(loaded, qd, vd, ad)[0] - evd.required
        res.dynamics = _dynamics_report(
            solve(load(True), qd, vd, ad)[0] - evd.required, exported, evd
        )
    return res


_RUNNERS = {"pinocchio": _pinocchio, "mujoco": _mujoco, "opensim": _opensim}


def engine_balanced_nm(design: Design, dq: np.ndarray, engine: str) -> np.ndarray:
    """The balanced torque (holding - spring, N*m, (N, 6)) at increments ``dq`` (N, 6) rad, as
    ``engine`` ('pinocchio', 'mujoco' or 'opensim') computes it on a fresh export of
    ``design``: the statics of :func:`crosscheck` without the comparison (ImportError when the
    engine's package is missing)."""
    from app.export.urdf import write_urdf_folder

    dq = np.asarray(dq, dtype=float)
    writers = {
        "pinocchio": lambda tmp: write_urdf_folder(design, tmp / "urdf"),
        "mujoco": lambda tmp: write_mjcf_folder(design, tmp / "mjcf", meshes=False),
        "opensim": lambda tmp: write_osim_folder(design, tmp / "osim", meshes=False),
    }
    with tempfile.TemporaryDirectory(prefix="exoproto-engine-") as tmp_dir:
        path = writers[engine](Path(tmp_dir))
        res = _RUNNERS[engine](design, dq, None, path, filecheck.expected(design), None)
    assert res.balanced_nm is not None
    return res.balanced_nm


def crosscheck(
    design: Design,
    dq: np.ndarray | None = None,
    engines: tuple[str, ...] = ENGINES,
    *,
    mjcf: str | Path | None = None,
    osim: str | Path | None = None,
    urdf: str | Path | None = None,
    dynamics: bool = False,
    n_dynamics: int = 40,
    seed: int = 0,
) -> dict[str, Any]:
    """Check each engine's file (``urdf`` for Pinocchio, ``mjcf``, ``osim``; default: fresh
    exports of ``design``) at poses ``dq`` (N, 6) rad (default ``poses(design)``); with
    ``dynamics`` also at ``n_dynamics`` random states. Returns a plain dict (N*mm, m)."""
    from app.export.urdf import write_urdf_folder

    dq = poses(design) if dq is None else np.asarray(dq, dtype=float)
    ev = evaluate(design, dq)
    want = filecheck.expected(design)
    given = {"pinocchio": urdf, "mujoco": mjcf, "opensim": osim}
    results = []
    with tempfile.TemporaryDirectory(prefix="exoproto-crosscheck-") as tmp_dir:
        tmp = Path(tmp_dir)
        fresh = {
            "pinocchio": lambda: write_urdf_folder(design, tmp / "urdf"),
            "mujoco": lambda: write_mjcf_folder(design, tmp / "mjcf", meshes=False),
            "opensim": lambda: write_osim_folder(design, tmp / "osim", meshes=False),
        }
        dyn = None
        for name in engines:
            try:
                if dynamics and dyn is None:
                    qd, vd, ad = random_states(design, n_dynamics, seed)
                    dyn = (qd, vd, ad, evaluate(design, qd, vd, ad))
                path_given = given[name]
                path = Path(path_given) if path_given is not None else None
                if path is not None and not path.is_file():
                    raise FileNotFoundError(f"{path} is not a file")
                path = path or fresh[name]()
                res = _RUNNERS[name](design, dq, ev, path, want, dyn if dynamics else None)
                if given[name] is None:
                    res.file = "fresh export"
            except ImportError as exc:
                res = EngineResult(name, "skipped", f"not installed ({exc.name or exc})")
            except Exception as exc:  # an engine that fails to load the file is a finding
                res = EngineResult(name, "error", f"{type(exc).__name__}: {exc}")
            if res.status == "ok":
                diff = np.abs(res.balanced_nm - ev.balanced).max(axis=0) * NMM_PER_NM
                res.max_diff_nmm = {j: float(v) for j, v in zip(JOINTS, diff, strict=True)}
            results.append(res)
    return {
        "units": {"torque": "N*mm", "residual": "m"},
        "quantity": "balanced torque (holding - spring): what the motors still supply",
        "reference": "exoproto (evaluate)",
        "tolerance_nmm": TOLERANCE_NMM,
        "loop_tolerance_m": LOOP_TOL_M,
        "poses": {"movements": "Mov 1-3, 21 samples each", "n": int(len(dq))},
        "max_abs_balanced_nmm": float(np.abs(ev.balanced).max() * NMM_PER_NM),
        "engines": [r.as_dict() for r in results],
    }


def format_crosscheck(rep: dict[str, Any]) -> str:
    lines = [
        f"Balanced torques at {rep['poses']['n']} poses (Mov 1-3 + random within Table 2): "
        f"largest |engine - ExoProto| per joint, N*mm (tolerance {rep['tolerance_nmm']:g}; loops "
        f"{rep['loop_tolerance_m']:g} m)",
        f"  {'engine':<10}" + "".join(f"{j:>10}" for j in JOINTS) + "   loop residual  verdict",
    ]
    notes = []
    for e in rep["engines"]:
        if e["status"] != "ok":
            lines.append(f"  {e['engine']:<10} {e['status'].upper()}: {e.get('detail', '')}")
            continue
        row = "".join(f"{v:10.1e}" for v in e["max_diff_nmm"].values())
        resid = f"{e['loop_residual_m']:.1e} m"
        verdict = "agrees" if e["within_tolerance"] else "DISAGREES"
        lines.append(f"  {e['engine']:<10}{row}   {resid:>13}  {verdict}")
        notes += [f"  {e['engine']}: {f}" for f in e["findings"]]
        if "dynamics" in e:
            dy = e["dynamics"]
            line = f"  {e['engine']}: dynamics at {dy['n']} random states, largest difference "
            line += f"{max(dy['max_diff_nmm'].values()):.1e} N*mm (aids out"
            if "as_exported_max_diff_nmm" in dy:
                line += f"; as exported {dy['as_exported_max_diff_nmm']:.2g}"
            notes.append(line + f"; inertial torques up to {dy['max_abs_inertial_nmm']:.0f})")
        if e.get("poses_in_contact"):
            notes.append(
                f"  {e['engine']}: {e['poses_in_contact']} poses put the arm in contact (off here)"
            )
        if "springs_from" in e:
            notes.append(f"  ({e['engine']}: springs are {e['springs_from']})")
    return "\n".join(lines + notes)
