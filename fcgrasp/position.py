"""§3.2: selection of face sets by their relative positions, and the region F^s.

One function per type of set: :func:`non_parallel` and
:func:`simple_opposite_parallel` here (each after §3.1's nesting exclusion,
:mod:`fcgrasp.nesting`), :func:`fcgrasp.double_parallel.double_opposite_parallel`
for double sets. Each returns a :class:`PositionResult`: the verdict with the
rejecting step, and for accepted sets the plane Π_s, framed so that its x
axis is the direction of the line e_A1A2 that §3.3 needs (n_b^s, e or L_c, or
n_2^s), and the auxiliary region F^s.

The regions are faces' convex pieces clipped by bands, strips and swept
regions (:mod:`fcgrasp.convex`).

Decisions where the paper is ambiguous (docs/planner.md):

* "Projection with direction d of T on A" (step 2.2) sweeps T along −n_i^l:
  the force of finger i acts along +n_i, so its line reaches T from the face.
* Step 1.1's "regions limited by two lines" are infinite strips; they are
  clipped to a square much larger than the object.
* F^s of a non-parallel set: the rays from c^l_ig are taken as full lines
  (the face lies behind the centroid, against n_i^l). When a refinement step
  comes out empty the band of step 5 is kept.
* Simple sets (A1 the thumb's opposite-parallel partner): step 2 intersects
  the strips along n_2^s of A^s_13 and A^s_2 (the garbled "A_1^s and A_3^s by
  A_2^s" reads as A^s_1 and A^s_3 replaced by A^s_13), and F^s is the convex
  hull of A^s_13 ∩ F^s_123 and A^s_2 ∩ F^s_123 (READING-NOTES point 4).

The double sets' decision is in :mod:`fcgrasp.double_parallel`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property, lru_cache

import numpy as np

from fcgrasp import convex, planar
from fcgrasp.frames import (
    FaceMap,
    PlaneFrame,
    maps_and_boxes,
    project_face,
    project_pieces,
    thumb_plane,
)
from fcgrasp.nesting import nested_stage
from fcgrasp.polyhedron import Face
from fcgrasp.tolerances import TIE, Tolerances

Y_AXIS = (0.0, 1.0)
"""Π_s's y axis: the direction across e_A1A2 along which the bands of §3.2 run."""


@dataclass(frozen=True, eq=False)
class PositionResult:
    """The outcome of §3.2 for one set; ``regions`` keeps named 2-D regions for figures.

    ``f_region`` (F^s) is a convex polygon of Π_s (:mod:`fcgrasp.convex`);
    ``pieces_s`` are the fingers' convex pieces projected on Π_s (for A^s_ov), and
    :attr:`projections` the projections A_i^s as shapely regions.
    """

    stage: str
    faces: tuple[Face, Face, Face]
    tol: Tolerances
    frame_s: PlaneFrame | None = None
    f_region: convex.Polygon | None = None
    pieces_s: tuple[list[convex.Polygon], ...] = ()
    regions: dict = field(default_factory=dict)

    @property
    def accepted(self) -> bool:
        return self.stage == "accepted"

    @cached_property
    def projections(self) -> tuple:
        """A_i^s: the three faces projected on Π_s (shapely; segments when edge-on)."""
        return projections(self.faces, self.frame_s, self.tol)


def unit(vector: np.ndarray) -> np.ndarray | None:
    """The unit vector along ``vector``, or None for a (near) zero vector.

    The vectors are differences and projections of unit normals, whose float32 noise
    is about 1e-6: one shorter than :data:`~fcgrasp.tolerances.TIE` has no direction.
    """
    vector = np.asarray(vector, dtype=float)
    norm = math.sqrt(vector @ vector)
    return None if norm < TIE else vector / norm


def project_on_plane(vector: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """The component of a vector in the plane of the given unit normal."""
    return vector - (vector @ normal) * normal


def projections(faces: tuple[Face, Face, Face], frame: PlaneFrame, tol: Tolerances):
    """A_i^s (or ^l): the three faces projected on a plane."""
    return tuple(project_face(face, frame, tol.area) for face in faces)


def non_parallel(faces: tuple[Face, Face, Face], com: np.ndarray, tol: Tolerances):
    """§3.1's nesting exclusion, then §3.2 for a set of non-parallel faces, steps 1-6, and F^s."""
    n1, n2, n3 = (face.normal for face in faces)
    n1s, n2s = unit(project_on_plane(n1, n3)), unit(project_on_plane(n2, n3))
    bisector = None if n1s is None or n2s is None else unit(n1s - n2s)
    frame_s = thumb_plane(n3, bisector)
    verdict = Verdict(faces, tol, frame_s)
    maps_s, boxes_s = maps_and_boxes(faces, frame_s)
    nested = nested_stage(faces, frame_s, maps_s, boxes_s, tol)
    if nested is not None:
        return verdict(nested)
    if bisector is None:
        return verdict("3.2 non-parallel: n_b^s undefined (n_1^s and -n_2^s opposite)")
    frame_l = PlaneFrame(x=frame_s.x, y=n3)  # Π_l: contains n_b^s and n3, normal ∥ y of Π_s
    maps_l = [FaceMap.of(face, frame_l) for face in faces]

    # Step 1.1: T^s_123, the common band along n_b^s.
    t_s = planar.common_interval([(box[1], box[3]) for box in boxes_s], tol.tie)
    if t_s is None:
        return verdict("3.2 non-parallel step 1.1: T^s_123 empty")
    # Step 1.2: A_is, the faces' parts whose projection lies in T^s.
    a_is = [
        _band_pieces(face.convex_pieces, map_s, Y_AXIS, t_s)
        for face, map_s in zip(faces, maps_s, strict=True)
    ]

    # Step 2.1: T^l_123, the common region of the strips along n_i^l.
    center_l = frame_l.project(com)
    n_l = [frame_l.project(n) for n in (n1, n2, n3)]
    strips = [
        convex.strip(frame_l.project(face.vertices).tolist(), direction)
        for face, direction in zip(faces, n_l, strict=True)
    ]
    t_l = _strips_region(strips, center_l, tol)
    if t_l is None:
        return verdict("3.2 non-parallel step 2.1: T^l_123 empty")
    # Steps 2.2-2.3 and 3: A_il (T^l swept back along -n_i^l onto A_i), A_ig = A_is ∩ A_il.
    a_ig = []
    for index, (pieces, map_l, direction) in enumerate(zip(a_is, maps_l, n_l, strict=True)):
        shift = -tol.radius * direction / np.linalg.norm(direction)
        swept = convex.hull(t_l + convex.translate(t_l, float(shift[0]), float(shift[1])))
        part = _preimage(pieces, map_l, swept, tol.radius)
        if sum(convex.area(piece) for piece in part) <= tol.area:
            return verdict(f"3.2 non-parallel step 3: A_ig empty (finger {index + 1})")
        a_ig.append(part)

    # Steps 4-5: F^s_ig, the common band of the A_ig projected on Π_s.
    f_ig = planar.common_interval(
        [_extent(part, map_s, Y_AXIS) for part, map_s in zip(a_ig, maps_s, strict=True)],
        tol.tie,
    )
    if f_ig is None:
        return verdict("3.2 non-parallel step 5: F^s_ig empty")

    refined = _refined_band(a_ig, f_ig, maps_s, maps_l, n_l, center_l, tol)
    pieces_s = project_pieces(faces, frame_s, maps_s)
    return verdict(
        "accepted",
        f_region=hull_in_band(pieces_s, refined or f_ig),
        pieces_s=pieces_s[:2],
        regions={"T^s_123": t_s, "T^l_123": t_l, "F^s_ig": f_ig, "frame_l": frame_l},
    )


@dataclass(frozen=True)
class Verdict:
    """Builds the :class:`PositionResult` of one set on its plane Π_s."""

    faces: tuple[Face, Face, Face]
    tol: Tolerances
    frame_s: PlaneFrame | None

    def __call__(self, stage: str, **accepted) -> PositionResult:
        return PositionResult(stage, self.faces, self.tol, self.frame_s, **accepted)


def _band_pieces(pieces, face_map: FaceMap, axis, interval) -> list[convex.Polygon]:
    """The parts of a face's pieces whose projection q satisfies lo <= q · axis <= hi."""
    (gx, gy), base = face_map.linear(axis)
    lo, hi = interval[0] - base, interval[1] - base
    if gx * gx + gy * gy <= TIE * TIE:
        return list(pieces) if lo <= 0 <= hi else []
    return [c for piece in pieces if (c := convex.clip_band(piece, (gx, gy), lo, hi))]


def _extent(pieces, face_map: FaceMap, axis) -> tuple[float, float]:
    """The interval of ``q · axis`` over the projection of a face region."""
    gradient, base = face_map.linear(axis)
    lo, hi = convex.extent(pieces, gradient)
    return lo + base, hi + base


def _strips_region(strips, center, tol: Tolerances) -> convex.Polygon | None:
    """The common region of strips (:func:`convex.strip`) near ``center``; None when empty."""
    region = convex.square(center, tol.radius)
    for strip in strips:
        if strip is None:
            return None
        region = convex.clip_band(region, *strip)
    return region if convex.area(region) > tol.area else None


def _preimage(pieces, face_map: FaceMap, region: convex.Polygon, radius: float):
    """The parts of a face's pieces that project into a convex plane region (steps 2.3, 3).

    When the face is not seen edge-on the projection is invertible and the
    region maps back; edge-on, the face projects on a line and the preimage is
    the band of face points whose image lies in the chord of that line through
    the region.
    """
    if not face_map.edge_on:
        back = face_map.inverse().apply(region)
        return [c for piece in pieces if (c := convex.intersect(piece, back))]
    direction = face_map.widest_axis()
    span = convex.chord(region, (face_map.t0, face_map.t1), direction)
    if span is None:
        return []
    lo, hi = max(span[0], -radius), min(span[1], radius)
    shifted = FaceMap(face_map.m00, face_map.m01, face_map.m10, face_map.m11, 0.0, 0.0)
    return _band_pieces(pieces, shifted, direction, (lo, hi))


def hull_in_band(pieces_by_face, interval) -> convex.Polygon:
    """F^s: the convex hull of the parts of the projected regions inside the band (y).

    A piece wholly inside the band is what its clips would give back, the same points, and
    one wholly beyond an edge gives nothing: only the pieces across an edge are clipped.
    """
    lo, hi = interval
    points = []
    for pieces in pieces_by_face:
        for piece in pieces:
            ys = [y for _, y in piece]
            low, high = min(ys), max(ys)
            if lo <= low and high <= hi:
                points += piece
            elif high >= lo and low <= hi:
                points += convex.clip_band(piece, Y_AXIS, lo, hi)
    return convex.hull(points)


def _refined_band(a_ig, f_ig, maps_s, maps_l, n_l, center_l, tol: Tolerances):
    """The non-parallel F^s refinement: the band of the segments s^s_is, or None."""
    parts = [_band_pieces(part, m, Y_AXIS, f_ig) for part, m in zip(a_ig, maps_s, strict=True)]
    if not all(parts):
        return None
    strips = [
        convex.strip([point for piece in part for point in map_l.apply(piece)], direction)
        for part, map_l, direction in zip(parts, maps_l, n_l, strict=True)
    ]
    t_l_ig = _strips_region(strips, center_l, tol)
    if t_l_ig is None:
        return None
    c_l = convex.centroid(t_l_ig)
    intervals = []
    for part, map_s, map_l, direction in zip(parts, maps_s, maps_l, n_l, strict=True):
        heights = _line_heights(part, map_l, c_l, direction, map_s, tol)
        if heights is None:
            return None
        intervals.append(heights)
    return planar.common_interval(intervals, tol.tie)


def _line_heights(pieces, map_l: FaceMap, point, direction, map_s: FaceMap, tol: Tolerances):
    """The y extent on Π_s of the face points whose Π_l image lies on a line; None if none."""
    normal = planar.perpendicular(direction)
    g, base = map_l.linear(normal)
    value = float(normal @ np.asarray(point)) - base
    norm2 = g[0] * g[0] + g[1] * g[1]
    if norm2 <= TIE * TIE:
        return _extent(pieces, map_s, Y_AXIS) if abs(value) <= tol.tie else None
    foot = (g[0] * value / norm2, g[1] * value / norm2)
    along = (-g[1] / np.sqrt(norm2), g[0] / np.sqrt(norm2))
    ends = []
    for piece in pieces:
        span = _chord(piece, foot, along, tol)
        if span is not None:
            ends += [(foot[0] + t * along[0], foot[1] + t * along[1]) for t in span]
    if not ends:
        return None
    return _extent([ends], map_s, Y_AXIS)


def _chord(piece, foot, along, tol: Tolerances):
    """:func:`convex.chord` of a piece, which is a point (within ``tol.tie`` of the line or
    missing it) when every edge is below rounding: chord's (-inf, inf) then meant nothing
    (a face part seen edge-on from two sides, on a float32 prism)."""
    span = convex.chord(piece, foot, along)
    if span is None or (math.isfinite(span[0]) and math.isfinite(span[1])):
        return span
    offset = (piece[0][0] - foot[0], piece[0][1] - foot[1])
    t = offset[0] * along[0] + offset[1] * along[1]
    miss = abs(offset[0] * along[1] - offset[1] * along[0])
    return (t, t) if miss <= tol.tie else None


def simple_opposite_parallel(faces: tuple[Face, Face, Face], com: np.ndarray, tol: Tolerances):
    """§3.1's nesting exclusion, then §3.2 for a simple opposite-parallel set (A1 opposite A3)."""
    n2, n3 = faces[1].normal, faces[2].normal
    n2s = unit(project_on_plane(n2, n3))
    frame_s = thumb_plane(n3, n2s)
    verdict = Verdict(faces, tol, frame_s)
    maps_s, boxes_s = maps_and_boxes(faces, frame_s)
    nested = nested_stage(faces, frame_s, maps_s, boxes_s, tol)
    if nested is not None:
        return verdict(nested)
    if n2s is None:
        return verdict("3.2 simple: n_2^s undefined (n_2 parallel to n_3)")
    a13 = [maps_s[2].apply(piece) for piece in thumb_overlap(faces[0], faces[2])]
    if sum(convex.area(piece) for piece in a13) <= tol.area:
        return verdict("3.2 simple step 1: A^s_13 empty")
    f_band = planar.common_interval(
        [convex.extent(a13, Y_AXIS), (boxes_s[1][1], boxes_s[1][3])], tol.tie
    )
    if f_band is None:
        return verdict("3.2 simple step 2: F^s_123 empty")
    pieces_s = project_pieces(faces[:2], frame_s, maps_s[:2])  # A3 enters F^s as A^s_13
    return verdict(
        "accepted",
        f_region=hull_in_band((a13, pieces_s[1]), f_band),
        pieces_s=pieces_s,
        regions={"F^s_123": f_band, "A^s_13": a13},
    )


@lru_cache(maxsize=4096)
def thumb_overlap(finger: Face, thumb: Face) -> tuple[convex.Polygon, ...]:
    """A^s_13 of a simple set, in the thumb's face coordinates: A1 projected on A3, ∩ A3.

    A1 is parallel to A3, and Π_s is parallel to A3 whatever the set's A2 (which only
    turns Π_s's axes about n3), so the overlap is the same region for every A2: made
    once per pair of faces (30 random_urdfs objects: 17,310 simple sets, 2,036 pairs) and
    carried onto each set's Π_s by A3's own projection. Cached per face objects, which
    are immutable and hash by identity (as :func:`fcgrasp.frames.face_polygon`).
    """
    to_thumb = FaceMap.between(finger, thumb)
    projected = [to_thumb.apply(piece) for piece in finger.convex_pieces]
    return tuple(convex.pairwise_intersections(projected, thumb.convex_pieces))
