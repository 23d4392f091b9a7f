"""Convex polygons as vertex lists: the fast kernel of the planner's 2-D regions.

§3.2 and §3.3 intersect faces with bands, strips and swept regions a few
hundred times per plan. Every one of those regions is convex (a band, an
intersection of bands, a convex hull), and every face is a union of convex
pieces (:attr:`fcgrasp.polyhedron.Face.convex_pieces`), so all of them reduce
to clipping small convex polygons by half-planes. In plain Python that takes
a few microseconds per clip, against tens for a general shapely overlay; it is
what brings a whole plan down to milliseconds (docs/planner-benchmarks.md).
Shapely stays the library for the general regions (non-convex projections,
containment of one projection in another, figures).

A polygon is a list of ``(x, y)`` tuples in boundary order, either
orientation; the empty list is the empty region. Boundary points count as
inside. Degenerate polygons (a segment, a point) are allowed everywhere.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np

Point = tuple[float, float]
Polygon = list[Point]


def from_array(points) -> Polygon:
    """A polygon from any (n, 2) array-like."""
    return list(map(tuple, np.asarray(points, dtype=float).tolist()))


def clip(polygon: Polygon, a: float, b: float, c: float) -> Polygon:
    """The part of a convex polygon where ``a x + b y <= c`` (Sutherland–Hodgman, one edge)."""
    if not polygon:
        return []
    out: Polygon = []
    px, py = polygon[-1]
    dp = a * px + b * py - c
    for qx, qy in polygon:
        dq = a * qx + b * qy - c
        if (dp > 0 and dq < 0) or (dp < 0 and dq > 0):
            t = dp / (dp - dq)
            out.append((px + t * (qx - px), py + t * (qy - py)))
        if dq <= 0:
            out.append((qx, qy))
        px, py, dp = qx, qy, dq
    return out


def clip_band(polygon: Polygon, axis: Sequence[float], lo: float, hi: float) -> Polygon:
    """The part of a convex polygon where ``lo <= axis · q <= hi`` (axis need not be unit)."""
    a, b = float(axis[0]), float(axis[1])
    return clip(clip(polygon, a, b, hi), -a, -b, -lo)


def strip(points: Iterable[Sequence[float]], direction: Sequence[float]):
    """The strip swept by points moving along ±``direction``, as (axis, lo, hi).

    The strip is ``lo <= axis · q <= hi`` with ``axis`` the unit normal of the
    direction; None when the direction is (near) zero or the strip has no width.
    """
    dx, dy = float(direction[0]), float(direction[1])
    length = math.hypot(dx, dy)
    if length < 1e-9:
        return None
    axis = (-dy / length, dx / length)
    values = [axis[0] * float(x) + axis[1] * float(y) for x, y in points]
    lo, hi = min(values), max(values)
    return (axis, lo, hi) if hi > lo else None


def signed_area(polygon: Polygon) -> float:
    """The shoelace area, positive for a counter-clockwise polygon."""
    total = 0.0
    px, py = polygon[-1] if polygon else (0.0, 0.0)
    for qx, qy in polygon:
        total += px * qy - qx * py
        px, py = qx, qy
    return 0.5 * total


def area(polygon: Polygon) -> float:
    return abs(signed_area(polygon))


def centroid(polygon: Polygon) -> Point:
    """The area centroid; the mean of the vertices for a polygon without area."""
    cx = cy = twice_area = 0.0
    px, py = polygon[-1]
    for qx, qy in polygon:
        cross = px * qy - qx * py
        twice_area += cross
        cx += (px + qx) * cross
        cy += (py + qy) * cross
        px, py = qx, qy
    if abs(twice_area) <= 1e-300:
        n = len(polygon)
        return (sum(p[0] for p in polygon) / n, sum(p[1] for p in polygon) / n)
    return (cx / (3.0 * twice_area), cy / (3.0 * twice_area))


def intersect(polygon: Polygon, convex: Polygon) -> Polygon:
    """The intersection of a convex polygon with another convex polygon (with area)."""
    sign = 1.0 if signed_area(convex) > 0 else -1.0
    px, py = convex[-1]
    for qx, qy in convex:
        if not _rounding_edge(px, py, qx, qy):
            # Inside is to the left of p -> q for a counter-clockwise ``convex``.
            a, b = sign * (qy - py), -sign * (qx - px)
            polygon = clip(polygon, a, b, a * px + b * py)
            if not polygon:
                return []
        px, py = qx, qy
    return polygon


def pairwise_intersections(polygons: Sequence[Polygon], convexes: Sequence[Polygon]):
    """The non-empty ``intersect(p, q)`` for each p in ``polygons``, q in ``convexes``, in order.

    Pairs whose bounding boxes are apart are skipped: their intersection is empty (the
    clips could leave at most a rounding-sized sliver). The boxes are computed once per
    polygon, so a pair that cannot meet costs four comparisons instead of the clips that
    empty it: between two faces of many pieces most pairs are such (on 30 random_urdfs
    objects, 94 % of the intersections the planner asked for were empty).
    """
    boxes = [_box(q) for q in convexes]
    for p in polygons:
        px0, py0, px1, py1 = _box(p)
        for q, (qx0, qy0, qx1, qy1) in zip(convexes, boxes, strict=True):
            if px0 <= qx1 and qx0 <= px1 and py0 <= qy1 and qy0 <= py1:
                clipped = intersect(p, q)
                if clipped:
                    yield clipped


def _box(polygon: Polygon) -> tuple[float, float, float, float]:
    """The bounding box (x0, y0, x1, y1) of a non-empty polygon."""
    xs = [x for x, _ in polygon]
    ys = [y for _, y in polygon]
    return min(xs), min(ys), max(xs), max(ys)


def inset(polygon: Polygon, distance: float) -> Polygon:
    """A convex polygon with every edge moved ``distance`` inwards (a mitred negative buffer).

    The intersection of the edges' half-planes shifted inwards: empty when the
    polygon is narrower than twice the distance.
    """
    sign = 1.0 if signed_area(polygon) > 0 else -1.0
    result = polygon
    px, py = polygon[-1]
    for qx, qy in polygon:
        if not _rounding_edge(px, py, qx, qy):
            a, b = sign * (qy - py), -sign * (qx - px)
            length = math.hypot(a, b)
            result = clip(result, a, b, a * px + b * py - distance * length)
            if not result:
                return []
        px, py = qx, qy
    return result


def _rounding_edge(px: float, py: float, qx: float, qy: float) -> bool:
    """Is the edge p -> q as short as the rounding of its coordinates (its direction noise)?

    Clipping leaves such edges where a vertex lies on the clipping line; used
    as a half-plane, their direction would be arbitrary, so they are skipped.
    """
    ex, ey = qx - px, qy - py
    return ex * ex + ey * ey <= 1e-24 * (px * px + py * py + qx * qx + qy * qy)


def hull(points: Iterable[Point]) -> Polygon:
    """The convex hull, counter-clockwise, without collinear vertices (monotone chain)."""
    unique = sorted(set(points))
    if len(unique) <= 2:
        return unique

    def half(sequence):
        chain: Polygon = []
        for p in sequence:
            px, py = p
            while len(chain) >= 2:
                (ox, oy), (ax, ay) = chain[-2], chain[-1]
                if (ax - ox) * (py - oy) - (ay - oy) * (px - ox) > 0:  # _turn(o, a, p)
                    break
                chain.pop()
            chain.append(p)
        return chain

    lower, upper = half(unique), half(reversed(unique))
    return lower[:-1] + upper[:-1]


def square(center: Sequence[float], radius: float) -> Polygon:
    """The axis-aligned square of half-size ``radius`` around ``center``."""
    x, y = float(center[0]), float(center[1])
    return [(x - radius, y - radius), (x + radius, y - radius), (x + radius, y + radius),
            (x - radius, y + radius)]  # fmt: skip


def translate(polygon: Polygon, dx: float, dy: float) -> Polygon:
    return [(x + dx, y + dy) for x, y in polygon]


def extent(polygons: Iterable[Polygon], axis: Sequence[float]) -> tuple[float, float] | None:
    """The interval of ``axis · q`` over the vertices of the polygons; None when there are none."""
    a, b = float(axis[0]), float(axis[1])
    values = [a * x + b * y for polygon in polygons for x, y in polygon]
    return (min(values), max(values)) if values else None


def chord(polygon: Polygon, point: Sequence[float], direction: Sequence[float]):
    """The parameters (t0, t1) of the line ``point + t direction`` inside a convex polygon.

    None when the line misses it. A polygon without area (a segment or a
    point) has no inside to clip by, and is cut by the line as a segment.
    """
    x0, y0 = float(point[0]), float(point[1])
    dx, dy = float(direction[0]), float(direction[1])
    signed = signed_area(polygon)
    if signed == 0.0:
        return _degenerate_chord(polygon, (x0, y0), (dx, dy))
    sign = 1.0 if signed > 0 else -1.0
    lo, hi = -math.inf, math.inf
    px, py = polygon[-1]
    for qx, qy in polygon:
        if _rounding_edge(px, py, qx, qy):
            px, py = qx, qy
            continue
        a, b = sign * (qy - py), -sign * (qx - px)
        rate, room = a * dx + b * dy, a * px + b * py - a * x0 - b * y0
        if rate > 0:
            hi = min(hi, room / rate)
        elif rate < 0:
            lo = max(lo, room / rate)
        elif room < 0:
            return None
        px, py = qx, qy
    return (lo, hi) if lo <= hi else None


def _degenerate_chord(polygon: Polygon, point: Point, direction: Point):
    """The parameters where a line meets a polygon without area (its vertices' span)."""
    scale = math.hypot(*direction)
    normal = (-direction[1] / scale, direction[0] / scale)
    spread = max(math.dist(p, polygon[0]) for p in polygon)
    offsets = [normal[0] * (x - point[0]) + normal[1] * (y - point[1]) for x, y in polygon]
    if max(offsets) - min(offsets) > 1e-12 * max(spread, 1e-300) or abs(offsets[0]) > 1e-12:
        return None  # not on the line: a crossing of a segment is measure-zero here
    ts = [((x - point[0]) * direction[0] + (y - point[1]) * direction[1]) / scale**2
          for x, y in polygon]  # fmt: skip
    return (min(ts), max(ts))


def contains(polygon: Polygon, point: Sequence[float], tol: float) -> bool:
    """Is the point within ``tol`` of the convex polygon (inside or near its boundary)?"""
    x, y = float(point[0]), float(point[1])
    signed = signed_area(polygon)
    if signed != 0.0:
        sign = 1.0 if signed > 0 else -1.0
        px, py = polygon[-1]
        inside = True
        for qx, qy in polygon:
            if (
                not _rounding_edge(px, py, qx, qy)
                and sign * ((qx - px) * (y - py) - (qy - py) * (x - px)) < 0
            ):
                inside = False
                break
            px, py = qx, qy
        if inside:
            return True
    return distance_to_boundary(polygon, (x, y)) <= tol


def distance_to_boundary(polygon: Polygon, point: Point) -> float:
    """The distance from a point to the polygon's boundary (its edges)."""
    x, y = point
    best = math.inf
    px, py = polygon[-1]
    for qx, qy in polygon:
        ex, ey = qx - px, qy - py
        length2 = ex * ex + ey * ey
        t = 0.0 if length2 == 0 else min(1.0, max(0.0, ((x - px) * ex + (y - py) * ey) / length2))
        best = min(best, math.hypot(x - px - t * ex, y - py - t * ey))
        px, py = qx, qy
    return best


def exit_distance(polygon: Polygon, origin: Sequence[float], through: Sequence[float]):
    """Distance from ``origin`` to the boundary along the ray towards ``through`` (d_2, d_4).

    The first boundary point the ray meets: where it leaves the polygon for an
    interior origin. None when the direction is undefined or the ray misses.
    """
    dx, dy = float(through[0]) - float(origin[0]), float(through[1]) - float(origin[1])
    length = math.hypot(dx, dy)
    if length == 0:
        return None
    span = chord(polygon, origin, (dx / length, dy / length))
    if span is None or span[1] < 0:
        return None
    return span[0] if span[0] >= 0 else span[1]
