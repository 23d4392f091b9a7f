"""Auxiliary planes (Π_s, Π_l, Π_p) and the projections between them and the faces.

An auxiliary plane is given by two orthonormal 3-D axes; its 2-D coordinates
of a point p are (p · x, p · y) (the plane's position along its normal does
not matter for orthogonal projections). A region *on a face* is a shapely
geometry in the face's own 2-D frame (:attr:`Face.frame`); the maps below take
such regions to a plane and back. "The projection of a region of Π on A_i
with direction normal to Π" (§3.2 steps 1.2, 2.3) is the part of the face
whose orthogonal projection falls in that region: :func:`face_preimage`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon
from shapely.geometry.base import BaseGeometry

from fcgrasp import planar
from fcgrasp.polyhedron import Face


@dataclass(frozen=True, eq=False)
class PlaneFrame:
    """A plane through the origin with orthonormal in-plane axes ``x`` and ``y``."""

    x: np.ndarray
    y: np.ndarray

    @cached_property
    def normal(self) -> np.ndarray:
        return np.cross(self.x, self.y)

    def project(self, points: np.ndarray) -> np.ndarray:
        """2-D coordinates of 3-D points (or directions)."""
        return np.asarray(points, dtype=float) @ np.array([self.x, self.y]).T

    def lift(self, points_2d: np.ndarray, height: float = 0.0) -> np.ndarray:
        """3-D points of the plane ``normal · p = height`` from 2-D coordinates."""
        points_2d = np.asarray(points_2d, dtype=float)
        return points_2d @ np.array([self.x, self.y]) + height * self.normal


def frame_from_x(x: np.ndarray, normal: np.ndarray) -> PlaneFrame:
    """The plane with the given normal whose x axis is ``x`` projected on it."""
    normal = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
    x = np.asarray(x, dtype=float) - (np.asarray(x) @ normal) * normal
    x /= np.linalg.norm(x)
    return PlaneFrame(x=x, y=np.cross(normal, x))


def face_polygon(face: Face) -> Polygon:
    """The face as a shapely polygon (with holes) in its own 2-D frame."""
    return Polygon(face.to_2d(face.vertices), [face.to_2d(hole) for hole in face.holes])


def face_map(face: Face, frame: PlaneFrame) -> tuple[np.ndarray, np.ndarray]:
    """The affine map (M, t), q = M a + t, from face coordinates a to plane coordinates q."""
    matrix = frame.project(face.frame[:2]).T  # columns: images of the face axes u, v
    return matrix, frame.project(face.centroid)


def to_plane(face: Face, region: BaseGeometry, frame: PlaneFrame, tol: float) -> BaseGeometry:
    """The orthogonal projection on ``frame`` of a region of a face (degenerate-safe)."""
    if region.is_empty:
        return region
    matrix, offset = face_map(face, frame)
    mapped = shapely.affinity.affine_transform(region, [*matrix.ravel(), *offset])
    if isinstance(mapped, Polygon | shapely.MultiPolygon) and mapped.area <= tol:
        return shapely.MultiPoint(planar.coordinates(mapped)).convex_hull
    return mapped if mapped.is_valid else shapely.make_valid(mapped)


def project_face(face: Face, frame: PlaneFrame, tol: float) -> BaseGeometry:
    """A_i^J: the face projected on an auxiliary plane (a segment when seen edge-on)."""
    outer = frame.project(face.vertices)
    holes = [frame.project(hole) for hole in face.holes]
    return planar.as_region(outer, holes, tol)


def face_preimage(
    face: Face, region: BaseGeometry, convex_region: Polygon, frame: PlaneFrame, radius: float
) -> BaseGeometry:
    """The part of ``region`` (face coordinates) that projects into a convex plane region."""
    matrix, offset = face_map(face, frame)
    result = region
    for w, h in planar.convex_half_planes(convex_region):
        g = w @ matrix
        bound = h - w @ offset
        if np.linalg.norm(g) <= 1e-12 * np.linalg.norm(w):
            if bound < 0:
                return Polygon()
            continue
        result = result.intersection(planar.half_plane(g, bound, np.zeros(2), radius))
        if result.is_empty:
            return result
    return result


def face_band(
    face: Face,
    region: BaseGeometry,
    frame: PlaneFrame,
    axis: np.ndarray,
    interval: tuple[float, float],
    radius: float,
) -> BaseGeometry:
    """The part of a face region whose projection q satisfies lo <= q · axis <= hi."""
    matrix, offset = face_map(face, frame)
    g = np.asarray(axis, dtype=float) @ matrix
    base = float(np.asarray(axis) @ offset)
    lo, hi = interval[0] - base, interval[1] - base
    if np.linalg.norm(g) <= 1e-12:
        return region if lo <= 0 <= hi else Polygon()
    region = region.intersection(planar.half_plane(g, hi, np.zeros(2), radius))
    return region.intersection(planar.half_plane(-g, -lo, np.zeros(2), radius))


def face_line(
    face: Face,
    region: BaseGeometry,
    frame: PlaneFrame,
    point: np.ndarray,
    direction: np.ndarray,
    radius: float,
) -> BaseGeometry:
    """The part of a face region whose projection lies on a line of the plane."""
    matrix, offset = face_map(face, frame)
    normal = planar.perpendicular(direction)
    g = normal @ matrix
    value = float(normal @ (np.asarray(point) - offset))
    if np.linalg.norm(g) <= 1e-12:
        return region if abs(value) <= 1e-12 else LineString()
    foot = g * value / (g @ g)
    along = np.array([-g[1], g[0]]) / np.linalg.norm(g)
    return region.intersection(LineString([foot - radius * along, foot + radius * along]))
