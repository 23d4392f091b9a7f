"""Face outlines without their zero-width parts: spikes and slits a union leaves behind.

A mesh of touching pieces joined into one solid (:mod:`fcgrasp.pieces`) can leave a face
whose outline runs out along a line and straight back (a hair, 0.1 mm on random_urdfs
002), or a hole of no area (a slit: three corners, two of them the same point, on 000
and 002). They enclose no area, but the security distance's mitred inset
(:func:`fcgrasp.frames.face_polygon`) turns at such a corner by 180°, and float noise
decides to which side: after a rigid motion the inset slit cut a face in two, or not
(issue 19, part 2). A ring loses every corner where it turns back and its two edges are
closer than ``tie`` (:data:`fcgrasp.tolerances.TIE` of the object's size), and every
corner within ``tie`` of the one before; a hole left with fewer than 3 corners is
dropped. The face's triangles, area and centroid are kept: what is removed has no area.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from fcgrasp.polyhedron import Face


def without_slits(faces: tuple[Face, ...], tie: float) -> tuple[Face, ...]:
    """The faces, each cleaned of zero-width parts (module docstring).

    One vectorised pass over every ring (in its face's plane) finds the faces that have
    any; only those are cleaned corner by corner.
    """
    rings = [ring for face in faces for ring in (face.vertices, *face.holes)]
    if not rings:
        return tuple(faces)
    owners = np.repeat(np.arange(len(faces)), [1 + len(face.holes) for face in faces])
    sizes = np.array([len(ring) for ring in rings])
    ends = np.cumsum(sizes)
    starts = ends - sizes
    ring_of = np.repeat(np.arange(len(rings)), sizes)
    index = np.arange(len(ring_of))
    previous = np.where(index == starts[ring_of], ends[ring_of] - 1, index - 1)
    following = np.where(index == ends[ring_of] - 1, starts[ring_of], index + 1)
    face_of = owners[ring_of]
    normals = np.array([face.normal for face in faces])
    u = np.cross(np.eye(3)[np.argmin(np.abs(normals), axis=1)], normals)  # any in-plane axes
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    v = np.cross(normals, u)
    points = np.concatenate(rings)
    planar = np.column_stack([np.einsum("ij,ij->i", points, u[face_of]),
                              np.einsum("ij,ij->i", points, v[face_of])])  # fmt: skip
    flags = _zero_width(planar, previous, following, tie)
    cleaned = list(faces)
    for face in np.unique(owners[ring_of[flags]]).tolist():
        cleaned[face] = _face_without_slits(faces[face], tie)
    return tuple(cleaned)


def _face_without_slits(face: Face, tie: float) -> Face:
    """The face with its outline and holes cleaned of zero-width parts."""
    outer = _kept_corners(face.to_2d(face.vertices), tie)
    holes = [hole[_kept_corners(face.to_2d(hole), tie)] for hole in face.holes]
    holes = tuple(hole for hole in holes if len(hole) >= 3)
    same_holes = list(map(len, holes)) == list(map(len, face.holes))
    if len(outer) == len(face.vertices) and same_holes:
        return face
    return dataclasses.replace(face, vertices=face.vertices[outer], holes=holes)


def _kept_corners(ring: np.ndarray, tie: float) -> np.ndarray:
    """Indices of the corners of a closed 2-D ring (no repeated first corner) to keep."""
    kept = list(range(len(ring)))
    while len(kept) >= 3:
        count = len(kept)
        flags = _zero_width(ring[kept], np.arange(-1, count - 1) % count,
                            np.arange(1, count + 1) % count, tie)  # fmt: skip
        if not flags.any():
            break
        del kept[int(np.argmax(flags))]  # one at a time: each removal changes its neighbours
    return np.array(kept, dtype=int)


def _zero_width(points: np.ndarray, previous: np.ndarray, following: np.ndarray, tie: float):
    """Corners within ``tie`` of the previous one, or where the ring turns back with its
    two edges closer than ``tie`` (the height of the corner's triangle over its longer edge).

    ``previous`` and ``following``: each corner's neighbours' indices in ``points`` (2-D).
    """
    before = points - points[previous]
    after = points[following] - points
    length_before = np.hypot(before[:, 0], before[:, 1])
    length_after = np.hypot(after[:, 0], after[:, 1])
    turn = before[:, 0] * after[:, 1] - before[:, 1] * after[:, 0]
    longer = np.maximum(np.maximum(length_before, length_after), tie)
    back = np.einsum("ij,ij->i", before, after) < 0
    return (length_before <= tie) | (back & (np.abs(turn) <= tie * longer))
