"""The planner's tolerances, scaled to the object: when a length or an area counts as zero."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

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

    All relative to the object's size (metres, :func:`object_diameter`):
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


def object_diameter(points: np.ndarray) -> float:
    """The object's size (metres): the largest distance between two of its points.

    Every tolerance that is a fraction of "the object's size" is a fraction of this
    (the planner's :class:`Tolerances`, a patch's flatness h, slivers, the table's
    slack, vertex merging). The diameter does not change when the object turns or
    moves, so neither do they; the bounding box's largest extent, used before, grows
    by up to √3 as the object turns (random_urdfs 028 turned: 0.122 -> 0.127 m, and a
    vertex 1.25e-6 m off a plane went from outside the half-space tolerance to inside,
    issue 19). It depends on the shape's extreme points only, not on the tessellation,
    and lies between that extent and √3 times it. The farthest pair is among the
    convex hull's vertices (Qhull; joggled for flat or collinear points, all points
    for fewer than 5).
    """
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    if len(points) > 4:
        points = points[_hull_vertices(points)]
    centred = points - points.mean(axis=0)
    scale = float(np.abs(centred).max(initial=0.0))
    if scale == 0:
        return 0.0
    centred = centred / scale  # squares neither overflow nor underflow
    squares = np.einsum("ij,ij->i", centred, centred)
    best = 0.0
    for start in range(0, len(centred), 512):  # |a - b|² blockwise, bounded memory
        block = centred[start : start + 512]
        far = squares[start : start + 512, None] + squares[None, :] - 2.0 * block @ centred.T
        i, j = np.unravel_index(int(np.argmax(far)), far.shape)
        best = max(best, float(np.linalg.norm(block[i] - centred[j])))
    return best * scale


def _hull_vertices(points: np.ndarray) -> np.ndarray:
    """Indices of the points' convex hull vertices (all the points if Qhull cannot say)."""
    from scipy.spatial import ConvexHull, QhullError

    for options in (None, "QJ"):
        try:
            return ConvexHull(points, qhull_options=options).vertices
        except QhullError:
            continue
    return np.arange(len(points))
