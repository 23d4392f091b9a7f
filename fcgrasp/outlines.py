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


def without_slits(face: Face, tie: float) -> Face:
    """The face with its outline and holes cleaned of zero-width parts (module docstring)."""
    outer = _kept_corners(face.to_2d(face.vertices), tie)
    holes = [hole[_kept_corners(face.to_2d(hole), tie)] for hole in face.holes]
    holes = tuple(hole for hole in holes if len(hole) >= 3)
    same_holes = list(map(len, holes)) == list(map(len, face.holes))
    if len(outer) == len(face.vertices) and same_holes:
        return face
    return dataclasses.replace(face, vertices=face.vertices[outer], holes=holes)


def _kept_corners(ring: np.ndarray, tie: float) -> np.ndarray:
    """Indices of the corners of a closed 2-D ring (no repeated first corner) to keep."""
    if not _zero_width(ring, tie).any():
        return np.arange(len(ring))
    kept = list(range(len(ring)))
    while len(kept) >= 3:
        flags = _zero_width(ring[kept], tie)
        if not flags.any():
            break
        del kept[int(np.argmax(flags))]  # one at a time: each removal changes its neighbours
    return np.array(kept, dtype=int)


def _zero_width(ring: np.ndarray, tie: float) -> np.ndarray:
    """Corners within ``tie`` of the previous one, or where the ring turns back with its
    two edges closer than ``tie`` (the height of the corner's triangle over its longer edge)."""
    before = ring - np.roll(ring, 1, axis=0)
    after = np.roll(ring, -1, axis=0) - ring
    length_before = np.hypot(before[:, 0], before[:, 1])
    length_after = np.hypot(after[:, 0], after[:, 1])
    turn = before[:, 0] * after[:, 1] - before[:, 1] * after[:, 0]
    longer = np.maximum(np.maximum(length_before, length_after), tie)
    back = np.einsum("ij,ij->i", before, after) < 0
    return (length_before <= tie) | (back & (np.abs(turn) <= tie * longer))
