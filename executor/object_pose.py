"""An object pose given as six numbers X Y Z ROLL PITCH YAW (metres, radians), checked."""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence

from fcgrasp.errors import InputError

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
