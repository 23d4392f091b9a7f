"""The grasp plane Π_p of §3.3 and its entities: a_i, n_i^p, U_a, c_ua, P^p, c_I^p.

Π_p is orthogonal to A3 and contains the line e_A1A2 of Π_s; its 2-D frame
has x along e_A1A2 and y along n3, so a_3 is horizontal. The segments
a_i = Π_p ∩ A_i are cut from the faces shrunk by the security distance
(§4: "each a_i can be shortened a given desired security distance"), so every
contact built on them keeps that distance from its face's border. A face
whose section is several pieces (a non-convex face) keeps its longest piece.

Decision: P^p of non-parallel and simple sets (the common region of the
strips swept by a_i along n_i^p) is clipped to U_a, as the paper does for
double sets; unclipped it can reach outside the object, and area(P^p) over
area(U_ob^p) would no longer stay in [0, 1] as q2 requires.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import LineString, Point
from shapely.geometry.base import BaseGeometry

from fcgrasp import planar
from fcgrasp.frames import PlaneFrame, face_map, face_polygon
from fcgrasp.polyhedron import Polyhedron
from fcgrasp.position import Tolerances
from fcgrasp.selection import FaceSet


class GraspPlaneError(Exception):
    """The grasp plane of a set cannot be built (a rejection reason, not bad input)."""


@dataclass(frozen=True, eq=False)
class GraspPlane:
    """Π_p with the paper's entities, all 2-D in :attr:`frame` except the 3-D anchors."""

    frame: PlaneFrame
    height: float
    through_com: bool
    segments: tuple[LineString, LineString, LineString]
    normals: np.ndarray
    u_a: BaseGeometry
    c_ua: np.ndarray
    p_region: BaseGeometry
    c_ip: np.ndarray

    def lift(self, points_2d: np.ndarray) -> np.ndarray:
        """3-D points of Π_p from its 2-D coordinates."""
        return self.frame.lift(points_2d, self.height)


def build_grasp_plane(
    face_set: FaceSet, polyhedron: Polyhedron, security_distance: float, tol: Tolerances
) -> GraspPlane:
    """Π_p for an accepted set (§3.3, first bullets)."""
    result = face_set.position
    frame_s = result.frame_s
    n3 = face_set.faces[2].normal
    com_s = frame_s.project(polyhedron.center_of_mass)
    through_com = planar.contains_point(result.f_region, com_s, tol.length)
    if through_com:
        anchor = polyhedron.center_of_mass
    else:
        anchor = frame_s.lift(planar.centroid(result.f_region), polyhedron.center_of_mass @ n3)
    frame = PlaneFrame(x=frame_s.x, y=n3)
    height = float(frame.normal @ anchor)

    segments = tuple(
        _section(face, frame, height, security_distance, index, tol)
        for index, face in enumerate(face_set.faces)
    )
    normals = np.array([frame.project(face.normal) for face in face_set.faces])
    if (np.linalg.norm(normals, axis=1) < 1e-9).any():
        raise GraspPlaneError("3.3: a face normal is orthogonal to Π_p (n_i^p = 0)")
    u_a = shapely.union_all(segments).convex_hull
    if u_a.area <= tol.area:
        raise GraspPlaneError("3.3: U_a has no area (the segments a_i are collinear)")
    c_ua = planar.centroid(u_a)

    center = planar.centroid(u_a)
    if face_set.kind == "double-opposite-parallel":
        strip = planar.strip(segments[2], normals[2], center, tol.radius)
        p_region = u_a.intersection(strip) if strip is not None else shapely.Polygon()
    else:
        p_region = u_a
        for segment, direction in zip(segments, normals, strict=True):
            strip = planar.strip(segment, direction, center, tol.radius)
            p_region = p_region.intersection(strip) if strip is not None else shapely.Polygon()
    if p_region.is_empty or p_region.area <= tol.area:
        raise GraspPlaneError("3.3: P^p empty (the force lines cannot meet in Π_p)")
    return GraspPlane(
        frame=frame,
        height=height,
        through_com=through_com,
        segments=segments,
        normals=normals,
        u_a=u_a,
        c_ua=c_ua,
        p_region=p_region,
        c_ip=planar.centroid(p_region),
    )


def _section(face, frame: PlaneFrame, height: float, security: float, index: int, tol):
    """a_i: the longest piece of Π_p ∩ (A_i shrunk by the security distance), in Π_p coords."""
    polygon = face_polygon(face, security)
    if polygon.is_empty:
        raise GraspPlaneError(
            f"4: face {face.id} is narrower than twice the security distance ({security} m)"
        )
    # Face coordinates (a, b) lie on Π_p when g · (a, b) = height - normal · centroid.
    g = face.frame[:2] @ frame.normal
    if np.linalg.norm(g) < 1e-12:
        raise GraspPlaneError(f"3.3: face {face.id} is parallel to Π_p")
    value = height - float(frame.normal @ face.centroid)
    foot = g * value / (g @ g)
    along = np.array([-g[1], g[0]]) / np.linalg.norm(g)
    cut = polygon.intersection(LineString([foot - tol.radius * along, foot + tol.radius * along]))
    pieces = [piece for piece in getattr(cut, "geoms", [cut]) if isinstance(piece, LineString)]
    pieces = [piece for piece in pieces if piece.length > tol.length]
    if not pieces:
        raise GraspPlaneError(f"3.3: a_{index + 1} = Π_p ∩ A_{index + 1} is empty (face {face.id})")
    longest = max(pieces, key=lambda piece: piece.length)
    matrix, offset = face_map(face, frame)
    ends = np.asarray(longest.coords) @ matrix.T + offset
    return LineString(ends)


def point_on_segment(segment: LineString, point: np.ndarray, tol: float) -> bool:
    """Does the 2-D point lie on the segment (within ``tol``)?"""
    return segment.distance(Point(point)) <= tol
