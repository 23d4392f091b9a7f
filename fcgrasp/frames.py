"""Auxiliary planes (Π_s, Π_l, Π_p) and the projections between them and the faces.

An auxiliary plane is given by two orthonormal 3-D axes; its 2-D coordinates
of a point p are (p · x, p · y) (the plane's position along its normal does
not matter for orthogonal projections). A region *on a face* lives in the
face's own 2-D frame (:attr:`Face.frame`); :class:`FaceMap` takes it to a plane
and back, :func:`project_pieces` takes the faces' convex pieces to a plane,
and :func:`project_face` gives a face's projection as a shapely region.
:func:`thumb_plane` is §3.1-§3.2's plane Π_s parallel to A3.
:func:`face_polygon` and :func:`face_rings` give the face (optionally shrunk
by the security distance) for §3.3's sections.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

from fcgrasp import convex, planar
from fcgrasp.polyhedron import Face, cross
from fcgrasp.tolerances import TIE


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
    normal = np.asarray(normal, dtype=float)
    normal = normal / math.sqrt(normal @ normal)
    x = np.asarray(x, dtype=float) - (np.asarray(x) @ normal) * normal
    x /= math.sqrt(x @ x)
    return PlaneFrame(x=x, y=cross(normal, x))


def thumb_plane(n3: np.ndarray, x: np.ndarray | None) -> PlaneFrame:
    """Π_s: the plane parallel to A3, with x axis ``x`` (any axis when None)."""
    return frame_from_x(np.eye(3)[int(np.argmin(np.abs(n3)))] if x is None else x, n3)


@lru_cache(maxsize=4096)
def face_polygon(face: Face, shrink: float = 0.0) -> Polygon:
    """The face as a shapely polygon (with holes) in its own 2-D frame, optionally shrunk.

    Cached per face object (faces are immutable and hash by identity).
    """
    polygon = Polygon(face.to_2d(face.vertices), [face.to_2d(hole) for hole in face.holes])
    return polygon.buffer(-shrink, join_style="mitre") if shrink > 0 else polygon


@lru_cache(maxsize=4096)
def face_rings(face: Face, shrink: float = 0.0) -> tuple[list[tuple[float, float]], ...]:
    """The closed boundary rings of :func:`face_polygon` as point lists; () when it is empty.

    A convex face is shrunk by :func:`convex.inset`, the same mitred polygon
    without a shapely buffer.
    """
    if len(face.convex_pieces) == 1:
        ring = convex.inset(face.convex_pieces[0], shrink) if shrink > 0 else face.convex_pieces[0]
        area = convex.area(ring) if ring else 0.0
        return (ring + ring[:1],) if area > 0 else ()
    return tuple(
        list(ring.coords)
        for polygon in getattr(face_polygon(face, shrink), "geoms", [face_polygon(face, shrink)])
        if not polygon.is_empty
        for ring in (polygon.exterior, *polygon.interiors)
    )


@dataclass(frozen=True)
class FaceMap:
    """The orthogonal projection of a face on a plane, q = M a + t, in plain floats.

    ``a`` are the face's 2-D coordinates (:attr:`Face.frame`), ``q`` the
    plane's; the :mod:`fcgrasp.convex` kernel applies it to polygons.
    """

    m00: float
    m01: float
    m10: float
    m11: float
    t0: float
    t1: float

    @classmethod
    def of(cls, face: Face, frame: PlaneFrame) -> FaceMap:
        (m00, m01, t0), (m10, m11, t1) = (frame.axes @ face.affine).tolist()
        return cls(m00, m01, m10, m11, t0, t1)

    @classmethod
    def between(cls, source: Face, target: Face) -> FaceMap:
        """The projection of ``source``'s plane on ``target``'s, in both faces' own coordinates."""
        (m00, m01, t0), (m10, m11, t1) = (target.frame[:2] @ source.affine).tolist()
        c0, c1 = (target.frame[:2] @ target.centroid).tolist()
        return cls(m00, m01, m10, m11, t0 - c0, t1 - c1)

    def apply(self, polygon: convex.Polygon) -> convex.Polygon:
        """The polygon's image on the plane."""
        m00, m01, m10, m11, t0, t1 = self.m00, self.m01, self.m10, self.m11, self.t0, self.t1
        return [(m00 * a + m01 * b + t0, m10 * a + m11 * b + t1) for a, b in polygon]

    def linear(self, axis) -> tuple[tuple[float, float], float]:
        """(g, b) with ``axis · q = g · a + b``: a plane coordinate as a function on the face."""
        x, y = float(axis[0]), float(axis[1])
        return (x * self.m00 + y * self.m10, x * self.m01 + y * self.m11), x * self.t0 + y * self.t1

    @property
    def determinant(self) -> float:
        return self.m00 * self.m11 - self.m01 * self.m10

    @property
    def edge_on(self) -> bool:
        """Is the face seen edge-on (its projection a segment, the map not invertible)?

        The determinant is the cosine between the face and the plane (the ratio of the
        areas): within :data:`~fcgrasp.tolerances.TIE` of 0, float32 noise of the normal.
        """
        scale = max(abs(self.m00), abs(self.m01), abs(self.m10), abs(self.m11))
        return abs(self.determinant) <= TIE * scale**2

    def inverse(self) -> FaceMap:
        """The map back from the plane to the face (not for an edge-on face)."""
        d = self.determinant
        i00, i01, i10, i11 = self.m11 / d, -self.m01 / d, -self.m10 / d, self.m00 / d
        return FaceMap(
            i00, i01, i10, i11, -(i00 * self.t0 + i01 * self.t1), -(i10 * self.t0 + i11 * self.t1)
        )

    def widest_axis(self) -> tuple[float, float]:
        """The unit image direction of the face axis that the map shrinks least (edge-on faces)."""
        first, second = math.hypot(self.m00, self.m10), math.hypot(self.m01, self.m11)
        if first >= second:
            return self.m00 / first, self.m10 / first
        return self.m01 / second, self.m11 / second


def project_pieces(faces, frame: PlaneFrame, maps=None) -> tuple[list[convex.Polygon], ...]:
    """The faces' convex pieces projected on a plane (flat pieces for an edge-on face)."""
    maps = maps or [FaceMap.of(face, frame) for face in faces]
    return tuple(
        [face_map.apply(piece) for piece in face.convex_pieces]
        for face, face_map in zip(faces, maps, strict=True)
    )


def projected_box(face: Face, face_map: FaceMap) -> tuple[float, float, float, float]:
    """The bounding box (x0, y0, x1, y1) of the face's pieces projected by ``face_map``.

    Without projecting them: the same floats as the box of :func:`project_pieces`'s
    points, since rounding is monotonic (the smallest ``m a + t`` is the smallest ``m a``
    plus t), and most sets are rejected on their boxes (§3.1's nesting, step 1.1's
    T^s_123) before their pieces are needed.
    """
    m00, m01, m10, m11 = face_map.m00, face_map.m01, face_map.m10, face_map.m11
    xs = [m00 * a + m01 * b for a, b in face.piece_vertices]
    ys = [m10 * a + m11 * b for a, b in face.piece_vertices]
    return (
        min(xs) + face_map.t0,
        min(ys) + face_map.t1,
        max(xs) + face_map.t0,
        max(ys) + face_map.t1,
    )


def maps_and_boxes(faces, frame: PlaneFrame) -> tuple[list[FaceMap], list[tuple]]:
    """The faces' projections on a plane and their bounding boxes (:func:`projected_box`):
    what §3.1's nesting test and §3.2's first steps read before any piece is projected."""
    maps = [FaceMap.of(face, frame) for face in faces]
    return maps, [projected_box(face, face_map) for face, face_map in zip(faces, maps, strict=True)]


def project_face(face: Face, frame: PlaneFrame, tol: float) -> BaseGeometry:
    """A_i^J: the face projected on an auxiliary plane (a segment when seen edge-on)."""
    outer = frame.project(face.vertices)
    holes = [frame.project(hole) for hole in face.holes]
    return planar.as_region(outer, holes, tol)
