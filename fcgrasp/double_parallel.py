"""§3.2 for double opposite-parallel sets: steps 1-4, the direction of e_A1A2, and F^s.

The faces are projected on a plane parallel to A3 (A1 and A2 both opposite
it); U, the convex hull of A1^s ∪ A2^s, must meet A3^s, and steps 3-4 test
the containment of one finger's region in the other's. The accepted set's
Π_s has its x axis along L_c (the centroids of the smaller finger region and
of A3^s) or along the edge e of U that bridges the finger regions.

The hull-containment and ray tests, which run once or twice per plan, stay in
shapely; F^s is built from the faces' convex pieces (:mod:`fcgrasp.convex`).

Decision where the paper is ambiguous (docs/planner.md):

* Step 3: a set is accepted when neither convex hull of A1^s, A2^s contains
  the other, or when the larger meets A3^s; otherwise step 4's ray test
  decides, with the first crossing of the ray and the larger region.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import LineString

from fcgrasp import convex, planar
from fcgrasp.frames import frame_from_x, project_pieces
from fcgrasp.polyhedron import Face
from fcgrasp.position import Y_AXIS, Verdict, hull_in_band, projections
from fcgrasp.tolerances import Tolerances


def double_opposite_parallel(faces: tuple[Face, Face, Face], com: np.ndarray, tol: Tolerances):
    """§3.2 for a set of double opposite-parallel faces (steps 1-4), and F^s."""
    n3 = faces[2].normal
    first = frame_from_x(np.eye(3)[int(np.argmin(np.abs(n3)))], n3)
    a1, a2, a3 = projections(faces, first, tol)
    hull = shapely.union(a1, a2).convex_hull  # U
    if hull.intersection(a3).area <= tol.area:
        return Verdict(faces, tol, first)("3.2 double step 2: U ∩ A^s_3 empty")
    stage = _double_containment_stage(a1, a2, a3, tol)
    if stage != "accepted":
        return Verdict(faces, tol, first)(stage)

    # F^s: direction of L_c (centroids of the smaller finger region and of A3^s) or of e.
    small, big = (a1, a2) if a1.area <= a2.area else (a2, a1)
    c_small, c3 = planar.centroid(small), planar.centroid(a3)
    lc = (
        planar.line(c_small, c3 - c_small, tol.radius) if np.linalg.norm(c3 - c_small) > 0 else None
    )
    uses_lc = lc is not None and lc.intersects(big)
    direction_2d = c3 - c_small if uses_lc else _bridge_edge_direction(hull, small, big, c3, tol)
    frame_s = frame_from_x(first.lift(direction_2d), n3)
    verdict = Verdict(faces, tol, frame_s)
    pieces_s = project_pieces(faces, frame_s)
    f_band = planar.common_interval([convex.extent(p, Y_AXIS) for p in pieces_s], tol.tie)
    if f_band is None:
        return verdict("3.2 double: F^s_ig empty")
    return verdict(
        "accepted",
        f_region=hull_in_band(pieces_s, f_band),
        pieces_s=pieces_s[:2],
        regions={"F^s_ig": f_band, "e_A1A2": "L_c" if uses_lc else "e"},
    )


def _double_containment_stage(a1, a2, a3, tol: Tolerances) -> str:
    """Steps 3-4 for double sets: the hull containment and the ray r_c test."""
    hull1, hull2 = a1.convex_hull, a2.convex_hull
    if planar.region_inside(hull1, hull2, tol.tie * hull1.length):
        small, big, name = a1, a2, "A^s_2"
    elif planar.region_inside(hull2, hull1, tol.tie * hull2.length):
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
        on_small = [small.distance(shapely.Point(p)) <= tol.tie for p in (start, end)]
        on_big = [big.distance(shapely.Point(p)) <= tol.tie for p in (start, end)]
        if (on_small[0] and on_big[1]) or (on_big[0] and on_small[1]):
            distance = LineString([start, end]).distance(shapely.Point(c3))
            if distance < best_distance:
                best, best_distance = end - start, distance
    if best is None:  # U has no bridging edge: one region's hull holds the other's
        return planar.centroid(big) - planar.centroid(small)
    return best
