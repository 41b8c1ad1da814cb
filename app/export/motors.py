"""Motor limits written into the exports: each motorised joint's effort and speed are those of
the motor of the one verdict (app.studies.sizing.motor_verdict over Mov 1-3 at the paper's 5 s,
linear, the catalogue's margin), the same motor `report` names in its sizing block and duty
table. Where no catalogue motor fits, the strongest is written, and the file says so (an XML
comment, :func:`motor_comment`) as the CLI does on the terminal (:func:`motor_warnings`)."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from typing import Any

from app.design.design import Design
from app.model.tree import MotorLimits
from app.studies.sizing import MotorVerdict, motor_verdict


def verdict(design: Design) -> MotorVerdict:
    """The verdict the exports carry (cached per design in app.studies.sizing)."""
    return motor_verdict(design)


def joint_motor_limits(design: Design) -> MotorLimits:
    """{joint: (peak torque N*m, maximum speed rad/s)} of the verdict's motor per joint (the
    strongest where none fits)."""
    return {
        j: (a.peak_torque_nm, a.max_speed_rad_s) for j, a in verdict(design).actuators().items()
    }


def motor_warnings(design: Design) -> list[str]:
    """One line per joint no catalogue motor fits (empty when all fit)."""
    return verdict(design).warnings()


def motor_comment(design: Design) -> ET.Element[Any]:  # a comment's tag is not a str
    """The XML comment of the exports' motors: which motor each joint carries, and each joint
    no motor fits, with the shortfall."""
    v = verdict(design)
    chosen = ", ".join(f"{j} {a.model}" for j, a in v.actuators().items())
    text = (
        f" Motors (app.studies.sizing.motor_verdict over {v.task} at {v.duration_s:g} s, "
        f"{v.profile}, margin x{v.margin:g}): {chosen}."
    )
    if not v.all_fit:
        text += " WARNING: " + " ".join(f"{w}." for w in v.warnings())
    return ET.Comment(text.replace("--", "-") + " ")
