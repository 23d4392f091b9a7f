"""The ranges of the friction and cone inputs that the planner and the closure test accept.

The bounds are far beyond any physical contact; past them the numerics give
wrong answers rather than errors (a cube with μ = 1e100 is "not
force-closure", Qhull loses the hull of 3 x 256 cone edges), so they are
rejected as bad input.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from fcgrasp.errors import InputError

MAX_MU = 1000.0
"""Largest friction coefficient: its cone is a half-space to within 0.06 degrees."""

MAX_CONE_EDGES = 64
"""Most edges of a linearised friction cone: cos(π/64) = 0.9988 of the round cone."""

MIN_NORMAL_LENGTH = 1e-12
"""A contact normal shorter than this has no direction."""


def real_number(value, what: str) -> float:
    """A real number (not a string, a boolean or an array) as a float, else :class:`InputError`."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InputError(f"{what} must be a number, got {value!r}")
    return float(value)


def check_mu(mu: float, zero_ok: bool = False) -> float:
    """μ as a float, or :class:`InputError` unless it lies in (0, MAX_MU] ([0, ...] if zero_ok)."""
    value = real_number(mu, "mu")
    low_ok = value >= 0 if zero_ok else value > 0
    if not (math.isfinite(value) and low_ok and value <= MAX_MU):
        sign = "non-negative" if zero_ok else "positive"
        raise InputError(f"mu must be a {sign} number up to {MAX_MU:g}, got {mu}")
    return value


def check_cone_edges(count: int, what: str = "cone edges") -> int:
    """The number of cone edges, or :class:`InputError` unless an integer in [3, MAX_CONE_EDGES]."""
    integral = isinstance(count, numbers.Integral) and not isinstance(count, bool)
    if not (integral and 3 <= count <= MAX_CONE_EDGES):
        raise InputError(f"{what} must be an integer >= 3 and <= {MAX_CONE_EDGES}, got {count}")
    return int(count)


def normal_lengths(normals: np.ndarray) -> np.ndarray:
    """The lengths of contact normals (rows), or :class:`InputError` for one without a direction."""
    lengths = np.linalg.norm(normals, axis=1)
    if (lengths < MIN_NORMAL_LENGTH).any():
        raise InputError("a contact normal has zero length")
    if not np.isfinite(lengths).all():  # e.g. [1e300, 1e300, 0]: its length overflows
        raise InputError("a contact normal is too long to normalise (its length overflows)")
    return lengths
