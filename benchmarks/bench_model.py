"""Benchmark of the analytical model core. A script, not a timed test.

Prints, in one run, with the machine (CPU, cores, load) first:
1. poses/s of the torques (holding + springs) on one million random poses, float64, by the
   compiled kernel (numba, what ``evaluate`` uses when installed) and by the numpy path
   (``app.model.torques.torques_numpy``), and of ``evaluate`` itself;
2. poses/s of a per-pose loop of an independent reference, measured on a subset and
   extrapolated: Pinocchio's computeGeneralizedGravity on the exoskeleton URDF when there is one
   (``app.export.urdf.write_urdf_folder`` or the committed ``urdf/exoskeleton_mannequin.urdf``),
   else the
   virtual-work routine (complex-step derivative of ``statics.potential_energy``, one pose per
   call); the line says which, and how well it agrees with ``evaluate``;
3. the ratios of both paths to it;
4. (issues 10, 21) ``evaluate`` with ``.holding`` and ``.balanced`` read on the design with every
   mass (examples/realistic.json + a 1.5 kg payload) beside the paper's design (alternating
   repetitions, fresh poses each) and beside the per-pose Pinocchio computeGeneralizedGravity loop
   on that design (``--only-masses`` runs this part alone); then the inverse dynamics as
   ``evaluate(design, dq, velocity, acceleration).inertial`` runs it
   (``app.model.rnea``; benchmarks/bench_dynamics.py sets it beside Pinocchio), in poses/s next
   to the statics';
5. the time of one full design evaluation: stiffness synthesis + the three Table 3 movements at
   1000 samples each (maxima of |holding| and |balanced| per joint), median of many repeats,
   each on a freshly built design so that nothing is reused between repeats;
5. the same for candidates evaluated in batches of 1000 (``app.model.params.params_batch`` +
   ``app.model.kernel.peaks``: synthesis, Mov 1-3 x 1000 samples, per-movement maxima), compiled and
   numpy.

Targets (issue 12): >= 25 M poses/s, >= 30x the per-pose Pinocchio loop, <= 0.1 ms a
candidate in batches of 1000; (issue 21) ``evaluate`` with ``.holding`` and ``.balanced`` read,
on fresh poses each repetition, >= 25x the per-pose Pinocchio gravity loop. The machine is
shared: the best of several runs is reported (the load average is printed so that a slow
figure can be read in context).

Run: .venv/bin/python benchmarks/bench_model.py [--poses 1000000] [--subset 20000] [--only-masses]
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from app import Design, evaluate  # noqa: E402
from app.model import kernel, springs, statics  # noqa: E402
from app.model import params as model_params  # noqa: E402
from app.model.torques import torques_numpy  # noqa: E402
from app.studies.movements import paper_movements  # noqa: E402
from app.studies.workspace import sample_increments  # noqa: E402

COMMITTED_URDF = ROOT / "urdf" / "exoskeleton_mannequin.urdf"
COMPLEX_STEP = 1e-30


def run_times(fn: Callable[[], object], repeats: int) -> list[float]:
    """Wall-clock seconds of ``repeats`` runs of ``fn``."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return times


# ---- references --------------------------------------------------------------------------------
class Reference:
    """A per-pose routine giving the holding torques (6,) in N*m for absolute angles (6,)."""

    name: str

    def torques(self, theta: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def loop(self, theta: np.ndarray) -> None:
        """The timed per-pose loop over ``theta`` (N, 6)."""
        for q in theta:
            self.torques(q)


class VirtualWork(Reference):
    """tau = dV/dtheta by complex step on the A chain: one (6, 6) complex batch per pose."""

    name = "virtual work (complex step of statics.potential_energy), per pose"

    def __init__(self, design: Design):
        self.design = design
        self.step = 1j * COMPLEX_STEP * np.eye(6)

    def torques(self, theta: np.ndarray) -> np.ndarray:
        v = statics.potential_energy(self.design, theta[None, :] + self.step)
        return v.imag / COMPLEX_STEP


class PinocchioGravity(Reference):
    """computeGeneralizedGravity on a URDF built with mimic joints (the two parallelograms)."""

    def __init__(self, urdf: Path, theta0: np.ndarray, use_increments: bool):
        import pinocchio as pin

        self.pin = pin
        self.model = pin.buildModelFromUrdf(str(urdf), mimic=True)
        self.data = self.model.createData()
        self.offset = theta0 if use_increments else np.zeros(6)
        zero = "dtheta" if use_increments else "theta"
        self.name = f"Pinocchio computeGeneralizedGravity on {urdf.name} (q = {zero}), per pose"

    def torques(self, theta: np.ndarray) -> np.ndarray:
        return self.pin.computeGeneralizedGravity(self.model, self.data, theta - self.offset)

    def loop(self, theta: np.ndarray) -> None:
        # q is prepared outside the loop: only Pinocchio's own call is timed per pose
        qs = list(np.ascontiguousarray(theta - self.offset))
        t_start = time.perf_counter()
        for q in qs:
            self.pin.computeGeneralizedGravity(self.model, self.data, q)
        self.loop_seconds = time.perf_counter() - t_start


def find_urdf(design: Design, out_dir: Path) -> tuple[Path, str] | None:
    """The exoskeleton URDF for ``design`` and where it came from: written by app.export.urdf if it
    can, else the committed one, else None."""
    try:
        from app.export.urdf import write_urdf_folder  # type: ignore[attr-defined]
    except ImportError:
        write_urdf_folder = None
    if write_urdf_folder is not None:
        try:
            path = Path(write_urdf_folder(design, out_dir))
            if path.is_dir():
                path = next(iter(sorted(path.glob("*.urdf"))), None)
            if path is not None and path.is_file():
                return path, "written by app.export.urdf.write_urdf_folder"
        except Exception as exc:  # a reference that fails is reported, not fatal
            print(f"  (app.export.urdf.write_urdf_folder failed: {exc!r})")
    if COMMITTED_URDF.is_file():
        return COMMITTED_URDF, "committed"
    return None


def choose_reference(
    design: Design, theta: np.ndarray, holding: np.ndarray, out_dir: Path, wanted: str
) -> tuple[Reference, float]:
    """Pinocchio if a URDF exists and its joints map onto th0..th5 (checked on a few poses),
    else virtual work (or the one ``wanted``). Returns the reference and its largest
    disagreement with ``evaluate`` over ``theta``, relative to g (m1 + m2) (l1 + l4 + l5)."""
    scale = 9.81 * (design.m1 + design.m2) * (design.l1 + design.l4 + design.l5) * 1e-3

    def disagreement(ref: Reference) -> float:
        worst = max(np.max(np.abs(ref.torques(q) - h)) for q, h in zip(theta, holding, strict=True))
        return float(worst) / scale

    found = find_urdf(design, out_dir) if wanted != "virtual-work" else None
    if found is not None:
        urdf, source = found
        try:
            theta0 = np.radians(design.theta0_deg)
            for use_increments in (False, True):
                ref = PinocchioGravity(urdf, theta0, use_increments)
                ref.name += f" ({source})"
                if ref.model.nv != 6:
                    print(f"  ({urdf.name}: nv = {ref.model.nv}, not 6: mimic joints not found)")
                    break
                err = disagreement(ref)
                if err <= 1e-9:
                    return ref, err
            print(f"  ({urdf.name}: its joints do not reproduce evaluate; using virtual work)")
        except Exception as exc:
            print(f"  (Pinocchio could not use {urdf}: {exc!r}; using virtual work)")
    elif wanted != "virtual-work":
        print("  (no exoskeleton URDF yet: the reference is the virtual-work routine)")
    ref = VirtualWork(design)
    return ref, disagreement(ref)


# ---- the full design evaluation ----------------------------------------------------------------
def full_design_evaluation(design: Design, movements_rad: list[np.ndarray]) -> dict[str, object]:
    """What one optimisation candidate costs: stiffness synthesis (Eqs. 42-44) and, per Table 3
    movement, the maxima of |holding| and |balanced| per joint, N*m."""
    out: dict[str, object] = {"stiffness_n_per_mm": springs.stiffness_n_per_mm(design)}
    for i, dtheta in enumerate(movements_rad, start=1):
        ev = evaluate(design, dtheta)
        out[f"mov{i}"] = (np.abs(ev.holding).max(axis=0), np.abs(ev.balanced).max(axis=0))
    return out


def machine() -> str:
    """CPU model, cores usable by this process, load average."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg()) if hasattr(os, "getloadavg") else "?"
    return f"{cpu}; {usable} cores usable (of {os.cpu_count()}); load average {load}"


def batch_candidates(design: Design, n: int, seed: int = 5) -> dict[str, np.ndarray]:
    """``n`` candidates around ``design``: the R4 and R5 springs' b, c, d0 drawn at random."""
    rng = np.random.default_rng(seed)
    values = {k: np.full(n, v) for k, v in model_params.design_values(design).items()}
    for j in ("4", "5"):
        values["b" + j] = rng.uniform(60.0, 200.0, n)
        values["c" + j] = rng.uniform(10.0, 60.0, n)
        values["d0" + j] = rng.uniform(0.0, 0.9, n) * np.hypot(values["b" + j], values["c" + j])
    return values


def batch_evaluation(design: Design, values, movements_rad, force_numpy: bool):
    """Synthesis + per-movement maxima of every candidate (one batch)."""
    P = model_params.params_batch(values)
    dtheta = np.vstack(movements_rad)
    bounds = kernel.segment_bounds([len(m) for m in movements_rad])
    return kernel.peaks(P, np.radians(design.theta0_deg), dtheta, bounds, force_numpy=force_numpy)


def realistic_design() -> Design:
    """examples/realistic.json (links and motors with mass) carrying a 1.5 kg payload."""
    return Design.load(ROOT / "examples" / "realistic.json").replace(payload_kg=1.5)


def read_evaluate(design: Design, dtheta: np.ndarray) -> float:
    """Seconds of ``evaluate`` with ``.holding`` and ``.balanced`` read (what a user waits for)."""
    t0 = time.perf_counter()
    ev = evaluate(design, dtheta)
    _ = ev.holding, ev.balanced
    return time.perf_counter() - t0


def pinocchio_gravity_loop(design: Design, dtheta: np.ndarray) -> tuple[float, float]:
    """Per-pose Pinocchio computeGeneralizedGravity on the design's URDF (app.export.dynamics):
    seconds of the loop (q prepared outside it), and its largest disagreement with evaluate's
    holding torque relative to the largest |holding|."""
    import pinocchio as pin

    from app.export import dynamics

    rb = dynamics.rigid_body_model(design, gravity=True)
    model, data = rb.model, rb.model.createData()
    q = np.zeros((dtheta.shape[0], 6))
    q[:, rb.iq] = dtheta
    qs = list(q)
    out = np.empty((len(qs), model.nv))
    t0 = time.perf_counter()
    for k, qk in enumerate(qs):
        out[k] = pin.computeGeneralizedGravity(model, data, qk)
    seconds = time.perf_counter() - t0
    holding = evaluate(design, dtheta).holding
    err = float(np.abs(out[:, rb.iv] - holding).max() / np.abs(holding).max())
    return seconds, err


def masses_beside_paper(args) -> float:
    """Issue 21: evaluate (.holding + .balanced read) on the realistic design with a payload,
    beside the paper's design (the repetitions alternate, so that the machine's load falls on
    both alike) and beside the per-pose Pinocchio gravity loop on the realistic design, fresh
    poses each repetition. Prints the lines, returns the realistic design's best poses/s."""
    paper, loaded = Design.paper(), realistic_design()
    print(f"-- device masses and payload (issue 21), machine: {machine()}")
    for d in (paper, loaded):
        read_evaluate(d, sample_increments(d, 60_000, all_joints=True, seed=1))  # warm-up
    times: dict[str, list[float]] = {"paper": [], "realistic": []}
    for r in range(args.repeats):
        for name, d in (("paper", paper), ("realistic", loaded)):
            fresh = sample_increments(d, args.poses, all_joints=True, seed=7000 + r)
            times[name].append(read_evaluate(d, fresh))
            del fresh
    rates = {k: args.poses / min(v) for k, v in times.items()}
    for name, label in (("paper", "paper's design"), ("realistic", "realistic.json + 1.5 kg")):
        med = args.poses / statistics.median(times[name])
        print(
            f"evaluate, .holding + .balanced read, {label:<24} fresh poses: best "
            f"{min(times[name]) * 1e3:7.1f} ms -> {rates[name] / 1e6:6.2f} M poses/s "
            f"(median {med / 1e6:.2f})"
        )
    print(f"  realistic / paper: {rates['realistic'] / rates['paper']:.2f} of the paper's rate")
    subset = min(args.subset, args.poses)
    sub = sample_increments(loaded, subset, all_joints=True, seed=6999)
    t_pin, err = pinocchio_gravity_loop(loaded, sub)
    rate_pin = subset / t_pin
    print(
        f"Pinocchio computeGeneralizedGravity per pose, realistic.json + 1.5 kg: {subset:,} poses "
        f"in {t_pin * 1e3:.1f} ms -> {rate_pin / 1e6:.4f} M poses/s (agrees with evaluate to "
        f"{err:.1e} of max |holding|)"
    )
    ratio = rates["realistic"] / rate_pin
    print(f"ratio evaluate (realistic) / Pinocchio gravity loop: {ratio:,.0f}x")
    return rates["realistic"]


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=1_000_000, help="poses for evaluate")
    parser.add_argument("--subset", type=int, default=20_000, help="poses for the per-pose loop")
    parser.add_argument("--repeats", type=int, default=15, help="timed runs of each path (best)")
    parser.add_argument("--design-repeats", type=int, default=300, help="full evaluations timed")
    parser.add_argument("--dynamics-poses", type=int, default=50_000, help="poses for RNEA")
    parser.add_argument("--batch", type=int, default=1000, help="candidates per batch")
    parser.add_argument(
        "--reference",
        choices=("auto", "virtual-work"),
        default="auto",
        help="auto: Pinocchio on the URDF when there is one, else virtual work",
    )
    parser.add_argument(
        "--only-masses",
        action="store_true",
        help="only the device-masses section (realistic design beside the paper's and Pinocchio)",
    )
    args = parser.parse_args(argv)
    if args.only_masses:
        masses_beside_paper(args)
        return

    design = Design.paper()
    rng_seed = 2021
    dtheta = sample_increments(design, args.poses, all_joints=True, seed=rng_seed)
    theta0 = np.radians(design.theta0_deg)
    theta = theta0 + dtheta
    print(f"machine: {machine()}")
    print(
        f"numpy {np.__version__}, float64, {args.poses:,} random poses over Table 2; "
        f"kernel: {kernel.backend()}"
    )

    # 1. the two paths, the whole batch at once, and evaluate itself (the compiled path)
    rates = {}
    paths = [("numpy route (torques_numpy)", torques_numpy)]
    if kernel.fast_available():
        paths.insert(0, ("compiled route (kernel.torques)", kernel.torques))
    for label, fn in paths:
        fn(design, dtheta[:60_000], theta0)  # warm-up: threads, caches, compiled code
        times = run_times(lambda fn=fn: fn(design, dtheta, theta0), args.repeats)
        rates[label] = args.poses / min(times)  # the run least disturbed by the machine
        print(
            f"{label:<34} holding + springs: best {min(times) * 1e3:7.1f} ms -> "
            f"{rates[label] / 1e6:6.2f} M poses/s "
            f"(median {args.poses / statistics.median(times) / 1e6:.2f})"
        )
    if kernel.fast_available():
        hold, spring, bal = (
            np.empty((args.poses, 6)),
            np.empty((args.poses, 3)),
            np.empty((args.poses, 6)),
        )
        times = run_times(
            lambda: kernel.torques_into(design, dtheta, theta0, hold, spring, bal), args.repeats
        )
        print(
            f"{'  the same into reused arrays':<34} holding + springs: best "
            f"{min(times) * 1e3:7.1f} ms -> {args.poses / min(times) / 1e6:6.2f} M poses/s "
            "(no fresh pages to fault in)"
        )
        # one thread's CPU time: what a core does, whatever else the machine is running
        from app.model import _kernel_jit

        p = model_params.params(design)
        cpu = []
        for _ in range(args.repeats):
            t0 = time.thread_time()
            _kernel_jit.torques_serial(p, theta0, dtheta, hold, spring, bal)
            cpu.append(time.thread_time() - t0)
        print(
            f"{'  one thread, CPU time':<34} holding + springs: best "
            f"{min(cpu) * 1e3:7.1f} ms -> {args.poses / min(cpu) / 1e6:6.2f} M poses/s a core"
        )
    # what a user reads: .holding and .balanced, on fresh input each repetition (issue 21)
    times = []
    for r in range(args.repeats):
        fresh = sample_increments(design, args.poses, all_joints=True, seed=rng_seed + 1 + r)
        t0 = time.perf_counter()
        ev = evaluate(design, fresh)
        _ = ev.holding, ev.balanced
        times.append(time.perf_counter() - t0)
        del ev, fresh
    rate_eval = args.poses / min(times)
    print(
        f"{'evaluate, .holding + .balanced read':<34} fresh poses: best {min(times) * 1e3:7.1f} "
        f"ms -> {rate_eval / 1e6:6.2f} M poses/s (median "
        f"{args.poses / statistics.median(times) / 1e6:.2f})"
    )

    # 2. per-pose reference on a subset
    subset = min(args.subset, args.poses)
    ev_subset = evaluate(design, dtheta[:subset])
    with tempfile.TemporaryDirectory() as tmp:
        ref, rel_err = choose_reference(
            design, theta[:200], ev_subset.holding[:200], Path(tmp), args.reference
        )
        poses = theta[:subset]
        t_ref = min(run_times(lambda: ref.loop(poses), 1))
        t_ref = getattr(ref, "loop_seconds", t_ref)
    rate_ref = subset / t_ref
    print(f"reference: {ref.name}")
    print(f"  agrees with evaluate to {rel_err:.1e} of g(m1+m2)(l1+l4+l5)")
    print(
        f"  {subset:,} poses in {t_ref * 1e3:.1f} ms -> {rate_ref / 1e6:7.4f} M poses/s "
        f"(1 M poses extrapolated: {1e6 / rate_ref:.2f} s)"
    )
    rates["evaluate, .holding + .balanced read"] = rate_eval
    for label, rate in rates.items():
        print(f"ratio {label} / reference: {rate / rate_ref:,.0f}x")

    # 3. the whole load: statics with every mass, and inverse dynamics (issue 10)
    loaded = realistic_design()
    rate_loaded = masses_beside_paper(args)
    t_loaded = args.poses / rate_loaded
    n_dyn = min(args.dynamics_poses, args.poses)
    rng = np.random.default_rng(rng_seed)
    vel, acc = rng.normal(0, 2.0, (n_dyn, 6)), rng.normal(0, 10.0, (n_dyn, 6))
    _ = evaluate(loaded, dtheta[:10], vel[:10], acc[:10]).inertial  # reads the chain once
    t_dyn = min(run_times(lambda: evaluate(loaded, dtheta[:n_dyn], vel, acc).inertial, 3))
    rate_dyn = n_dyn / t_dyn
    print(
        f"inverse dynamics (app.model.rnea, evaluate(...).inertial): {n_dyn:,} poses "
        f"in {t_dyn * 1e3:.1f} ms -> {rate_dyn / 1e3:.0f} k poses/s; statics "
        f"{args.poses / t_loaded / rate_dyn:,.0f}x faster"
    )
    t0 = time.perf_counter()
    from app.export import dynamics

    dynamics.rigid_body_model(loaded.replace(payload_kg=1.25))
    print(
        f"  building the Pinocchio model of a new design: {(time.perf_counter() - t0) * 1e3:.1f} ms"
    )

    # 4. one full design evaluation, each repeat on a new design (no reuse of anything)
    movements_rad = [m.dtheta_rad for m in paper_movements(samples=1000).values()]
    t0 = time.perf_counter()
    designs = [design.replace(m1=2.1 + 1e-9 * i) for i in range(args.design_repeats)]
    t_build = (time.perf_counter() - t0) / args.design_repeats
    for d in designs[:5]:
        full_design_evaluation(d, movements_rad)  # warm-up
    times = []
    for d in designs:
        t0 = time.perf_counter()
        full_design_evaluation(d, movements_rad)
        times.append(time.perf_counter() - t0)
    median = statistics.median(times)
    print(
        f"full design evaluation, one Design at a time (synthesis + 3 movements x 1000 samples): "
        f"median {median * 1e3:.3f} ms over {len(times)} designs (min {min(times) * 1e3:.3f} ms); "
        f"building and validating a Design: {t_build * 1e3:.3f} ms"
    )

    # 4. candidates in batches (no Design objects: key arrays -> parameters -> peaks)
    batch_ms = {}
    values = batch_candidates(design, args.batch)
    for label, force_numpy in (("compiled", False), ("numpy", True)):
        if label == "compiled" and not kernel.fast_available():
            continue
        batch_evaluation(design, values, movements_rad, force_numpy)  # warm-up
        reps = args.repeats if label == "compiled" else 2
        times = run_times(
            lambda f=force_numpy: batch_evaluation(design, values, movements_rad, f), reps
        )
        batch_ms[label] = min(times) / args.batch * 1e3
        print(
            f"full candidate in batches of {args.batch} ({label}): {batch_ms[label]:.4f} ms a "
            f"candidate, {args.batch * 3000 / min(times) / 1e6:.0f} M candidate-poses/s"
        )

    # evaluate and model.torques run the same compiled code: the better of the two runs counts
    best = max(v for k, v in rates.items() if "numpy" not in k)
    ok = (
        best >= 25e6,
        best >= 30 * rate_ref,
        min(batch_ms.values()) <= 0.1,
    )
    print(
        "targets: >= 25 M poses/s {}, >= 30x Pinocchio {}, <= 0.1 ms a candidate {}".format(
            *("met" if x else "MISSED" for x in ok)
        )
    )


if __name__ == "__main__":
    main()
