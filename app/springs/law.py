"""The spring law, stated once as plain arithmetic: length, tension and torque of one installed
spring (Sect. 3.1, Eqs. 45-47 read as in the model notes). SI units; numpy only.

Every function takes floats or numpy arrays that broadcast, and uses nothing but arithmetic,
comparisons and ``np.sqrt``/``np.real``: numpy calls them on arrays, and numba compiles the same
functions into the model's kernel (app.model._kernel_jit inlines them), so changing the law
is an edit here. :class:`app.springs.geometry.SpringInstallation` reads them too.

An installed spring is described by the numbers the law needs (m, N/m, N*m):

    b2c2 = b^2 + c^2,  two_bc = 2 b c,  kbc = k b c,  d0 (free length),  k,  slack (m)

``slack`` is the length below which the spring gives no force: a catalogue part behind a cable
or adjuster (cable + L0: the cable goes loose, or the coils close and the hooks cannot push);
-inf for an idealised spring, which follows F = k (d - d0) everywhere (the paper's law).

The angle between the spring's two arms enters through cos(arm angle) and its derivative with
the joint angle: for R1 (the link hangs at th1 from -y, the anchor is up) cos = -sin th1; for R4
and R5 (the link at th from +z, the anchor up) cos = cos th.

Changing the law is an edit here; these places rely on its form and change with it:

- app.springs.synthesis (Eqs. 42-44): the stiffness that balances a weight moment assumes this
  geometry and F = k (d - d0);
- app.springs.parts: a catalogue part's F = F0 + rate (d - cable - L0) is mapped onto the law as
  an equivalent free length and stiffness (with the slack length);
- app.studies.optimize and app.studies.objectives: the spring torque is linear in k (torque per
  unit stiffness), so the best k of a fixed b, c, d0 is a 1-D fit of an affine residual;
- app.studies.optimize_parts: the torque is tension x lever arm (b c dcos/dth / d), and the
  tension affine in the cable length.
"""

from __future__ import annotations

import numpy as np


def arm_r1(s, c):
    """(cos of the arm angle, its derivative d/dth) of the R1 spring from sin th1, cos th1."""
    return -s, -c


def arm_hinge(s, c):
    """(cos of the arm angle, its derivative d/dth) of the R4 and R5 springs from sin th, cos th."""
    return c, -s


def length(b2c2, two_bc, cos_arm):
    """Spring length d (anchor to attachment), m: d^2 = b^2 + c^2 - 2 b c cos(arm angle)."""
    return np.sqrt(b2c2 - two_bc * cos_arm)


def taut(d, slack):
    """1.0 where the spring is taut (d >= slack), 0.0 where it is slack (real part of d, so that
    complex-step derivatives pass through)."""
    return 1.0 * (np.real(d) >= slack)


def tension(k, d0, slack, d):
    """Spring tension k (d - d0), N; 0 where slack."""
    return k * (d - d0) * taut(d, slack)


def torque(kbc, d0, slack, d, dcos):
    """Torque the spring applies about its joint, N*m, in the holding-torque sign convention:
    -dU/dth with U = k/2 (d - d0)^2 and dd/dth = -b c dcos/dth / d, so k b c (1 - d0/d) dcos/dth;
    0 where slack."""
    return kbc * (1.0 - d0 / d) * dcos * taut(d, slack)
