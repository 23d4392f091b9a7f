"""The planner's tolerances, scaled to the object: when a length or an area counts as zero."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Tolerances:
    """Lengths and areas below which a region counts as empty, and the clipping radius.

    All relative to the object's size (its largest bounding-box extent, metres):
    1e-7 of it for lengths, 1e-10 of its square for areas, and 20 times it for
    the square that stands in for the paper's infinite strips and lines.
    """

    length: float
    area: float
    radius: float

    @classmethod
    def for_size(cls, size: float) -> Tolerances:
        return cls(length=1e-7 * size, area=1e-10 * size * size, radius=20.0 * size)
