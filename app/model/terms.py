"""The model's physical terms, each stated once as plain arithmetic (numpy only), and the
layout of the parameter vector that carries a design into them.

Every function here takes the sines and cosines of the absolute joint angles and a design's
packed numbers as floats or as numpy arrays that broadcast, and uses nothing but arithmetic
and the spring law's (app.springs.law). numpy calls them on arrays (app.model.torques), numba
compiles the same functions into the kernel (app.model._kernel_jit), so every route computes
the same formulas and a formula changes in one place. SI units: N*m, m, N.

Sign convention: the *holding torque* tau_i = dV/dth_i, V the gravitational potential; it is
what an actuator supplies about joint i to hold the pose (Pinocchio's generalized gravity). As
printed, the paper's M1, M3, M4 and M5 are -tau and M2 is +tau. The spring torque is the torque
a spring applies about its joint, -dU/dth, in the same convention; balanced = holding - spring
= d(V + U)/dth is what the motor still supplies.

The parameter vector ``q`` (N_PARAMS,) of one design (app.model.params packs it):

    GIRDLE   -g l1 (m1 + m2)          tau1 of the arm = GIRDLE cos th1                  (Eq. 20)
    ARM      g (m1 a4 + m2 l4)        weight moment of arm and forearm about S    (Eq. 43 numer.)
    FORE     g m2 a5                  weight moment of the forearm about the elbow     (Eq. 44)
    DEVICE   13 numbers: g times the first moments of the device's links, motors and payload
             (app.design.bodies.Moments) [C1, S1, P2Y, P2Z, K(3), U(3), F(3)]; 0 for the paper
    SPRING_R1, SPRING_R4, SPRING_R5: a block of SPRING_WIDTH numbers each, at offsets
             B2C2 (b^2 + c^2, m^2), TWO_BC (2 b c, m^2), KBC (k b c, N*m), D0 (m), K (N/m),
             SLACK (m; -inf for an idealised spring), the numbers of app.springs.law
"""

from __future__ import annotations

from app.springs import law

GIRDLE, ARM, FORE = 0, 1, 2
DEVICE = 3
N_DEVICE = 13
SPRING_R1 = DEVICE + N_DEVICE
B2C2, TWO_BC, KBC, D0, K, SLACK = range(6)  # offsets inside a spring's block
SPRING_WIDTH = 6
SPRING_R4 = SPRING_R1 + SPRING_WIDTH
SPRING_R5 = SPRING_R4 + SPRING_WIDTH
SPRING_BLOCKS = (SPRING_R1, SPRING_R4, SPRING_R5)  # in SPRING_JOINTS order
N_PARAMS = SPRING_R5 + SPRING_WIDTH


def arm_holding(girdle, arm, fore, c1, s2, c2, s4, c4, s5, c5, s2s3, c2s3, s2c3):
    """Holding torques tau1..tau5 (N*m) of the paper's two masses, Eqs. 20-41 summed over
    them and made quadrant-safe: with horiz = g (m1 h4,m1 + m2 (h4 + h5,m2)) and vert the
    matching vertical sum (Eqs. 26-33), Eq. 22's r cos(th2 + arctan(-v/h3)) is expanded to
    h3 cos th2 + v sin th2 (the printed arctan fails at th3 = 0) and Eq. 37's square roots are
    the signed lever arms they stand for. ``s2s3`` = sin th2 sin th3, and so on."""
    horiz = arm * s4 + fore * s5
    vert = arm * c4 + fore * c5
    return (
        girdle * c1,  # Eq. 20: the scapular parallelogram leaves only th1
        c2s3 * horiz - s2 * vert,  # Eqs. 21-27
        s2c3 * horiz,  # Eq. 37: gravity in CS3 (Eq. 34) times the lever arms
        arm * (c4 * s2s3 - s4 * c2),  # Eqs. 35, 38: in CS4
        fore * (c5 * s2s3 - s5 * c2),  # Eqs. 36, 39: in CS5
    )


def device_holding(
    x_c1, x_s1, p2y, p2z, kx, ky, kz, ux, uy, uz, fx, fy, fz,
    s1, c1, s2, c2, s4, c4, s5, c5, s2s3, c2s3, s2c3, c2c3,
):  # fmt: skip
    """Holding torques tau1..tau5 (N*m) of the device's bodies and payload from their first
    moments times g (the DEVICE block): the derivatives of V = g sum m z written out, with
    W = K + Ry(th4) U + Ry(th5) F the moment of everything on the frame-3 side
    (app.design.bodies.Moments). Zero for the paper (all moments 0)."""
    wx = kx + c4 * ux + s4 * uz + c5 * fx + s5 * fz
    wy = ky + uy + fy
    wz = kz - s4 * ux + c4 * uz - s5 * fx + c5 * fz
    return (
        x_c1 * c1 - x_s1 * s1,
        c2 * p2y + c2s3 * wx + c2c3 * wy - s2 * (p2z + wz),
        s2c3 * wx - s2s3 * wy,
        s2s3 * (c4 * uz - s4 * ux) - c2 * (c4 * ux + s4 * uz),
        s2s3 * (c5 * fz - s5 * fx) - c2 * (c5 * fx + s5 * fz),
    )


def device_potential(
    x_c1, x_s1, p2y, p2z, kx, ky, kz, ux, uy, uz, fx, fy, fz,
    s1, c1, s2, c2, s3, c3, s4, c4, s5, c5,
):  # fmt: skip
    """The gravitational potential (J, up to a constant) of the device's bodies and payload
    from their first moments times g (the DEVICE block): V = g sum m z, of which
    :func:`device_holding` is the gradient (tests/test_statics.py checks the two agree)."""
    wx = kx + c4 * ux + s4 * uz + c5 * fx + s5 * fz
    wy = ky + uy + fy
    wz = kz - s4 * ux + c4 * uz - s5 * fx + c5 * fz
    return x_c1 * s1 + x_s1 * c1 + s2 * p2y + c2 * p2z + s2 * s3 * wx + s2 * c3 * wy + c2 * wz


def spring(q, block, cos_arm, dcos):
    """(torque N*m, length m) of the spring whose numbers start at ``q[block]``."""
    d = law.length(q[block + B2C2], q[block + TWO_BC], cos_arm)
    return law.torque(q[block + KBC], q[block + D0], q[block + SLACK], d, dcos), d


def holding(q, s1, c1, s2, c2, s3, c3, s4, c4, s5, c5):
    """Holding torques tau1..tau5 (N*m) of every mass in the parameters ``q`` (indexable by the
    offsets above: an array, a tuple of floats, or of arrays that broadcast): the arm's two
    masses and the DEVICE block, at the pose given by the sines and cosines of th1..th5. tau0
    is 0: R0 turns about the vertical, gravity does no work on it."""
    s2s3, c2s3, s2c3, c2c3 = s2 * s3, c2 * s3, s2 * c3, c2 * c3
    a1, a2, a3, a4, a5 = arm_holding(
        q[GIRDLE], q[ARM], q[FORE], c1, s2, c2, s4, c4, s5, c5, s2s3, c2s3, s2c3
    )
    e1, e2, e3, e4, e5 = device_holding(
        q[DEVICE], q[DEVICE + 1], q[DEVICE + 2], q[DEVICE + 3], q[DEVICE + 4], q[DEVICE + 5],
        q[DEVICE + 6], q[DEVICE + 7], q[DEVICE + 8], q[DEVICE + 9], q[DEVICE + 10],
        q[DEVICE + 11], q[DEVICE + 12], s1, c1, s2, c2, s4, c4, s5, c5, s2s3, c2s3, s2c3, c2c3,
    )  # fmt: skip
    return a1 + e1, a2 + e2, a3 + e3, a4 + e4, a5 + e5


def pose(q, s1, c1, s2, c2, s3, c3, s4, c4, s5, c5):
    """Everything the torques need at a pose (see :func:`holding` for the arguments): the
    holding torques tau1..tau5, the spring torques at R1, R4, R5, the balanced torques there
    (holding - spring; at R2, R3 balanced = holding) and the spring lengths d1, d4, d5 (m), as
    one flat tuple of 14 in that order."""
    h1, h2, h3, h4, h5 = holding(q, s1, c1, s2, c2, s3, c3, s4, c4, s5, c5)
    cos1, dcos1 = law.arm_r1(s1, c1)
    cos4, dcos4 = law.arm_hinge(s4, c4)
    cos5, dcos5 = law.arm_hinge(s5, c5)
    t1, d1 = spring(q, SPRING_R1, cos1, dcos1)
    t4, d4 = spring(q, SPRING_R4, cos4, dcos4)
    t5, d5 = spring(q, SPRING_R5, cos5, dcos5)
    return (
        h1,
        h2,
        h3,
        h4,
        h5,
        t1,
        t4,
        t5,
        balanced(h1, t1),
        balanced(h4, t4),
        balanced(h5, t5),
        d1,
        d4,
        d5,
    )


def balanced(holding_nm, spring_nm):
    """The balanced torque at a sprung joint, N*m: what the motor still supplies, holding -
    spring = d(V + U)/dth (Eqs. 48-50 read as in the model notes)."""
    return holding_nm - spring_nm
