"""Exact triangle meshes of simple solids, for the shipped objects and the tests.

Every solid stands on the table plane z = 0. Prisms are extrusions of a simple
polygon (convex or not) along +z; their face ids are the side faces in outline
order (side i joins outline vertices i and i+1), then the bottom, then the top.
"""

from __future__ import annotations

import numpy as np
import trimesh
from shapely.geometry import Polygon

from fcgrasp.errors import InputError


def prism(outline: np.ndarray, height: float) -> trimesh.Trimesh:
    """Extrude a simple 2-D polygon (counter-clockwise or not) from z = 0 to ``height``."""
    outline = np.asarray(outline, dtype=float)
    polygon = Polygon(outline)
    if not polygon.is_valid or polygon.area <= 0 or height <= 0:
        raise InputError("a prism needs a simple polygon outline and a positive height")
    if not polygon.exterior.is_ccw:
        outline = outline[::-1]
    n = len(outline)
    bottom = np.column_stack([outline, np.zeros(n)])
    top = np.column_stack([outline, np.full(n, height)])
    vertices = np.vstack([bottom, top])
    sides = []
    for i in range(n):
        j = (i + 1) % n
        sides += [[i, j, n + j], [i, n + j, n + i]]
    cap_vertices, cap_triangles = trimesh.creation.triangulate_polygon(Polygon(outline))
    cap = _reindex(cap_vertices, cap_triangles, outline)
    bottom_cap = cap[:, ::-1]
    top_cap = cap + n
    triangles = np.vstack([sides, bottom_cap, top_cap])
    return trimesh.Trimesh(vertices, triangles, process=False)


def box(size_x: float, size_y: float, size_z: float) -> trimesh.Trimesh:
    """A box centred on the z axis, standing on z = 0."""
    half_x, half_y = size_x / 2, size_y / 2
    outline = [[-half_x, -half_y], [half_x, -half_y], [half_x, half_y], [-half_x, half_y]]
    return prism(np.array(outline), size_z)


def regular_polygon(sides: int, circumradius: float) -> np.ndarray:
    """Vertices of a regular polygon centred at the origin, the first edge at the bottom."""
    start = -np.pi / 2 - np.pi / sides
    angles = start + 2 * np.pi * np.arange(sides) / sides
    return circumradius * np.column_stack([np.cos(angles), np.sin(angles)])


def wedge(length: float, depth: float, height: float) -> trimesh.Trimesh:
    """A right-angled wedge lying on its length x depth face, rising to ``height`` at x = 0.

    The triangular profile lies in the x-z plane and is extruded along y.
    """
    profile = prism(np.array([[0.0, 0.0], [length, 0.0], [0.0, height]]), depth)
    # Map (x, y, z) of the extrusion to (x, z, y): the extrusion axis becomes y.
    swap = np.array([[1, 0, 0], [0, 0, 1], [0, 1, 0]], dtype=float)
    vertices = profile.vertices @ swap.T
    vertices[:, 1] -= depth / 2
    # The swap is a reflection: reverse the winding to keep normals outward.
    return trimesh.Trimesh(vertices, profile.faces[:, ::-1], process=False)


def regular_tetrahedron(edge: float) -> trimesh.Trimesh:
    """A regular tetrahedron resting on a face, its apex on the z axis."""
    base = regular_polygon(3, edge / np.sqrt(3))
    apex_height = edge * np.sqrt(2.0 / 3.0)
    vertices = np.vstack([np.column_stack([base, np.zeros(3)]), [[0.0, 0.0, apex_height]]])
    triangles = np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]])
    return trimesh.Trimesh(vertices, triangles, process=False)


def _reindex(cap_vertices: np.ndarray, cap_triangles: np.ndarray, outline: np.ndarray):
    """Map a triangulation's vertex indices back to the outline's indices."""
    distance = np.linalg.norm(cap_vertices[:, None, :] - outline[None, :, :], axis=2)
    mapping = distance.argmin(axis=1)
    if not np.allclose(distance[np.arange(len(mapping)), mapping], 0, atol=1e-12):
        raise InputError("the cap triangulation added vertices to the outline")
    return mapping[np.asarray(cap_triangles)]
