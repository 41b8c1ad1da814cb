"""The device's joints and where each one sits in the model's arrays (the one map).

Angles and holding torques are (N, 6) arrays, one column a joint in ``JOINTS`` order (column i
is joint Ri). The balancing springs act at R1, R4 and R5: spring arrays (lengths, forces,
spring torques) are (N, 3), one column a spring in ``SPRING_JOINTS`` order. The motors sit at
R2..R5 (R0 and R1 are passive): motor arrays are (N, 4) in ``MOTOR_JOINTS`` order.
"""

from __future__ import annotations

JOINTS = ("R0", "R1", "R2", "R3", "R4", "R5")
SPRING_JOINTS = ("R1", "R4", "R5")
MOTOR_JOINTS = ("R2", "R3", "R4", "R5")

JOINT_COLUMN = {j: i for i, j in enumerate(JOINTS)}  # column of each joint in (N, 6) arrays
SPRING_COLUMN = {j: i for i, j in enumerate(SPRING_JOINTS)}  # column in (N, 3) spring arrays
# the (N, 6) column of each spring, in SPRING_JOINTS order (to index torques: tau[:, cols])
SPRING_JOINT_COLUMNS = tuple(JOINT_COLUMN[j] for j in SPRING_JOINTS)
MOTOR_JOINT_COLUMNS = tuple(JOINT_COLUMN[j] for j in MOTOR_JOINTS)
MOTOR_COLUMNS = slice(MOTOR_JOINT_COLUMNS[0], MOTOR_JOINT_COLUMNS[-1] + 1)  # R2..R5: a view
# the design key of the link each spring's attachment b runs along (b <= that length)
SPRING_LINK = {"R1": "l1", "R4": "l4", "R5": "l5"}


def spring_key(name: str, joint: str) -> str:
    """The design key of a spring's parameter: spring_key('d0', 'R4') = 'd04'."""
    return name + joint[1]


# the joints in plain words, as the readouts and the reports say them
JOINT_WORDS = {
    "R0": "shoulder girdle, forward / back",
    "R1": "shoulder girdle, up / down",
    "R2": "shoulder, abduction",
    "R3": "shoulder, horizontal swing",
    "R4": "shoulder, flexion",
    "R5": "elbow, forearm lift",
}
