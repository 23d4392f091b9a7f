"""§3.3: the quality Q = q1 · q2 · q3 of an accepted face set (eqs. 1-4).

:func:`quality_from_measures` is the formula alone, on the distances and
areas of the paper's Table 2 (READING-NOTES decodes its columns), so it can be
checked against Table 3; :func:`measure` computes those measures from the
geometry of a set.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fcgrasp import convex
from fcgrasp.grasp_plane import GraspPlane
from fcgrasp.polyhedron import Polyhedron
from fcgrasp.selection import FaceSet
from fcgrasp.tolerances import Tolerances


@dataclass(frozen=True)
class QualityMeasures:
    """The entities of eqs. (2)-(4): distances (m), areas (m²) and the membership flags.

    ``d1_s``/``d2_s`` etc. are None when c_m^J lies outside F^J (q1 = 0).
    """

    d1_s: float | None
    d1_p: float | None
    d2_s: float | None
    d2_p: float | None
    d3_p: float
    d4_p: float
    area_p: float
    area_f_s: float
    area_u_ob_s: float
    area_u_ob_p: float
    area_ov_s: float = 0.0
    c_ua_in_p: bool = True


@dataclass(frozen=True)
class Quality:
    """q1, q2, q3 and Q of a set, with the measures they come from."""

    q1: float
    q2: float
    q3: float
    measures: QualityMeasures

    @property
    def total(self) -> float:
        """Q = q1 · q2 · q3 (eq. 1)."""
        return self.q1 * self.q2 * self.q3

    def as_dict(self) -> dict:
        return {"q1": self.q1, "q2": self.q2, "q3": self.q3, "Q": self.total}


def quality_from_measures(measures: QualityMeasures, kind: str) -> Quality:
    """Eqs. (2)-(4): q1 (c_m near the centroids), q2 (areas), q3 (c_I^p near c_ua)."""
    m = measures
    inside = None not in (m.d1_s, m.d1_p, m.d2_s, m.d2_p)
    q1 = 0.5 * (_closeness(m.d1_s, m.d2_s) + _closeness(m.d1_p, m.d2_p)) if inside else 0.0
    q2 = 0.5 * abs((m.area_f_s - m.area_ov_s) / m.area_u_ob_s + m.area_p / m.area_u_ob_p)
    q3 = _closeness(m.d3_p, m.d4_p)
    if kind == "double-opposite-parallel" and not m.c_ua_in_p:
        q3 = 0.0
    return Quality(q1=q1, q2=q2, q3=q3, measures=measures)


def _closeness(distance: float, reach: float) -> float:
    """|(reach − distance) / reach|, and 1 when the two points coincide."""
    if distance == 0:
        return 1.0
    return abs((reach - distance) / reach) if reach else 0.0


def measure(
    face_set: FaceSet, plane: GraspPlane, polyhedron: Polyhedron, tol: Tolerances
) -> QualityMeasures:
    """The §3.3 measures of an accepted set on its planes Π_s and Π_p."""
    result = face_set.position
    f_s = result.f_region
    com = polyhedron.center_of_mass
    c_m_s, c_m_p = result.frame_s.project(com), plane.frame.project(com)
    c_i_s = np.array(convex.centroid(f_s))
    distances_s = _centre_distances(f_s, c_i_s, c_m_s, tol)
    distances_p = _centre_distances(plane.p_region, plane.c_ip, c_m_p, tol)
    reach_region = plane.p_region if face_set.kind == "double-opposite-parallel" else plane.u_a
    d4 = convex.exit_distance(reach_region, plane.c_ip, plane.c_ua)
    return QualityMeasures(
        d1_s=distances_s[0],
        d1_p=distances_p[0],
        d2_s=distances_s[1],
        d2_p=distances_p[1],
        d3_p=float(np.linalg.norm(plane.c_ip - plane.c_ua)),
        d4_p=d4 if d4 is not None else 0.0,
        area_p=convex.area(plane.p_region),
        area_f_s=convex.area(f_s),
        area_u_ob_s=polyhedron.silhouette_area(result.frame_s.normal),
        area_u_ob_p=polyhedron.silhouette_area(plane.frame.normal),
        area_ov_s=_overlap_area(result.pieces_s[0], result.pieces_s[1], f_s),
        c_ua_in_p=convex.contains(plane.p_region, plane.c_ua, tol.tie),
    )


def _centre_distances(region, centre, com, tol: Tolerances):
    """(d1, d2): c_m to the centroid, and the centroid to the boundary towards c_m."""
    if not convex.contains(region, com, tol.tie):
        return None, None
    d1 = float(np.linalg.norm(com - centre))
    d2 = convex.exit_distance(region, centre, com) if d1 > 0 else d1
    return d1, d2


def _overlap_area(first, second, f_s: convex.Polygon) -> float:
    """A^s_ov: the area of A^s_1 ∩ A^s_2 ∩ F^s, from the fingers' convex pieces on Π_s."""
    if convex.area(f_s) == 0:
        return 0.0
    insides = [inside for piece in first if (inside := convex.intersect(piece, f_s))]
    convexes = [other for other in second if convex.area(other) > 0]
    return sum(
        (convex.area(part) for part in convex.pairwise_intersections(insides, convexes)), 0.0
    )
