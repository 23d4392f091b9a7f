"""Planar patches: a tessellated surface approximated by a polyhedron the planner can handle.

A scanned, decomposed or curved mesh has hundreds of faces a few millimetres
wide, and the paper's method is cubic in the number of faces. Adjacent planar
faces (:func:`fcgrasp.faces.group_faces`) are merged into patches whose
triangle normals all stay within δ of the patch normal and whose corners all
stay within h of the patch plane (:func:`merge_patches`). The planner plans on
the patches with the friction angle reduced by the largest spread
(:func:`reduced_mu`), then maps each contact onto the true surface
(:func:`surface_contact`), where the independent closure test checks it with the
true normal and the true μ (docs/polyhedron.md, "Planar patches").

Why the reduced cone is safe: a force within atan(μ') = atan(μ) − δ of the
patch normal is within atan(μ) of every normal that lies within δ of the patch
normal (the angle between two directions obeys the triangle inequality on the
sphere), so a set the planner accepts with μ' on the patches is accepted by
the true normals at μ. The true contact also moves by up to h along the patch
normal, which the closure test on the true contacts accounts for.

A patch keeps its exact faces whole, and an exact face that merges with no
other stays as :func:`~fcgrasp.faces.build_faces` makes it: a polyhedron
whose adjacent faces all meet at more than δ keeps its faces, ids and
planning. δ = 0 turns the approximation off; by default it is on only for
meshes of more than :data:`AUTO_PATCH_FACES` exact faces.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from fcgrasp.tolerances import object_diameter

if TYPE_CHECKING:
    import trimesh

DEFAULT_PATCH_ANGLE = np.radians(10.0)
"""δ (radians): the largest angle between a patch's triangle normals and its normal."""

AUTO_PATCH_FACES = 64
"""With the default δ (``patch_angle=None``), a mesh of more exact faces than this is merged
into patches, and one of fewer keeps its exact faces: the approximation costs friction
(μ' < μ), which a few-face polyhedron, cheap to plan exactly, need not pay."""

DEFAULT_PATCH_FLATNESS = 1e-2
"""h as a fraction of the object's size (its diameter, :func:`fcgrasp.tolerances.object_diameter`,
so that h does not change as the object turns): how far a patch's corners may lie off its plane."""

SLIVER = 1e-6
"""A triangle lower than this (of the size) over its longest edge has no reliable normal."""


def merge_patches(
    mesh: trimesh.Trimesh, face_labels: np.ndarray, angle: float, distance: float
) -> np.ndarray:
    """Patch labels of the triangles, numbered by first triangle as face labels are.

    Greedy region growing over the exact faces: seeds in order of decreasing
    area (ties by first triangle), each taking, breadth first, every adjacent
    face that keeps the grown patch within ``angle`` and ``distance`` of its
    area-weighted plane. Faces made only of slivers (:data:`SLIVER`) join an
    adjacent patch afterwards and do not count in its spread.
    """
    count = int(face_labels.max()) + 1
    if angle <= 0 or count == 1:
        return face_labels
    units = _Units(mesh, face_labels, count)
    patch_of = np.full(count, -1)
    cos_limit = np.cos(angle)
    for seed in units.seed_order():
        if patch_of[seed] >= 0:
            continue
        members = _grow(seed, units, patch_of, cos_limit, distance)
        patch_of[members] = seed
    _absorb_slivers(units, patch_of)
    labels = patch_of[face_labels]
    _, first, inverse = np.unique(labels, return_index=True, return_inverse=True)
    rank = np.empty(len(first), dtype=int)
    rank[np.argsort(first)] = np.arange(len(first))
    return rank[inverse]


def spread(normals: np.ndarray, patch_normal: np.ndarray) -> float:
    """The largest angle (radians) between triangle normals and their patch's normal.

    ``normals`` (the patch's triangles without slivers) and ``patch_normal`` point
    the same way.
    """
    if not len(normals):
        return 0.0
    return float(np.arccos(np.clip(normals @ patch_normal, -1.0, 1.0).min()))


def is_sliver(mesh: trimesh.Trimesh) -> np.ndarray:
    """Triangles lower than :data:`SLIVER` of the mesh's size over their longest edge."""
    size = object_diameter(mesh.vertices)
    corners = np.asarray(mesh.triangles)
    longest = np.linalg.norm(corners - np.roll(corners, 1, axis=1), axis=2).max(axis=1)
    return 2 * np.asarray(mesh.area_faces) <= SLIVER * size * longest


def reduced_mu(mu: float, angle: float) -> float:
    """μ' = tan(atan μ − δ): the friction cone shrunk by the patches' spread (0 if none left)."""
    if angle <= 0:
        return mu
    return float(np.tan(max(np.arctan(mu) - angle, 0.0)))


def surface_contact(
    triangles: np.ndarray, inward_normal: np.ndarray, point: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The true contact of a point on a patch: the point moved along the patch normal onto
    the patch's triangle below it, and that triangle's inward normal.

    ``triangles`` (t, 3, 3) are the patch's triangles, wound outward. The patch's
    polygon is the union of their projections, so some triangle lies under every
    point of it; at a shared edge the triangle of least index is taken, and
    outside every triangle (rounding) the nearest one in projection.
    """
    outward = -np.asarray(inward_normal, dtype=float)
    edges_1 = triangles[:, 1] - triangles[:, 0]
    edges_2 = triangles[:, 2] - triangles[:, 0]
    normals = np.cross(edges_1, edges_2)
    areas = np.linalg.norm(normals, axis=1)
    usable = areas > 0
    unit = np.zeros_like(normals)
    unit[usable] = normals[usable] / areas[usable, None]
    weights = _barycentric_along(triangles, edges_1, edges_2, outward, point)
    inside = usable & (weights.min(axis=1) >= -1e-9) & (np.abs(unit @ outward) > 1e-9)
    if inside.any():
        index = int(np.flatnonzero(inside)[0])
    else:
        index = int(np.argmin(np.where(usable, -weights.min(axis=1), np.inf)))
    corner = triangles[index, 0]
    along = (unit[index] @ (corner - point)) / (unit[index] @ outward)
    return point + along * outward, -unit[index]


def _barycentric_along(triangles, edges_1, edges_2, direction, point) -> np.ndarray:
    """Barycentric weights of ``point`` projected along ``direction`` into each triangle."""
    frame_u = edges_1 - np.outer(edges_1 @ direction, direction)
    frame_v = edges_2 - np.outer(edges_2 @ direction, direction)
    offset = point - triangles[:, 0]
    offset = offset - np.outer(offset @ direction, direction)
    uu = np.einsum("ij,ij->i", frame_u, frame_u)
    uv = np.einsum("ij,ij->i", frame_u, frame_v)
    vv = np.einsum("ij,ij->i", frame_v, frame_v)
    wu = np.einsum("ij,ij->i", offset, frame_u)
    wv = np.einsum("ij,ij->i", offset, frame_v)
    det = uu * vv - uv * uv
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(det > 0, (vv * wu - uv * wv) / det, -np.inf)
        t = np.where(det > 0, (uu * wv - uv * wu) / det, -np.inf)
    return np.stack([1 - s - t, s, t], axis=1)


class _Units:
    """The exact faces as units of growth: triangle normals, corners, areas, neighbours."""

    def __init__(self, mesh: trimesh.Trimesh, labels: np.ndarray, count: int) -> None:
        areas = np.asarray(mesh.area_faces)
        sliver = is_sliver(mesh)
        order = np.argsort(labels, kind="stable")
        bounds = np.cumsum(np.bincount(labels, minlength=count))[:-1]
        self.triangles = np.split(order, bounds)
        self.normals = np.asarray(mesh.face_normals)
        self.areas = areas
        self.solid = ~sliver
        self.vertices = np.asarray(mesh.vertices)
        self.corners = [np.unique(mesh.faces[t]) for t in self.triangles]
        self.area = np.bincount(labels, weights=areas * self.solid, minlength=count)
        weighted = np.zeros((count, 3))
        np.add.at(
            weighted, labels, np.asarray(mesh.triangles_center) * (areas * self.solid)[:, None]
        )
        self.moment = weighted
        outward = np.zeros((count, 3))
        np.add.at(outward, labels, self.normals * (areas * self.solid)[:, None])
        self.outward = outward
        self.all_sliver = ~np.bincount(labels, weights=self.solid, minlength=count).astype(bool)
        self.first = np.array([t.min() for t in self.triangles])
        pairs = np.unique(np.sort(labels[mesh.face_adjacency], axis=1), axis=0)
        pairs = pairs[pairs[:, 0] != pairs[:, 1]]
        self.neighbours: list[list[int]] = [[] for _ in range(count)]
        for a, b in pairs.tolist():
            self.neighbours[a].append(b)
            self.neighbours[b].append(a)

    def seed_order(self) -> list[int]:
        """Faces with area, largest first (ties by first triangle); slivers are never seeds."""
        keys = np.lexsort((self.first, -self.area))
        return [int(k) for k in keys if not self.all_sliver[k]]


def _grow(seed: int, units: _Units, patch_of: np.ndarray, cos_limit: float, distance: float):
    """The faces of the patch grown from ``seed`` (breadth first, faces in id order)."""
    members = [seed]
    outward, moment, area = units.outward[seed].copy(), units.moment[seed].copy(), units.area[seed]
    solid = units.triangles[seed][units.solid[units.triangles[seed]]]
    normals = units.normals[solid]
    corners = units.vertices[units.corners[seed]]
    queue = sorted(units.neighbours[seed])
    tried: set[int] = set()
    while queue:
        candidate = queue.pop(0)
        if patch_of[candidate] >= 0 or candidate in members or units.all_sliver[candidate]:
            continue
        key = (candidate, len(members))
        if key in tried:
            continue
        tried.add(key)
        new_outward = outward + units.outward[candidate]
        normal = new_outward / np.linalg.norm(new_outward)
        new_area = area + units.area[candidate]
        centre = (moment + units.moment[candidate]) / new_area
        extra = units.triangles[candidate][units.solid[units.triangles[candidate]]]
        new_normals = np.vstack([normals, units.normals[extra]])
        new_corners = np.vstack([corners, units.vertices[units.corners[candidate]]])
        if (new_normals @ normal).min() < cos_limit:
            continue
        if np.abs((new_corners - centre) @ normal).max() > distance:
            continue
        members.append(candidate)
        outward, moment, area = new_outward, moment + units.moment[candidate], new_area
        normals, corners = new_normals, new_corners
        queue.extend(sorted(n for n in units.neighbours[candidate] if patch_of[n] < 0))
    return members


def _absorb_slivers(units: _Units, patch_of: np.ndarray) -> None:
    """Give each sliver-only face the patch of an adjacent face (least patch id first)."""
    pending = [k for k in range(len(patch_of)) if patch_of[k] < 0]
    while pending:
        left = []
        for k in pending:
            taken = sorted(patch_of[n] for n in units.neighbours[k] if patch_of[n] >= 0)
            if taken:
                patch_of[k] = taken[0]
            else:
                left.append(k)
        if len(left) == len(pending):  # an island of slivers: a patch of its own
            patch_of[left[0]] = left[0]
            left = left[1:]
        pending = left
