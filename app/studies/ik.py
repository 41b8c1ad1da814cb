"""Inverse kinematics of the wrist point Q (Eq. 18): the six increments that put Q at a target.

    from app.studies.ik import reach
    sol = reach(design, target_m)          # (3,) or (N, 3) metres, base frame (CS0)
    sol.dtheta   # (N, 6) increments, rad, within Table 2's limits and the wearer's range
    sol.reached  # (N,) True where Q is within 1 mm of the target at a wearable pose
    sol.error_m  # (N,) distance from the reached Q to the target, m
    sol.reason   # (N,) why a target is not reached ('' where it is)

Damped least squares on the analytic Jacobian of Q (``jacobian``), with the increments kept
within Table 2's limits (a joint at a limit that the step would push further out is taken out
of that step), a weighted norm that makes the shoulder girdle (R0, R1) move less than the arm,
and a small posture term in the task's null space that pulls toward the start pose, so the arm
does not jump between the many postures that reach one point (six joints for three
coordinates). The start is ``start_rad`` (the current pose in the app), else the initial pose.
A target out of reach ends at the closest point found; when the first descent misses,
a few fixed restarts are tried and the closest result is kept.

The solutions are poses a wearer can take (app.wearer.anatomy.within_rom: elbow flexion and
humeral elevation within the normal active range), kept by projection: the start is moved into
the range (the elbow flexion th4 - th5 onto its band, R4 and R5 turned equally and oppositely;
a start whose humeral elevation is outside takes the initial pose or the first wearable
restart), each step's elbow flexion is projected onto the band (a linear constraint: at an edge
of the band, pushed out, the step is taken along the band, as a joint at its limit sits a step
out), and a step that would lift the humerus past its limit is halved until
it does not. A target reachable only with an impossible elbow or shoulder is reported as not
reached, with the reason (found by a descent within Table 2 alone); ``wearable=False`` solves
within Table 2 alone (a bench test without a wearer).

numpy only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.core.errors import InputError
from app.core.units import MM
from app.design.design import Design
from app.design.kinematics import end_effector, theta_rad
from app.wearer.anatomy import RangeOfMotion, angles, rom_table, rom_violations, within_rom

TOLERANCE_M = 1e-3  # "reached": within 1 mm
_STOP_M = 2e-5  # the descent stops once every Q is this close (20 um)
_STALL_M = 1e-5  # ... or once iterations bring Q less than this much closer (10 um)
_DAMPING_M = 0.01  # lambda of the damped least squares, m
_MAX_STEP_RAD = 0.35  # largest change of one joint per iteration
_POSTURE_GAIN = 0.05  # null-space pull toward the start pose, per iteration
# Cost of moving each joint (weighted norm): the shoulder girdle moves the whole device.
_WEIGHTS = np.array([3.0, 3.0, 1.0, 1.0, 1.0, 1.0])
# The elbow's band is met this far inside its limits, so that the app's 0.01 deg rounding of
# the two joints (0.02 deg of flexion at most) keeps a solution inside.
_ELBOW_MARGIN_RAD = np.radians(0.02)
_HALVINGS = 8  # a step that lifts the humerus past its limit is halved up to this many times
# The projector onto the steps that keep the elbow flexion dq4 - dq5: I - n n^T with
# n = (e4 - e5) / sqrt 2 (it commutes with the weights, equal at R4 and R5).
_ALONG_BAND = np.eye(6) - 0.5 * np.outer([0, 0, 0, 0, 1, -1], [0, 0, 0, 0, 1, -1])
# Fixed restarts (fractions of each joint's range from its lower limit), deterministic.
_RESTARTS = np.array(
    [
        [0.5, 0.5, 0.5, 0.5, 0.5, 0.5],
        [0.5, 0.5, 0.8, 0.5, 0.2, 0.5],
        [0.5, 0.5, 0.2, 0.5, 0.8, 0.5],
        [0.5, 0.5, 0.5, 0.8, 0.5, 0.9],
        [0.5, 0.5, 0.5, 0.2, 0.5, 0.1],
        [0.5, 0.5, 0.9, 0.8, 0.9, 0.8],
    ]
)


@dataclass(frozen=True)
class Reach:
    """Result of ``reach`` for N targets. dtheta: (N, 6) rad; Q: (N, 3) m reached; reached:
    (N,) within 1 mm at a wearable pose; error_m: (N,) distance |Q - target|, m; iterations:
    of the descent; reason: (N,) '' where reached, else why not (out of the device's reach,
    or reachable only outside the wearer's range of motion); within_rom: (N,) the solution is
    a pose a wearer can take (all True unless ``wearable=False`` or no wearable start exists)."""

    dtheta: np.ndarray
    Q: np.ndarray
    reached: np.ndarray
    error_m: np.ndarray
    iterations: int
    reason: tuple[str, ...] = ()
    within_rom: np.ndarray | None = None


@dataclass(frozen=True)
class _Rom:
    """The wearer's range as the descent uses it: the elbow band in increments' terms
    (dq4 - dq5 within [lo, hi], rad) and the table for the humeral elevation."""

    design: Design
    table: RangeOfMotion
    lo: float
    hi: float

    @classmethod
    def of(cls, design: Design, rom: str | RangeOfMotion | None) -> _Rom:
        table = rom_table(rom)
        offset = np.radians(design.theta0_deg[4] - design.theta0_deg[5])  # flexion at dq = 0
        elo, ehi = np.radians(table.elbow_flexion_deg)
        return cls(
            design, table, elo - offset + _ELBOW_MARGIN_RAD, ehi - offset - _ELBOW_MARGIN_RAD
        )

    def project(self, dq: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """``dq`` (N, 6) with the elbow flexion moved onto its band: R4 and R5 turned equally
        and oppositely, then whichever of them is not at its Table 2 limit takes the rest."""
        dq = dq.copy()

        def excess() -> np.ndarray:
            e = dq[:, 4] - dq[:, 5]
            return e - np.clip(e, self.lo, self.hi)

        x = excess()
        dq[:, 4] -= x / 2
        dq[:, 5] += x / 2
        dq[:, 4:6] = np.clip(dq[:, 4:6], lo[4:6], hi[4:6])
        dq[:, 5] = np.clip(dq[:, 5] + excess(), lo[5], hi[5])
        dq[:, 4] = np.clip(dq[:, 4] - excess(), lo[4], hi[4])
        return dq

    def pushed_out(self, dq: np.ndarray, grad: np.ndarray) -> np.ndarray:
        """(N,) True where the elbow flexion is at an edge of its band and the descent's plain
        gradient ``grad`` (N, 6) would take it out: the step then keeps the flexion."""
        flex, push = dq[:, 4] - dq[:, 5], grad[:, 4] - grad[:, 5]
        return ((flex >= self.hi - 1e-9) & (push > 0)) | ((flex <= self.lo + 1e-9) & (push < 0))

    def ok(self, dq: np.ndarray) -> np.ndarray:
        return within_rom(self.design, dq, self.table)


def jacobian(design: Design, theta: np.ndarray) -> np.ndarray:
    """dQ/dtheta, (N, 3, 6) in m/rad, from the closed form of ``kinematics.end_effector``.

    Q = Rz(th0) [ (r1, -l1 c1, -l1 s1) + Rx(th2) Rz(th3) w ],
    w = (l4 s4 + l5 s5, -r2, l4 c4 + l5 c5).
    """
    l1, r2, l4, l5 = design.l1 * MM, design.r2 * MM, design.l4 * MM, design.l5 * MM
    theta = np.asarray(theta, dtype=float).reshape(-1, 6)
    s, c = np.sin(theta), np.cos(theta)
    n = theta.shape[0]
    zero = np.zeros(n)
    w = np.stack([l4 * s[:, 4] + l5 * s[:, 5], np.full(n, -r2), l4 * c[:, 4] + l5 * c[:, 5]], -1)

    def rz(i: int, x: np.ndarray) -> np.ndarray:
        return np.stack(
            [c[:, i] * x[:, 0] - s[:, i] * x[:, 1], s[:, i] * x[:, 0] + c[:, i] * x[:, 1], x[:, 2]],
            -1,
        )

    def rx(i: int, x: np.ndarray) -> np.ndarray:
        return np.stack(
            [x[:, 0], c[:, i] * x[:, 1] - s[:, i] * x[:, 2], s[:, i] * x[:, 1] + c[:, i] * x[:, 2]],
            -1,
        )

    v = rz(3, w)
    u = rx(2, v)
    J = np.empty((n, 3, 6))
    p = np.stack([design.r1 * MM + u[:, 0], -l1 * c[:, 1] + u[:, 1], -l1 * s[:, 1] + u[:, 2]], -1)
    J[:, :, 0] = rz(0, np.stack([-p[:, 1], p[:, 0], zero], -1))  # z x p, turned by th0
    J[:, :, 1] = rz(0, np.stack([zero, l1 * s[:, 1], -l1 * c[:, 1]], -1))
    J[:, :, 2] = rz(0, np.stack([zero, -u[:, 2], u[:, 1]], -1))  # x x u
    J[:, :, 3] = rz(0, rx(2, np.stack([-v[:, 1], v[:, 0], zero], -1)))  # z x v
    J[:, :, 4] = rz(0, rx(2, rz(3, np.stack([l4 * c[:, 4], zero, -l4 * s[:, 4]], -1))))
    J[:, :, 5] = rz(0, rx(2, rz(3, np.stack([l5 * c[:, 5], zero, -l5 * s[:, 5]], -1))))
    return J


def _descend(
    design: Design,
    target: np.ndarray,
    start: np.ndarray,
    posture: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    max_iter: int,
    rom: _Rom | None = None,
) -> tuple[np.ndarray, np.ndarray, int]:
    """Damped least squares from ``start``; returns (dtheta (N, 6), error (N, 3), iterations).
    With ``rom`` every iterate that starts wearable stays wearable (module docstring)."""
    theta0 = np.radians(np.asarray(design.theta0_deg))
    dq = np.clip(start, lo, hi)
    if rom is not None:
        dq = rom.project(dq, lo, hi)
    winv = 1.0 / _WEIGHTS
    lam2 = _DAMPING_M**2
    it = 0
    active = np.ones(len(dq), dtype=bool)
    err = target - end_effector(design, theta0 + dq)
    dist = np.linalg.norm(err, axis=1)
    stalls = np.zeros(len(dq), dtype=int)
    best = dist.copy()
    best_dq = dq.copy()
    for it in range(1, max_iter + 1):  # noqa: B007 - the count is returned
        a = np.flatnonzero(active)
        J = jacobian(design, theta0 + dq[a])
        e = err[a]
        # a joint at a limit, pushed further out by the plain gradient, sits this step out
        grad = np.einsum("nij,ni->nj", J, e)
        stuck = ((dq[a] <= lo + 1e-12) & (grad < 0)) | ((dq[a] >= hi - 1e-12) & (grad > 0))
        Jw = J * (winv * ~stuck)[:, None, :]  # J W^-1 with stuck columns removed
        if rom is not None:  # at the elbow's band and pushed out: move along the band
            Jw = np.where(rom.pushed_out(dq[a], grad)[:, None, None], Jw @ _ALONG_BAND, Jw)
        A = np.einsum("nij,nkj->nik", Jw, J) + lam2 * np.eye(3)
        y = np.linalg.solve(A, e[..., None])[..., 0]
        step = np.einsum("nij,ni->nj", Jw, y)
        # posture: pull toward the start in the null space of the task (projected)
        pull = _POSTURE_GAIN * (posture[a] - dq[a]) * ~stuck
        # (projected with an undamped inverse: a damped one leaks the pull into the task)
        Jp = np.einsum("nij,nj->ni", J, pull)
        yp = np.linalg.solve(A - (lam2 - 1e-10) * np.eye(3), Jp[..., None])[..., 0]
        step += pull - np.einsum("nij,ni->nj", Jw, yp)
        big = np.abs(step).max(axis=1, keepdims=True)
        step *= np.minimum(1.0, _MAX_STEP_RAD / np.maximum(big, 1e-300))
        new = np.clip(dq[a] + step, lo, hi)
        if rom is not None:
            new = _keep_wearable(rom, dq[a], step, new, lo, hi)
        dq[a] = new
        err[a] = target[a] - end_effector(design, theta0 + new)
        dist[a] = np.linalg.norm(err[a], axis=1)
        # done when close, or after a few iterations without getting closer than the best so
        # far (a target out of reach: the descent creeps or oscillates along the boundary)
        gain = best[a] - dist[a] > _STALL_M
        stalls[a] = np.where(gain, 0, stalls[a] + 1)
        better = dist[a] < best[a]
        best[a[better]] = dist[a[better]]
        best_dq[a[better]] = new[better]
        active[a] = (dist[a] > _STOP_M) & (stalls[a] < 3)
        if not active.any():
            break
    return best_dq, target - end_effector(design, theta0 + best_dq), it


def _keep_wearable(
    rom: _Rom, old: np.ndarray, step: np.ndarray, new: np.ndarray, lo: np.ndarray, hi: np.ndarray
) -> np.ndarray:
    """The step's result ``new`` with the elbow projected onto its band and, where that lifts
    the humerus past its limit from a wearable ``old``, the step halved until it does not (or
    no move at all after _HALVINGS halvings)."""
    new = rom.project(new, lo, hi)
    bad = ~rom.ok(new) & rom.ok(old)
    scale = 1.0
    for _ in range(_HALVINGS):
        if not bad.any():
            return new
        scale *= 0.5
        rows = np.flatnonzero(bad)
        trial = rom.project(np.clip(old[rows] + scale * step[rows], lo, hi), lo, hi)
        new[rows] = trial
        bad[rows] = ~rom.ok(trial)
    new[bad] = old[bad]
    return new


def _wearable_start(rom: _Rom, start: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """``start`` moved into the wearer's range: the elbow projected; a row whose humeral
    elevation is still outside takes the first wearable of the initial pose and the restarts."""
    start = rom.project(start, lo, hi)
    bad = ~rom.ok(start)
    if bad.any():
        for frac in np.vstack([np.clip(-lo / (hi - lo), 0.0, 1.0), _RESTARTS]):
            seed = rom.project((lo + frac * (hi - lo))[None, :], lo, hi)
            if rom.ok(seed)[0]:
                start[bad] = seed[0]
                break
    return start


def _descend_all(
    design: Design,
    target: np.ndarray,
    start: np.ndarray,
    posture: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    max_iter: int,
    restarts: bool,
    rom: _Rom | None,
) -> tuple[np.ndarray, np.ndarray, int]:
    """The descent from ``start``, then from the fixed restarts for the targets it missed;
    returns (dtheta (N, 6), distance (N,), iterations)."""
    dq, err, iters = _descend(design, target, start, posture, lo, hi, max_iter, rom)
    dist = np.linalg.norm(err, axis=1)
    if restarts:
        for frac in _RESTARTS:
            miss = np.flatnonzero(dist > TOLERANCE_M)
            if not len(miss):
                break
            seed = np.broadcast_to(lo + frac * (hi - lo), (len(miss), 6))
            if rom is not None:
                seed = _wearable_start(rom, seed, lo, hi)
            dq2, err2, it2 = _descend(
                design, target[miss], seed, posture[miss], lo, hi, max_iter, rom
            )
            d2 = np.linalg.norm(err2, axis=1)
            better = d2 < dist[miss] - 1e-9
            dq[miss[better]], dist[miss[better]] = dq2[better], d2[better]
            iters += it2
    return dq, dist, iters


def _bench_then_wearable(
    design: Design,
    rom: _Rom,
    target: np.ndarray,
    dq: np.ndarray,
    error_m: np.ndarray,
    posture: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    max_iter: int,
    restarts: bool,
) -> tuple[np.ndarray, np.ndarray, tuple[str, ...], int]:
    """For the targets missed at wearable poses (error_m > tolerance): a descent within Table 2
    alone (the bench) says whether the device reaches them at all; its pose, moved into the
    wearer's range, seeds one more wearable descent (kept where closer). Returns the updated
    (dtheta, error_m, reasons, iterations): why each target is still missed ('' if not)."""
    reasons = [""] * len(target)
    miss = np.flatnonzero(error_m > TOLERANCE_M)
    if not len(miss):
        return dq, error_m, tuple(reasons), 0
    zero = np.zeros((len(miss), 6))
    bench, bench_dist, iters = _descend_all(
        design, target[miss], zero, zero, lo, hi, max_iter, restarts, None
    )
    seed = _wearable_start(rom, bench, lo, hi)
    dq2, err2, it2 = _descend(design, target[miss], seed, posture[miss], lo, hi, max_iter, rom)
    d2 = np.linalg.norm(err2, axis=1)
    better = (d2 < error_m[miss] - 1e-9) & rom.ok(dq2)
    dq, error_m = dq.copy(), error_m.copy()
    dq[miss[better]], error_m[miss[better]] = dq2[better], d2[better]
    v = rom_violations(design, bench, rom.table)
    a = angles(design, bench)
    elo, ehi = rom.table.elbow_flexion_deg
    for k, i in enumerate(miss):
        if error_m[i] <= TOLERANCE_M:
            continue
        short = (
            f"{error_m[i] * 1e3:.1f} mm short at the closest wearable pose"
            if np.isfinite(error_m[i])
            else "no wearable pose was found near it"
        )
        if bench_dist[k] > TOLERANCE_M:
            reasons[i] = f"out of the device's reach within Table 2's limits ({short})"
            continue
        if v["elbow_flexion"][k]:
            why = f"elbow flexion {a.elbow_flexion_deg[k]:.1f} deg, outside [{elo:g}, {ehi:g}] deg"
        elif v["humeral_elevation"][k]:
            limit = float(rom.table.elevation_limit_deg(a.plane_of_elevation_deg[k]))
            why = (
                f"humeral elevation {a.humeral_elevation_deg[k]:.1f} deg, past its limit "
                f"{limit:.0f} deg in that plane"
            )
        else:  # the bench reached it at a wearable pose that the wearer's descent missed
            reasons[i] = f"not found at a wearable pose ({short})"
            continue
        reasons[i] = (
            f"reachable only outside the wearer's range of motion ({why}, {rom.table.name}); "
            f"{short}"
        )
    return dq, error_m, tuple(reasons), iters + it2


def reach(
    design: Design,
    target_m: np.ndarray,
    start_rad: np.ndarray | None = None,
    max_iter: int = 60,
    restarts: bool = True,
    wearable: bool = True,
    rom: str | RangeOfMotion | None = None,
) -> Reach:
    """Increments that put Q at ``target_m`` ((3,) or (N, 3), m, base frame), or as close as
    the limits allow. ``start_rad``: (6,) or (N, 6) increments to start from (default: the
    initial pose); the posture term pulls toward it. With ``wearable`` (the default) the
    solutions keep to the wearer's range of motion ``rom`` (app.wearer.anatomy.rom_table;
    AAOS by default), see the module docstring; ``wearable=False``: Table 2 alone."""
    target = np.asarray(target_m, dtype=float)
    if target.ndim == 1:
        target = target[None, :]
    if target.ndim != 2 or target.shape[1] != 3 or not np.all(np.isfinite(target)):
        raise InputError("target_m", np.shape(target_m), "finite metres of shape (3,) or (N, 3)")
    n = len(target)
    start = np.zeros((n, 6)) if start_rad is None else np.asarray(start_rad, dtype=float)
    start = np.broadcast_to(start.reshape(-1, 6), (n, 6)).copy()
    if not np.all(np.isfinite(start)):
        raise InputError("start_rad", "not finite", "finite increments, rad, (6,) or (N, 6)")
    lo, hi = np.radians(design.dtheta_min_deg), np.radians(design.dtheta_max_deg)
    limits = _Rom.of(design, rom) if wearable else None
    start = np.clip(start, lo, hi)
    if limits is not None:
        start = _wearable_start(limits, start, lo, hi)
    posture = start.copy()
    dq, _, iters = _descend_all(design, target, start, posture, lo, hi, max_iter, restarts, limits)
    Q = end_effector(design, theta_rad(design, dq))
    error = np.linalg.norm(Q - target, axis=1)
    if limits is None:
        inside = within_rom(design, dq, rom)
        reached = error <= TOLERANCE_M
        reasons = tuple(
            "" if r else f"out of reach within Table 2's limits ({e * 1e3:.1f} mm short)"
            for r, e in zip(reached, error, strict=True)
        )
    else:
        error = np.where(limits.ok(dq), error, np.inf)  # no wearable start: nothing reached
        dq, _, reasons, it2 = _bench_then_wearable(
            design, limits, target, dq, error, posture, lo, hi, max_iter, restarts
        )
        iters += it2
        Q = end_effector(design, theta_rad(design, dq))
        error = np.linalg.norm(Q - target, axis=1)
        inside = limits.ok(dq)
        reached = (error <= TOLERANCE_M) & inside
    return Reach(
        dtheta=dq,
        Q=Q,
        reached=reached,
        error_m=error,
        iterations=iters,
        reason=reasons,
        within_rom=inside,
    )
