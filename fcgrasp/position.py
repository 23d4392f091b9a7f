"""§3.2: selection of face sets by their relative positions, and the region F^s.

One function per type of set. Each returns a :class:`PositionResult`: the
verdict with the rejecting step, and for accepted sets the plane Π_s, framed
so that its x axis is the direction of the line e_A1A2 that §3.3 needs
(n_b^s, e or L_c, or n_2^s), and the auxiliary region F^s.

Decisions where the paper is ambiguous (docs/planner.md):

* "Projection with direction d of T on A" (step 2.2) sweeps T along −n_i^l:
  the force of finger i acts along +n_i, so its line reaches T from the face.
* Step 1.1's "regions limited by two lines" are infinite strips; they are
  clipped to a square much larger than the object.
* F^s of a non-parallel set: the rays from c^l_ig are taken as full lines
  (the face lies behind the centroid, against n_i^l). When a refinement step
  comes out empty the band of step 5 is kept.
* Double sets, step 3: a set is accepted when neither convex hull of A1^s,
  A2^s contains the other, or when the larger meets A3^s; otherwise step 4's
  ray test decides, with the first crossing of the ray and the larger region.
* Simple sets (A1 the thumb's opposite-parallel partner): step 2 intersects
  the strips along n_2^s of A^s_13 and A^s_2 (the garbled "A_1^s and A_3^s by
  A_2^s" reads as A^s_1 and A^s_3 replaced by A^s_13), and F^s is the convex
  hull of A^s_13 ∩ F^s_123 and A^s_2 ∩ F^s_123 (READING-NOTES point 4).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry import LineString
from shapely.geometry.base import BaseGeometry

from fcgrasp import planar
from fcgrasp.frames import (
    PlaneFrame,
    face_band,
    face_line,
    face_polygon,
    face_preimage,
    frame_from_x,
    project_face,
    to_plane,
)
from fcgrasp.polyhedron import Face


@dataclass(frozen=True)
class Tolerances:
    """Lengths and areas below which a region counts as empty, and the clipping radius."""

    length: float
    area: float
    radius: float

    @classmethod
    def for_size(cls, size: float) -> Tolerances:
        return cls(length=1e-7 * size, area=1e-10 * size * size, radius=20.0 * size)


@dataclass(frozen=True, eq=False)
class PositionResult:
    """The outcome of §3.2 for one set; ``regions`` keeps named 2-D regions for figures."""

    stage: str
    frame_s: PlaneFrame | None = None
    f_region: BaseGeometry | None = None
    projections: tuple[BaseGeometry, ...] = ()
    regions: dict = field(default_factory=dict)

    @property
    def accepted(self) -> bool:
        return self.stage == "accepted"


def unit(vector: np.ndarray) -> np.ndarray | None:
    """The unit vector along ``vector``, or None for a (near) zero vector."""
    norm = float(np.linalg.norm(vector))
    return None if norm < 1e-9 else np.asarray(vector, dtype=float) / norm


def project_on_plane(vector: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """The component of a vector in the plane of the given unit normal."""
    return vector - (vector @ normal) * normal


def projections(faces: tuple[Face, Face, Face], frame: PlaneFrame, tol: Tolerances):
    """A_i^s (or ^l): the three faces projected on a plane."""
    return tuple(project_face(face, frame, tol.area) for face in faces)


def fingers_nested(faces: tuple[Face, Face, Face], tol: Tolerances) -> str | None:
    """§3.1's exclusion of A1^s ⊂ A2^s (or the reverse), on the plane parallel to A3."""
    return nested_stage(projections(faces, _thumb_plane(faces[2].normal, None), tol), tol)


def nested_stage(a_s, tol: Tolerances) -> str | None:
    """The nesting verdict from the fingers' projections on any plane parallel to A3."""
    a1, a2 = a_s[0], a_s[1]
    if planar.region_inside(a1, a2, tol.area):
        return "3.1: A^s_1 inside A^s_2"
    if planar.region_inside(a2, a1, tol.area):
        return "3.1: A^s_2 inside A^s_1"
    return None


def _thumb_plane(n3: np.ndarray, x: np.ndarray | None) -> PlaneFrame:
    """Π_s: the plane parallel to A3, with x axis ``x`` (any axis when None)."""
    return frame_from_x(np.eye(3)[int(np.argmin(np.abs(n3)))] if x is None else x, n3)


def non_parallel(faces: tuple[Face, Face, Face], com: np.ndarray, tol: Tolerances):
    """§3.1's nesting exclusion, then §3.2 for a set of non-parallel faces, steps 1-6, and F^s."""
    n1, n2, n3 = (face.normal for face in faces)
    n1s, n2s = unit(project_on_plane(n1, n3)), unit(project_on_plane(n2, n3))
    bisector = None if n1s is None or n2s is None else unit(n1s - n2s)
    frame_s = _thumb_plane(n3, bisector)
    a_s = projections(faces, frame_s, tol)
    nested = nested_stage(a_s, tol)
    if nested is not None:
        return PositionResult(nested, frame_s, projections=a_s)
    if bisector is None:
        return PositionResult("3.2 non-parallel: n_b^s undefined (n_1^s and -n_2^s opposite)")
    frame_l = PlaneFrame(x=frame_s.x, y=n3)  # Π_l: contains n_b^s and n3, normal ∥ y of Π_s
    center = frame_s.project(com)
    y_axis = np.array([0.0, 1.0])
    polygons = [face_polygon(face) for face in faces]

    # Step 1.1: T^s_123, the common band along n_b^s.
    t_s = planar.common_interval([planar.extent(a, y_axis) for a in a_s], tol.length)
    if t_s is None:
        return PositionResult("3.2 non-parallel step 1.1: T^s_123 empty", frame_s, projections=a_s)
    # Step 1.2: A_is, the faces' parts whose projection lies in T^s.
    a_is = [
        face_band(face, polygon, frame_s, y_axis, t_s, tol.radius)
        for face, polygon in zip(faces, polygons, strict=True)
    ]

    # Step 2.1: T^l_123, the common region of the strips along n_i^l.
    center_l = frame_l.project(com)
    a_l = projections(faces, frame_l, tol)
    n_l = [frame_l.project(n) for n in (n1, n2, n3)]
    t_l = _strips_intersection(a_l, n_l, center_l, tol)
    if t_l is None:
        return PositionResult("3.2 non-parallel step 2.1: T^l_123 empty", frame_s, projections=a_s)
    # Steps 2.2-2.3 and 3: A_il (T^l swept back along -n_i^l onto A_i), A_ig = A_is ∩ A_il.
    a_ig = []
    for index, (face, region, direction) in enumerate(zip(faces, a_is, n_l, strict=True)):
        swept = planar.sweep(t_l, -direction / np.linalg.norm(direction), tol.radius)
        part = face_preimage(face, region, swept, frame_l, tol.radius)
        if part.is_empty or part.area <= tol.area:
            return PositionResult(
                f"3.2 non-parallel step 3: A_ig empty (finger {index + 1})",
                frame_s,
                projections=a_s,
            )
        a_ig.append(part)

    # Steps 4-5: F^s_ig, the common band of the A_ig projected on Π_s.
    a_sg = [to_plane(face, part, frame_s, tol.area) for face, part in zip(faces, a_ig, strict=True)]
    f_ig = planar.common_interval([planar.extent(a, y_axis) for a in a_sg], tol.length)
    if f_ig is None:
        return PositionResult("3.2 non-parallel step 5: F^s_ig empty", frame_s, projections=a_s)

    refined = _refined_band(faces, a_ig, f_ig, frame_s, frame_l, n_l, center_l, tol)
    f_region = _hull_in_band(a_s, refined or f_ig, center, tol)
    return PositionResult(
        "accepted",
        frame_s,
        f_region,
        a_s,
        {"T^s_123": t_s, "T^l_123": t_l, "F^s_ig": f_ig, "A^l": a_l, "frame_l": frame_l},
    )


def double_opposite_parallel(faces: tuple[Face, Face, Face], com: np.ndarray, tol: Tolerances):
    """§3.2 for a set of double opposite-parallel faces (steps 1-4), and F^s."""
    n3 = faces[2].normal
    first = frame_from_x(np.eye(3)[int(np.argmin(np.abs(n3)))], n3)
    a1, a2, a3 = projections(faces, first, tol)
    hull = shapely.union(a1, a2).convex_hull  # U
    if hull.intersection(a3).area <= tol.area:
        return PositionResult("3.2 double step 2: U ∩ A^s_3 empty", first, projections=(a1, a2, a3))
    stage = _double_containment_stage(a1, a2, a3, tol)
    if stage != "accepted":
        return PositionResult(stage, first, projections=(a1, a2, a3))

    # F^s: direction of L_c (centroids of the smaller finger region and of A3^s) or of e.
    small, big = (a1, a2) if a1.area <= a2.area else (a2, a1)
    c_small, c3 = planar.centroid(small), planar.centroid(a3)
    lc = (
        planar.line(c_small, c3 - c_small, tol.radius) if np.linalg.norm(c3 - c_small) > 0 else None
    )
    if lc is not None and lc.intersects(big):
        direction_2d = c3 - c_small
    else:
        direction_2d = _bridge_edge_direction(hull, small, big, c3, tol)
    direction = first.lift(direction_2d)
    frame_s = frame_from_x(direction, n3)
    center = frame_s.project(com)
    a_s = projections(faces, frame_s, tol)
    y_axis = np.array([0.0, 1.0])
    f_band = planar.common_interval([planar.extent(a, y_axis) for a in a_s], tol.length)
    if f_band is None:
        return PositionResult("3.2 double: F^s_ig empty", frame_s, projections=a_s)
    f_region = _hull_in_band(a_s, f_band, center, tol)
    uses_lc = lc is not None and lc.intersects(big)
    return PositionResult(
        "accepted", frame_s, f_region, a_s, {"F^s_ig": f_band, "e_A1A2": "L_c" if uses_lc else "e"}
    )


def simple_opposite_parallel(faces: tuple[Face, Face, Face], com: np.ndarray, tol: Tolerances):
    """§3.1's nesting exclusion, then §3.2 for a simple opposite-parallel set (A1 opposite A3)."""
    n2, n3 = faces[1].normal, faces[2].normal
    n2s = unit(project_on_plane(n2, n3))
    frame_s = _thumb_plane(n3, n2s)
    a1, a2, a3 = a_s = projections(faces, frame_s, tol)
    nested = nested_stage(a_s, tol)
    if nested is not None:
        return PositionResult(nested, frame_s, projections=a_s)
    if n2s is None:
        return PositionResult("3.2 simple: n_2^s undefined (n_2 parallel to n_3)")
    center = frame_s.project(com)
    a13 = a1.intersection(a3)
    if a13.is_empty or a13.area <= tol.area:
        return PositionResult("3.2 simple step 1: A^s_13 empty", frame_s, projections=a_s)
    y_axis = np.array([0.0, 1.0])
    f_band = planar.common_interval([planar.extent(a, y_axis) for a in (a13, a2)], tol.length)
    if f_band is None:
        return PositionResult("3.2 simple step 2: F^s_123 empty", frame_s, projections=a_s)
    f_region = _hull_in_band((a13, a2), f_band, center, tol)
    return PositionResult("accepted", frame_s, f_region, a_s, {"F^s_123": f_band, "A^s_13": a13})


def _strips_intersection(regions, directions, center, tol: Tolerances):
    """The common region of the strips swept by each region along its direction, or None."""
    common = None
    for region, direction in zip(regions, directions, strict=True):
        if np.linalg.norm(direction) < 1e-9:
            return None
        strip = planar.strip(region, direction, center, tol.radius)
        if strip is None:
            return None
        common = strip if common is None else common.intersection(strip)
        if common.is_empty or common.area <= tol.area:
            return None
    return common


def _hull_in_band(regions, interval, center, tol: Tolerances) -> BaseGeometry:
    """F^s: the convex hull of the parts of the regions inside the band ``interval`` (y)."""
    band = planar.band(interval[0], interval[1], np.array([0.0, 1.0]), center, tol.radius)
    parts = [region.intersection(band) for region in regions]
    return shapely.union_all(parts).convex_hull


def _refined_band(faces, a_ig, f_ig, frame_s, frame_l, n_l, center_l, tol: Tolerances):
    """The non-parallel F^s refinement: the band of the segments s^s_is, or None."""
    y_axis = np.array([0.0, 1.0])
    parts = [
        face_band(face, region, frame_s, y_axis, f_ig, tol.radius)
        for face, region in zip(faces, a_ig, strict=True)
    ]
    parts_l = [
        to_plane(face, part, frame_l, tol.area) for face, part in zip(faces, parts, strict=True)
    ]
    t_l_ig = _strips_intersection(parts_l, n_l, center_l, tol)
    if t_l_ig is None:
        return None
    c_l = planar.centroid(t_l_ig)
    segments = []
    for face, part, direction in zip(faces, parts, n_l, strict=True):
        segment = face_line(face, part, frame_l, c_l, direction, tol.radius)
        if segment.is_empty:
            return None
        segments.append(to_plane(face, segment, frame_s, tol.area))
    return planar.common_interval([planar.extent(s, y_axis) for s in segments], tol.length)


def _double_containment_stage(a1, a2, a3, tol: Tolerances) -> str:
    """Steps 3-4 for double sets: the hull containment and the ray r_c test."""
    hull1, hull2 = a1.convex_hull, a2.convex_hull
    if planar.region_inside(hull1, hull2, tol.area):
        small, big, name = a1, a2, "A^s_2"
    elif planar.region_inside(hull2, hull1, tol.area):
        small, big, name = a2, a1, "A^s_1"
    else:
        return "accepted"
    if big.intersection(a3).area > tol.area:
        return "accepted"
    start, c3 = planar.centroid(small), planar.centroid(a3)
    direction = c3 - start
    if np.linalg.norm(direction) == 0:
        return "3.2 double step 4: r_c undefined (c^s_1 = c^s_3)"
    ray = LineString([start, start + tol.radius * direction / np.linalg.norm(direction)])
    hits = planar.coordinates(ray.intersection(big))
    if len(hits) == 0:
        return f"3.2 double step 4: r_c does not meet {name}"
    first = float(np.min(np.linalg.norm(hits - start, axis=1)))
    if first < np.linalg.norm(direction):
        return f"3.2 double step 4: r_c meets {name} before c^s_3"
    return "accepted"


def _bridge_edge_direction(hull, small, big, c3, tol: Tolerances) -> np.ndarray:
    """Direction of the edge of U closest to c^s_3 joining a vertex of each finger region."""
    ring = np.asarray(hull.exterior.coords)[:-1]
    best, best_distance = None, np.inf
    for start, end in zip(ring, np.roll(ring, -1, axis=0), strict=True):
        on_small = [small.distance(shapely.Point(p)) <= tol.length for p in (start, end)]
        on_big = [big.distance(shapely.Point(p)) <= tol.length for p in (start, end)]
        if (on_small[0] and on_big[1]) or (on_big[0] and on_small[1]):
            distance = LineString([start, end]).distance(shapely.Point(c3))
            if distance < best_distance:
                best, best_distance = end - start, distance
    if best is None:  # U has no bridging edge: one region's hull holds the other's
        return planar.centroid(big) - planar.centroid(small)
    return best
