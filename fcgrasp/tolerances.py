"""The planner's tolerances, scaled to the object: when a length or an area counts as zero."""

from __future__ import annotations

from dataclasses import dataclass

TIE = 1e-5
"""Two dot products of unit normals, or two face areas relative to the largest, closer than
this are tied in the thumb and finger rules (fcgrasp.orientation), so float noise does not
pick the thumb.

An STL stores float32 vertices (6e-8 relative a coordinate): the shipped box as STL,
turned 37° about z and moved 0.36 m (3.6 times its size) from the origin, has dots 2e-7
off 0 and areas 8e-8 apart that are equal, and it planned the mirrored grasp; the noise
grows with a mesh's distance from its origin over its size, so 1e-6 would leave a factor
5, 1e-5 leaves 50. Near 0 (faces at right angles) a dot of 1e-5 is 1e-5 rad, 17 times below
the default coplanarity tolerance (0.01°); near ±1 a dot moves with the angle squared,
and pairs within 0.26° of each other's angle tie: the larger face then takes the thumb,
as for an exact tie."""


@dataclass(frozen=True)
class Tolerances:
    """Lengths and areas below which a region counts as empty, and the clipping radius.

    All relative to the object's size (metres, :func:`fcgrasp.selection.object_size`):
    1e-7 of it for lengths and 1e-10 of its square for areas that only place a
    construction, 20 times it for the square that stands in for the paper's infinite
    strips and lines, and :data:`TIE` of it for the lengths that decide where float
    noise must not (a band's width, a point on a border, a containment's sliver).
    """

    length: float
    area: float
    radius: float
    tie: float
    """Lengths closer than this are tied where float noise must not decide (:data:`TIE` of
    the size)."""

    @classmethod
    def for_size(cls, size: float) -> Tolerances:
        return cls(
            length=1e-7 * size,
            area=1e-10 * size * size,
            radius=20.0 * size,
            tie=TIE * size,
        )
