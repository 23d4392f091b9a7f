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
from functools import cached_property, lru_cache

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
        return cross(self.x, self.y)

    @cached_property
    def axes(self) -> np.ndarray:
        """The (2, 3) matrix of the in-plane axes x and y."""
        return np.array([self.x, self.y])

    def project(self, points: np.ndarray) -> np.ndarray:
        """2-D coordinates of 3-D points (or directions)."""
        return np.asarray(points, dtype=float) @ self.axes.T

    def lift(self, points_2d: np.ndarray, height: float = 0.0) -> np.ndarray:
        """3-D points of the plane ``normal · p = height`` from 2-D coordinates."""
        points_2d = np.asarray(points_2d, dtype=float)
        return points_2d @ self.axes + height * self.normal


def frame_from_x(x: np.ndarray, normal: np.ndarray) -> PlaneFrame:
    """The plane with the given normal whose x axis is ``x`` projected on it."""
    normal = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
    x = np.asarray(x, dtype=float) - (np.asarray(x) @ normal) * normal
    x /= np.linalg.norm(x)
    return PlaneFrame(x=x, y=cross(normal, x))


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The cross product of two 3-vectors (np.cross is slow on single vectors)."""
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


@lru_cache(maxsize=4096)
def face_polygon(face: Face, shrink: float = 0.0) -> Polygon:
    """The face as a shapely polygon (with holes) in its own 2-D frame, optionally shrunk.

    Cached per face object (faces are immutable and hash by identity).
    """
    polygon = Polygon(face.to_2d(face.vertices), [face.to_2d(hole) for hole in face.holes])
    return polygon.buffer(-shrink, join_style="mitre") if shrink > 0 else polygon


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
    return mapped  # an invertible affine image of a valid region is valid


def project_face(face: Face, frame: PlaneFrame, tol: float) -> BaseGeometry:
    """A_i^J: the face projected on an auxiliary plane (a segment when seen edge-on)."""
    outer = frame.project(face.vertices)
    holes = [frame.project(hole) for hole in face.holes]
    return planar.as_region(outer, holes, tol)


def face_preimage(
    face: Face, region: BaseGeometry, convex_region: Polygon, frame: PlaneFrame, radius: float
) -> BaseGeometry:
    """The part of ``region`` (face coordinates) that projects into a convex plane region.

    When the face is not seen edge-on the projection is invertible and the
    preimage is the region mapped back; edge-on, the face projects on a line
    and the preimage is the band of face points whose image lies in the
    chord of that line through the region.
    """
    matrix, offset = face_map(face, frame)
    determinant = float(np.linalg.det(matrix))
    if abs(determinant) > 1e-9 * float(np.abs(matrix).max()) ** 2:
        inverse = np.linalg.inv(matrix)
        shift = -inverse @ offset
        back = shapely.affinity.affine_transform(convex_region, [*inverse.ravel(), *shift])
        return region.intersection(back)
    column = matrix[:, int(np.argmax(np.linalg.norm(matrix, axis=0)))]
    direction = column / np.linalg.norm(column)
    chord = convex_region.intersection(planar.line(offset, direction, radius))
    if chord.is_empty:
        return Polygon()
    values = (planar.coordinates(chord) - offset) @ direction
    return face_band_in_face(region, matrix.T @ direction, (values.min(), values.max()), radius)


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
    base = float(np.asarray(axis) @ offset)
    gradient = matrix.T @ np.asarray(axis, dtype=float)
    return face_band_in_face(region, gradient, (interval[0] - base, interval[1] - base), radius)


def face_band_in_face(
    region: BaseGeometry, gradient: np.ndarray, interval: tuple[float, float], radius: float
) -> BaseGeometry:
    """The part of a face region where lo <= gradient · a <= hi (face coordinates a)."""
    lo, hi = interval
    scale = float(np.linalg.norm(gradient))
    if scale <= 1e-12:
        return region if lo <= 0 <= hi else Polygon()
    axis = gradient / scale
    return region.intersection(planar.band(lo / scale, hi / scale, axis, np.zeros(2), radius))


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
