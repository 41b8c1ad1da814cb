"""The wearer's muscles, from a published model: MyoArm (MuJoCo; ``myo-sim``, Apache-2.0,
MoBL-ARMS-derived) and static optimisation, for the three cases of the worn device (unassisted,
springs only, motors on). Needs the optional extra ``muscles`` (``pip install
'exoproto[muscles]'``); without it :func:`available` is False and :func:`muscles` refuses with
the install line. Modules:

- :mod:`app.wearer.muscles.model`: the model, loaded once; the wearer's posture on its
  coordinates; moment arms, force-length, gravity, Jacobians at a pose
- :mod:`app.wearer.muscles.optimise`: static optimisation (sum of squared activations)
- :mod:`app.wearer.muscles.readout`: the cases' net moments, the activations per muscle and
  group, the glenohumeral joint's reaction and the glenoid's check; the JSON document
"""

from __future__ import annotations

from app.wearer.muscles.model import (
    COORDINATES,
    GROUPS,
    INSTALL,
    MUSCLES,
    MuscleModelError,
    available,
)
from app.wearer.muscles.readout import CASES, MuscleResult, muscles, muscles_doc

__all__ = [
    "CASES",
    "COORDINATES",
    "GROUPS",
    "INSTALL",
    "MUSCLES",
    "MuscleModelError",
    "MuscleResult",
    "available",
    "muscles",
    "muscles_doc",
]
