"""2-D regions of the auxiliary planes in shapely, and line sections of face outlines.

The planner's convex regions are :mod:`fcgrasp.convex` polygons; this module
holds what is general: projections of faces that may be non-convex or seen
edge-on, their containment, the conversion of convex polygons for figures,
bands for drawing, and :func:`line_pieces`, the section of a polygon with
holes by a line (§3.3's a_i).
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry import LineString, MultiPoint, Polygon
from shapely.geometry.base import BaseGeometry


def perpendicular(direction: np.ndarray) -> np.ndarray:
    """The unit vector a quarter turn counter-clockwise from ``direction``."""
    x, y = float(direction[0]), float(direction[1])
    length = math.hypot(x, y)
    return np.array([-y / length, x / length])


def as_region(points: np.ndarray, holes: list[np.ndarray] | tuple = (), tol: float = 0.0):
    """A polygon from 2-D ring points, or the points' hull when it has no area (edge-on).

    The rings are projections of a valid face polygon: with area, the projection is an
    invertible affine map, so the polygon is valid up to rounding; a face with features
    as small as its coordinates' float32 noise can come out self-touching, and is then
    repaired (``make_valid``) so that shapely's overlays accept it.
    """
    points = np.asarray(points, dtype=float)
    x, y = points[:, 0], points[:, 1]
    area = 0.5 * abs(float(x[:-1] @ y[1:] - y[:-1] @ x[1:] + x[-1] * y[0] - y[-1] * x[0]))
    if area > tol:
        polygon = Polygon(points, [np.asarray(h, dtype=float) for h in holes])
        return polygon if polygon.is_valid else shapely.make_valid(polygon)
    return MultiPoint(points).convex_hull


def from_convex(polygon) -> BaseGeometry:
    """A shapely geometry from a :mod:`fcgrasp.convex` polygon (a segment or point if flat)."""
    return MultiPoint(polygon).convex_hull


def from_pieces(pieces) -> BaseGeometry:
    """The union of convex pieces as one shapely geometry."""
    return shapely.union_all([from_convex(piece) for piece in pieces])


def coordinates(geometry: BaseGeometry) -> np.ndarray:
    """All vertex coordinates of a geometry, as an (n, 2) array."""
    return shapely.get_coordinates(geometry)


def extent(geometry: BaseGeometry, axis: np.ndarray) -> tuple[float, float]:
    """The interval of ``q · axis`` over the geometry."""
    values = coordinates(geometry) @ np.asarray(axis, dtype=float)
    return float(values.min()), float(values.max())


def band(lo: float, hi: float, axis: np.ndarray, center: np.ndarray, radius: float) -> Polygon:
    """The region lo <= q · axis <= hi (axis a unit vector), clipped around ``center``."""
    ax, ay = float(axis[0]), float(axis[1])
    cx, cy = float(center[0]), float(center[1])
    if ax == 0.0 and ay == 1.0:  # the common case: a band of Π_s's y coordinate
        return shapely.box(cx - radius, lo, cx + radius, hi)
    along = ax * cy - ay * cx  # centre's coordinate along (-ay, ax)
    corners = [
        (t * ax - s * ay, t * ay + s * ax)
        for t, s in (
            (lo, along - radius),
            (hi, along - radius),
            (hi, along + radius),
            (lo, along + radius),
        )
    ]
    return Polygon(corners)


def common_interval(intervals: list[tuple[float, float]], tol: float) -> tuple[float, float] | None:
    """The intersection of closed intervals, or None when shorter than ``tol``."""
    lo = max(interval[0] for interval in intervals)
    hi = min(interval[1] for interval in intervals)
    return (lo, hi) if hi - lo > tol else None


def line(point: np.ndarray, direction: np.ndarray, radius: float) -> LineString:
    """The line through ``point`` with ``direction``, as a segment of half-length ``radius``."""
    point = np.asarray(point, dtype=float)
    d = np.asarray(direction, dtype=float) / np.linalg.norm(direction)
    return LineString([point - radius * d, point + radius * d])


def centroid(geometry: BaseGeometry) -> np.ndarray:
    """The centroid of a geometry as an array."""
    return np.asarray(geometry.centroid.coords[0])


def region_inside(inner: BaseGeometry, outer: BaseGeometry, area_tol: float) -> bool:
    """Is ``inner`` contained in ``outer``? (areas for regions, interiors for segments)."""
    if inner.is_empty:
        return False
    if inner.area > area_tol:
        return inner.difference(outer).area <= area_tol
    return inner.within(outer)


def line_pieces(rings, point, direction) -> list[tuple[float, float]]:
    """The intervals of t where ``point + t direction`` (unit) lies inside a polygonal region.

    ``rings`` are the closed boundary rings (point lists, last = first) of
    disjoint polygons with holes, any orientation: the line crosses the
    boundary at the sorted crossings, and the even-odd rule pairs them into
    inside intervals. A vertex on the line counts as being on its negative
    side, so the line crosses there once or not at all.
    """
    x0, y0 = float(point[0]), float(point[1])
    dx, dy = float(direction[0]), float(direction[1])
    crossings = []
    for ring in rings:
        px, py = ring[0]
        side_p = dx * (py - y0) - dy * (px - x0)
        for qx, qy in ring[1:]:
            side_q = dx * (qy - y0) - dy * (qx - x0)
            if (side_p > 0) != (side_q > 0):
                w = side_p / (side_p - side_q)
                crossings.append((px + w * (qx - px) - x0) * dx + (py + w * (qy - py) - y0) * dy)
            px, py, side_p = qx, qy, side_q
    crossings.sort()
    return list(zip(crossings[0::2], crossings[1::2], strict=True))
