"""The grasp plane Π_p of §3.3 and its entities: a_i, n_i^p, U_a, c_ua, P^p, c_I^p.

Π_p is orthogonal to A3 and contains the line e_A1A2 of Π_s; its 2-D frame
has x along e_A1A2 and y along n3, so a_3 is horizontal. The segments
a_i = Π_p ∩ A_i are cut from the faces shrunk by the security distance
(§4: "each a_i can be shortened a given desired security distance"), so every
contact built on them keeps that distance from its face's border. A face
whose section is several pieces (a non-convex face) keeps its longest piece.

Decision (a departure, docs/planner.md): §4 assumes that φ_i < α lets each
finger push inside its friction cone within Π_p. That holds when Π_p is
parallel to the plane of the normals' tips (prisms: all normals coplanar),
but a Π_p orthogonal to A3 can tilt a normal further from it than α (a
regular tetrahedron's side faces: 28.1° > atan 0.5). When a normal leans
from the paper's Π_p by more than the friction cone's inscribed half-angle
atan(μ cos(π/8)), Π_p is instead taken parallel to the tip plane (through
the same point, x still along a_3, y along n3 projected), where every normal
leans by φ < α. ``orientation`` says which plane was used.

Decision: P^p of non-parallel and simple sets (the common region of the
strips swept by a_i along n_i^p) is clipped to U_a, as the paper does for
double sets; unclipped it can reach outside the object's convex hull, and
area(P^p) over area(U_ob^p) would no longer stay in [0, 1] as q2 requires.
(U_a is convex: on a concave object P^p may still reach into a notch.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fcgrasp import convex, planar
from fcgrasp.frames import FaceMap, PlaneFrame, face_rings
from fcgrasp.polyhedron import Polyhedron, cross
from fcgrasp.selection import FaceSet
from fcgrasp.tolerances import Tolerances

ORTHOGONAL_TO_A3 = "orthogonal to A3"
PARALLEL_TO_TIP_PLANE = "parallel to the tip plane"


class GraspPlaneError(Exception):
    """The grasp plane of a set cannot be built (a rejection reason, not bad input)."""


class FaceTooNarrow(GraspPlaneError):
    """A face of the set keeps no area when shrunk by the security distance (§4)."""


@dataclass(frozen=True, eq=False)
class GraspPlane:
    """Π_p with the paper's entities, all 2-D in :attr:`frame` except the 3-D anchors.

    ``segments`` are the a_i as (2, 2) arrays of end points; ``u_a`` and
    ``p_region`` are convex polygons (:mod:`fcgrasp.convex`).
    """

    frame: PlaneFrame
    height: float
    through_com: bool
    segments: tuple[np.ndarray, np.ndarray, np.ndarray]
    normals: np.ndarray
    u_a: convex.Polygon
    c_ua: np.ndarray
    p_region: convex.Polygon
    c_ip: np.ndarray
    orientation: str = ORTHOGONAL_TO_A3

    def lift(self, points_2d: np.ndarray) -> np.ndarray:
        """3-D points of Π_p from its 2-D coordinates."""
        return self.frame.lift(points_2d, self.height)


def build_grasp_plane(
    face_set: FaceSet, polyhedron: Polyhedron, mu: float, security_distance: float, tol: Tolerances
) -> GraspPlane:
    """Π_p for an accepted set (§3.3, first bullets)."""
    result = face_set.position
    frame_s = result.frame_s
    n3 = face_set.faces[2].normal
    com_s = frame_s.project(polyhedron.center_of_mass)
    through_com = convex.contains(result.f_region, com_s, tol.tie)
    if through_com:
        anchor = polyhedron.center_of_mass
    else:
        centre = np.array(convex.centroid(result.f_region))
        anchor = frame_s.lift(centre, polyhedron.center_of_mass @ n3)
    frame, orientation = _plane_frame(face_set, frame_s.x, mu)
    height = float(frame.normal @ anchor)

    ends = [
        _section(face, frame, height, security_distance, index, tol)
        for index, face in enumerate(face_set.faces)
    ]
    normals = frame.project(np.array([face.normal for face in face_set.faces]))
    if (np.einsum("ij,ij->i", normals, normals) < 1e-18).any():
        raise GraspPlaneError("3.3: a face normal is orthogonal to Π_p (n_i^p = 0)")
    u_a = convex.hull([point for pair in ends for point in pair])
    if convex.area(u_a) <= tol.area:
        raise GraspPlaneError("3.3: U_a has no area (the segments a_i are collinear)")
    c_ua = np.array(convex.centroid(u_a))

    strips = zip(ends, normals.tolist(), strict=True)
    if face_set.kind == "double-opposite-parallel":
        strips = [(ends[2], normals[2].tolist())]
    p_region = u_a
    for pair, direction in strips:
        strip = convex.strip(pair, direction)
        p_region = convex.clip_band(p_region, *strip) if strip is not None else []
    if not p_region or convex.area(p_region) <= tol.area:
        raise GraspPlaneError("3.3: P^p empty (the force lines cannot meet in Π_p)")
    return GraspPlane(
        frame=frame,
        height=height,
        through_com=through_com,
        segments=tuple(np.array(pair) for pair in ends),
        normals=normals,
        u_a=u_a,
        c_ua=c_ua,
        p_region=p_region,
        c_ip=np.array(convex.centroid(p_region)),
        orientation=orientation,
    )


def _plane_frame(face_set: FaceSet, e_direction: np.ndarray, mu: float):
    """Π_p orthogonal to A3 through e_A1A2, or parallel to the tip plane (module docstring)."""
    normals = np.array([face.normal for face in face_set.faces])
    n3 = normals[2]
    paper = PlaneFrame(x=e_direction, y=n3)
    usable = np.arctan(mu * np.cos(np.pi / 8))
    if np.arcsin(np.abs(normals @ paper.normal).max()) < usable:
        return paper, ORTHOGONAL_TO_A3
    tip_normal = cross(normals[1] - normals[0], normals[2] - normals[0])
    length = math.sqrt(tip_normal.dot(tip_normal))  # np.linalg.norm's arithmetic
    if length < 1e-9:
        return paper, ORTHOGONAL_TO_A3
    tip_normal /= length
    y = n3 - (n3 @ tip_normal) * tip_normal
    y /= math.sqrt(y.dot(y))
    x = cross(y, tip_normal)
    return PlaneFrame(x=x if x @ e_direction >= 0 else -x, y=y), PARALLEL_TO_TIP_PLANE


def _section(face, frame: PlaneFrame, height: float, security: float, index: int, tol):
    """a_i: the longest piece of Π_p ∩ (A_i shrunk by the security distance): its two ends."""
    rings = face_rings(face, security)
    if not rings:
        raise FaceTooNarrow(
            f"4: face {face.id} keeps no area when shrunk by the security distance ({security:g} m)"
        )
    # Face coordinates a lie on Π_p when g · a = height - normal · centroid.
    gx, gy, base = (frame.normal @ face.affine).tolist()
    norm = math.hypot(gx, gy)
    if norm < 1e-12:
        raise GraspPlaneError(f"3.3: face {face.id} is parallel to Π_p")
    value = (height - base) / norm
    foot, along = (gx / norm * value, gy / norm * value), (-gy / norm, gx / norm)
    pieces = [(lo, hi) for lo, hi in planar.line_pieces(rings, foot, along) if hi - lo > tol.length]
    if not pieces:
        raise GraspPlaneError(f"3.3: a_{index + 1} = Π_p ∩ A_{index + 1} is empty (face {face.id})")
    lo, hi = max(pieces, key=lambda piece: piece[1] - piece[0])
    ends = [(foot[0] + t * along[0], foot[1] + t * along[1]) for t in (lo, hi)]
    return FaceMap.of(face, frame).apply(ends)
