"""An object pose given as six numbers X Y Z ROLL PITCH YAW (metres, radians), checked; the
object's world pose from them."""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from typing import TYPE_CHECKING

from fcgrasp.errors import InputError

if TYPE_CHECKING:  # the CLI checks --object-pose before anything heavy is imported
    import pinocchio as pin

TABLE_TOLERANCE = 1e-3
"""m: how far an explicit ``object.pose`` may put the object's lowest point off the table z = 0.

A pose typed by hand is rounded (to the millimetre, or a rotation's cosines to a
few digits), which puts a resting object a fraction of a millimetre into the
table or above it. PyBullet takes that out in the settle (0.2 s): it pushes the
object out of the plane, or the object drops, by at most this much, and the
faces within it of z = 0 are the support faces. Further below, the object starts
inside the table (the reach stage then fails every grasp at length: 10 s of IK
for a box 10 cm deep); further above, it falls during the settle and is knocked
over or lands elsewhere than the plan assumed.
"""

MAX_DISTANCE = 1000.0
"""Metres: the farthest the object may be placed from the world origin.

The hand is put wherever the object is, so no workspace limits the pose,
but a position beyond 1 km is a unit mistake; at 1e300 m the IK's
eigen-solver printed thousands of warnings before answering "unreachable".
"""


def check_pose_values(values: Sequence, what: str) -> tuple[float, ...]:
    """Six finite numbers, the position within :data:`MAX_DISTANCE`, or :class:`InputError`."""
    numeric = len(values) == 6 and all(
        isinstance(v, numbers.Real) and not isinstance(v, bool) for v in values
    )
    if not numeric or not all(math.isfinite(v) for v in values):
        raise InputError(f"{what}: expected six finite numbers X Y Z ROLL PITCH YAW")
    distance = math.hypot(*values[:3])
    if distance > MAX_DISTANCE:
        raise InputError(
            f"{what}: the position is {distance:.3g} m from the origin; at most {MAX_DISTANCE:g} m"
        )
    return tuple(float(v) for v in values)


def object_pose(values: Sequence[float] | None, min_z: float) -> pin.SE3:
    """World pose of the object: X Y Z ROLL PITCH YAW (m, rad), or on the table by default."""
    import numpy as np
    import pinocchio as pin

    if values is None:
        return pin.SE3(np.eye(3), np.array([0.0, 0.0, -min_z]))
    values = check_pose_values(values, "object pose")
    return pin.SE3(pin.rpy.rpyToMatrix(*values[3:]), np.array(values[:3]))
