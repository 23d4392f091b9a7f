"""Grouping adjacent coplanar triangles into planar faces.

Two triangles that share an edge belong to the same face when the angle
between their normals is below a tolerance; a face is a connected component
of that relation, regrown from seeds where it bends beyond the tolerance.
Everything is vectorised over triangles and edges; only the regrowing and the
boundary chaining of faces made of several triangles run in Python.
"""

from __future__ import annotations

from collections import deque
from typing import TYPE_CHECKING

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from fcgrasp.patches import is_sliver, spread
from fcgrasp.polyhedron import Face

if TYPE_CHECKING:  # the meshes come from fcgrasp.loading, which imports trimesh
    import trimesh

DEFAULT_ANGLE_TOLERANCE = np.radians(0.01)
"""Default coplanarity tolerance (radians): exact CAD-style meshes need no more."""

FLAT_SPREAD = 1e-9
"""A face whose triangle normals all lie within this angle (radians) of its normal is flat:
its spread is 0 (float rounding of exactly coplanar triangles stays near 1e-15)."""


def group_faces(mesh: trimesh.Trimesh, angle_tolerance: float) -> np.ndarray:
    """Label each triangle with its planar face id, numbered by first triangle index.

    Adjacent triangles whose normals differ by less than the tolerance are
    joined. Joining is transitive, so a group can bend far more than the
    tolerance (a tessellated cylinder's wall joins all the way round); such a
    group is regrown from seeds (:func:`_regrow`). Every face then keeps its
    triangles' normals within the tolerance of its first triangle's normal.
    """
    n = len(mesh.faces)
    normals = np.asarray(mesh.face_normals)
    joined = mesh.face_adjacency[mesh.face_adjacency_angles < angle_tolerance]
    graph = coo_matrix((np.ones(len(joined)), (joined[:, 0], joined[:, 1])), shape=(n, n))
    _, labels = connected_components(graph, directed=False)
    first = np.full(labels.max() + 1, n)
    np.minimum.at(first, labels, np.arange(n))
    bent = np.einsum("ij,ij->i", normals, normals[first[labels]]) <= np.cos(angle_tolerance)
    bent &= np.bincount(labels)[labels] > 1  # a lone triangle is flat (its dot may round to 1)
    if bent.any():
        labels = _regrow(labels, np.isin(labels, labels[bent]), joined, normals, angle_tolerance)
    _, first, inverse = np.unique(labels, return_index=True, return_inverse=True)
    rank = np.empty(len(first), dtype=int)
    rank[np.argsort(first)] = np.arange(len(first))
    return rank[inverse]


def _regrow(labels, regrown, joined, normals, angle_tolerance) -> np.ndarray:
    """New labels for the ``regrown`` triangles: faces grown from seeds in triangle order.

    A face starts at the lowest-numbered triangle not yet in a face and takes,
    breadth first across joined edges, every neighbour whose normal is within
    the tolerance of the seed's.
    """
    labels = labels.copy()
    neighbours: dict[int, list[int]] = {}
    for a, b in joined[regrown[joined[:, 0]]].tolist():
        neighbours.setdefault(a, []).append(b)
        neighbours.setdefault(b, []).append(a)
    limit = np.cos(angle_tolerance)
    next_label = int(labels.max()) + 1
    unassigned = set(np.flatnonzero(regrown).tolist())
    for seed in sorted(unassigned):
        if seed not in unassigned:
            continue
        unassigned.discard(seed)
        labels[seed] = next_label
        queue = deque([seed])
        while queue:
            for other in neighbours.get(queue.popleft(), ()):
                if other in unassigned and normals[other] @ normals[seed] > limit:
                    unassigned.discard(other)
                    labels[other] = next_label
                    queue.append(other)
        next_label += 1
    return labels


def build_faces(mesh: trimesh.Trimesh, labels: np.ndarray) -> tuple[Face, ...]:
    """The :class:`Face` objects of a labelled mesh (outward-wound triangles)."""
    count = int(labels.max()) + 1
    vertices = np.asarray(mesh.vertices).view(np.ndarray)  # plain arrays: no cache tracking
    corners = np.asarray(mesh.faces).view(np.ndarray)
    triangles = np.asarray(mesh.triangles).view(np.ndarray)
    areas = mesh.area_faces
    outward = np.zeros((count, 3))
    np.add.at(outward, labels, mesh.face_normals * areas[:, None])
    lengths = np.linalg.norm(outward, axis=1, keepdims=True)
    # A face of triangles too small for trimesh to give a normal (below its 1e-12 cross
    # product; a join leaves some) sums to zero: it is made a sliver face below.
    inward = -outward / np.where(lengths > 0, lengths, 1.0)
    face_area = np.bincount(labels, weights=areas, minlength=count)
    centroids = np.zeros((count, 3))
    np.add.at(centroids, labels, triangles.mean(axis=1) * areas[:, None])
    centroids /= face_area[:, None]
    offsets = np.einsum("ij,ij->i", inward, centroids)
    spreads = _spreads(-np.asarray(mesh.face_normals), labels, inward).tolist()

    sizes = np.bincount(labels, minlength=count)
    order = np.argsort(labels, kind="stable")
    ends = np.cumsum(sizes)
    starts = ends - sizes
    sorted_triangles = triangles[order]
    # A face of one triangle is bounded by that triangle (never collinear: it has an area).
    single_loops = vertices[corners[order[starts]]]
    boundaries = _boundary_loops(mesh, labels, sizes)
    # Python lists of rows and scalars: indexing them in the loop is much cheaper than NumPy's.
    normal_rows, centroid_rows, single_rows = list(inward), list(centroids), list(single_loops)
    face_areas, face_offsets = face_area.tolist(), offsets.tolist()
    bounds = zip(starts.tolist(), ends.tolist(), strict=True)
    face_triangles = [sorted_triangles[start:end] for start, end in bounds]
    faces = []
    for face_id, size in enumerate(sizes.tolist()):
        if not lengths[face_id, 0]:
            faces.append(_sliver_face(face_id, face_triangles[face_id]))
            continue
        if size == 1:
            outer_loop, holes = single_rows[face_id], ()
        else:
            loops = [_drop_collinear(vertices[loop]) for loop in boundaries[face_id]]
            signed = [_signed_area(loop, -inward[face_id]) for loop in loops]
            outer = int(np.argmax(signed))
            outer_loop = loops[outer]
            holes = tuple(loop for i, loop in enumerate(loops) if i != outer)
        faces.append(
            Face(
                id=face_id,
                vertices=outer_loop,
                holes=holes,
                normal=normal_rows[face_id],
                area=face_areas[face_id],
                centroid=centroid_rows[face_id],
                offset=face_offsets[face_id],
                triangles=face_triangles[face_id],
                spread=spreads[face_id],
            )
        )
    return tuple(faces)


def _spreads(normals: np.ndarray, labels: np.ndarray, face_normals: np.ndarray) -> np.ndarray:
    """Each face's largest angle between its triangles' inward normals and its own, 0 below
    :data:`FLAT_SPREAD`: a face bent within the coplanarity tolerance gets its contacts
    mapped onto its true triangles and the cone reduced by this angle, as a patch does."""
    along = face_normals[labels]
    sine = np.linalg.norm(np.cross(normals, along), axis=1)
    angles = np.arctan2(sine, np.einsum("ij,ij->i", normals, along))
    angles[np.linalg.norm(normals, axis=1) == 0] = 0.0  # a triangle of no area has no normal
    spreads = np.zeros(len(face_normals))
    np.maximum.at(spreads, labels, angles)
    spreads[spreads <= FLAT_SPREAD] = 0.0
    return spreads


def _boundary_loops(
    mesh: trimesh.Trimesh, labels: np.ndarray, sizes: np.ndarray
) -> dict[int, list[list[int]]]:
    """Vertex-index loops bounding each face of several triangles, wound as the triangles are."""
    directed = mesh.edges  # (3m, 2), edge k belongs to triangle k // 3
    edge_face = labels[np.arange(len(directed)) // 3]
    unique_id = mesh.edges_unique_inverse
    # In a closed manifold mesh each undirected edge has exactly two directed uses.
    by_edge = np.argsort(unique_id, kind="stable").reshape(-1, 2)
    same_face = edge_face[by_edge[:, 0]] == edge_face[by_edge[:, 1]]
    is_boundary = np.ones(len(directed), dtype=bool)
    is_boundary[by_edge[same_face].ravel()] = False

    keep = is_boundary & (sizes[edge_face] > 1)
    successors: dict[int, dict[int, list[int]]] = {}
    for (start, end), face_id in zip(
        directed[keep].tolist(), edge_face[keep].tolist(), strict=True
    ):
        successors.setdefault(face_id, {}).setdefault(start, []).append(end)
    loops: dict[int, list[list[int]]] = {}
    for face_id, nexts in successors.items():
        while nexts:
            start = min(nexts)
            loop = [start]
            current = start
            while True:
                following = nexts[current].pop()
                if not nexts[current]:
                    del nexts[current]
                if following == start:
                    break
                loop.append(following)
                current = following
            loops.setdefault(face_id, []).append(loop)
    return loops


def _signed_area(loop: np.ndarray, axis: np.ndarray) -> float:
    """Area of a planar 3-D loop, positive when counter-clockwise about ``axis``."""
    cross = np.cross(loop, np.roll(loop, -1, axis=0)).sum(axis=0)
    return 0.5 * float(cross @ axis)


def _drop_collinear(loop: np.ndarray, tolerance: float = 1e-9) -> np.ndarray:
    """The loop without vertices lying on the segment between their neighbours."""
    previous = np.roll(loop, 1, axis=0)
    following = np.roll(loop, -1, axis=0)
    a, b = loop - previous, following - loop
    cross = np.linalg.norm(np.cross(a, b), axis=1)
    scale = np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1)
    keep = cross > tolerance * np.maximum(scale, 1e-300)
    return loop[keep] if keep.sum() >= 3 else loop


def build_patch_faces(
    mesh: trimesh.Trimesh, face_labels: np.ndarray, patch_labels: np.ndarray
) -> tuple[Face, ...]:
    """The faces of patch-labelled triangles: exact faces as :func:`build_faces` makes them,
    patches of several exact faces (or with slivers) as planar polygons (:func:`patch_face`).
    """
    faces = list(build_faces(mesh, patch_labels))
    exact_per_patch = np.zeros(len(faces), dtype=int)
    pairs = np.unique(np.stack([patch_labels, face_labels], axis=1), axis=0)
    np.add.at(exact_per_patch, pairs[:, 0], 1)
    sliver = is_sliver(mesh)
    has_sliver = np.bincount(patch_labels, weights=sliver, minlength=len(faces)) > 0
    triangles = np.asarray(mesh.triangles).view(np.ndarray)
    normals = np.asarray(mesh.face_normals)
    for face_id in np.flatnonzero((exact_per_patch > 1) | has_sliver).tolist():
        members = np.flatnonzero(patch_labels == face_id)
        solid = members[~sliver[members]]
        if not len(solid):  # an island of slivers: no reliable normal, no area, no contact
            faces[face_id] = _sliver_face(face_id, triangles[members])
            continue
        faces[face_id] = patch_face(face_id, triangles[members], normals[solid], faces[face_id])
    return tuple(faces)


def _sliver_face(face_id: int, triangles: np.ndarray) -> Face:
    """A face of slivers only, or of triangles too small to have a normal: the normal of its
    largest cross product (+z if none), zero area; the planner finds no room on it
    (fcgrasp.contactable)."""
    cross = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    largest = cross[int(np.argmax(np.linalg.norm(cross, axis=1)))]
    length = float(np.linalg.norm(largest))
    normal = -largest / length if length > 0 else np.array([0.0, 0.0, 1.0])
    centroid = triangles.reshape(-1, 3).mean(axis=0)
    return Face(
        face_id, triangles[0], (), normal, 0.0, centroid, float(normal @ centroid), triangles
    )


def patch_face(face_id: int, triangles: np.ndarray, normals: np.ndarray, exact: Face) -> Face:
    """A planar patch: the plane of its mean normal through its centroid, and the union of
    its triangles projected on that plane as its polygon (valid however the patch bends).

    ``exact`` is :func:`build_faces`'s face of the same triangles, which gives the
    area-weighted normal and centroid.
    """
    from shapely.geometry import Polygon as ShapelyPolygon
    from shapely.ops import unary_union

    probe = Face(face_id, exact.vertices, (), exact.normal, 0.0, exact.centroid, 0.0, triangles)
    projected = [probe.to_2d(corners) for corners in triangles]
    flat = [ShapelyPolygon(p) for p in projected if np.isfinite(p).all()]
    region = unary_union([p for p in flat if p.area > 0]).buffer(0)
    if region.is_empty:
        return _sliver_face(face_id, triangles)
    if region.geom_type == "MultiPolygon":
        region = max(region.geoms, key=lambda part: part.area)

    def lift(ring) -> np.ndarray:
        return probe.to_3d(np.asarray(ring.coords)[:-1])

    outer = region.exterior if region.exterior.is_ccw else region.exterior.reverse()
    holes = tuple(lift(ring if not ring.is_ccw else ring.reverse()) for ring in region.interiors)
    return Face(
        id=face_id,
        vertices=lift(outer),
        holes=holes,
        normal=exact.normal,
        area=float(region.area),
        centroid=exact.centroid,
        offset=exact.offset,
        triangles=triangles,
        spread=spread(-normals, exact.normal),
    )
