"""Objects made of pieces: touching or overlapping closed pieces joined into one solid.

Convex decompositions (V-HACD, CoACD: pybullet_data's ``random_urdfs``) and CAD
exports store an object as closed pieces that overlap or merely touch. A boolean
union (manifold3d, through its exact mesh booleans) joins the overlapping ones,
but two pieces that only touch stay two bodies: their shared region has no
volume, and measured gaps between the decomposition's pieces reach 7.4 µm
(6e-5 of a 12 cm object).

Decision: a tiny offset before the union, not vertex snapping. Each piece grows
outward by ``JOIN_GAP / 2`` of the object's size (plus a margin), every face at
least that far (:func:`grow`), so that pieces closer than ``JOIN_GAP`` of the
size overlap and the union joins them. Snapping would have to find which
vertices of one piece lie on which faces of another, and a 6 µm gap between
two coplanar cut faces has no shared vertices to snap. The offset makes the
solid at most ``3 · 0.6 · JOIN_GAP`` of its size larger (18 µm on a 10 cm
object), far below every tolerance of the planner and the executor (0.1 mm).

Pieces still apart after the union are an error that names them and the gap.

When every piece is convex (a convex decomposition's are), the pieces are kept
(:func:`convex_parts`): their union is the solid, so a simulator that needs convex
shapes takes them as its collision shape, exact to the join's offset, where an
approximate decomposition of the joined solid stands out of it and does not rest
where the planner puts it (docs/execution.md, "The object's collision shape").
"""

from __future__ import annotations

import numpy as np
import trimesh

from fcgrasp.errors import MeshError

JOIN_GAP = 1e-4
"""Pieces closer than this (of the object's size) are joined.

The issue asked for 1e-5; the dataset's measured gaps are up to 6e-5 of the
object's size (7.4 µm on random_urdfs/004 at 12 cm), so 1e-5 would leave most
of its objects in pieces (docs/polyhedron.md, "Objects made of pieces")."""

_GROWTH = 0.6 * JOIN_GAP
"""Each piece's offset (of the size): two offsets exceed ``JOIN_GAP`` by 20 %."""

_SIMPLIFY = 1e-5
"""Edges shorter than this (of the size) that the union leaves are collapsed."""


CONVEX_PIECE = 1e-6
"""A piece is convex when no vertex stands farther than this (of the object's size) out of
the plane of any of its faces: a decomposition's hulls written with 6 or more digits."""


def join_pieces(
    mesh: trimesh.Trimesh, source: str, size: float
) -> tuple[trimesh.Trimesh, list[trimesh.Trimesh]]:
    """One closed solid from a mesh of closed pieces that overlap or touch, and the pieces
    it was made of; ``size`` is the object's (its diameter,
    :func:`~fcgrasp.tolerances.object_diameter`), the scale of the gaps it joins."""
    import manifold3d  # a few-face polyhedron in one piece never needs it

    pieces = _pieces(mesh, source)
    grown = []
    for piece in pieces:
        vertices = grow(piece, _GROWTH * size)
        solid = manifold3d.Manifold(
            manifold3d.Mesh(vertices.astype(np.float32), piece.faces.astype(np.uint32))
        )
        if solid.status() != manifold3d.Error.NoError:
            raise MeshError(
                f"{source}: a piece of the mesh is not a closed solid ({solid.status()})"
            )
        grown.append(solid)
    union = manifold3d.Manifold.batch_boolean(grown, manifold3d.OpType.Add)
    union = union.simplify(_SIMPLIFY * size)
    bodies = union.decompose()
    if len(bodies) > 1:
        raise MeshError(_apart_message(source, pieces, [_trimesh(b) for b in bodies], size))
    return _trimesh(union), pieces


def convex_parts(pieces: list[trimesh.Trimesh], size: float) -> tuple[np.ndarray, ...]:
    """The vertices of each piece when every piece is convex (no vertex more than
    :data:`CONVEX_PIECE` of ``size`` out of a face's plane), else ().

    Orientation-free: a piece wound inside out has negative volume and its faces'
    planes are read the other way round."""
    parts = []
    for piece in pieces:
        normals = np.asarray(piece.face_normals) * np.sign(piece.volume or 1.0)
        corners = piece.vertices[piece.faces[:, 0]]
        heights = piece.vertices @ normals.T - np.einsum("ij,ij->i", corners, normals)
        if heights.max() > CONVEX_PIECE * size:
            return ()
        parts.append(np.array(piece.vertices))
    return tuple(parts)


def _trimesh(solid) -> trimesh.Trimesh:
    """A manifold3d solid as a trimesh (float64 vertices)."""
    result = solid.to_mesh()
    vertices = np.asarray(result.vert_properties, dtype=float)[:, :3]
    triangles = np.asarray(result.tri_verts, dtype=np.int64)
    return trimesh.Trimesh(vertices, triangles, process=False)


def grow(piece: trimesh.Trimesh, distance: float) -> np.ndarray:
    """The piece's vertices moved outward so that each of its faces moves by >= ``distance``.

    A vertex moves along its (angle-weighted) normal by ``distance / cos θ``,
    with θ the largest angle between that normal and the normals of its faces,
    so every face plane moves out by at least ``distance`` (exactly, for a
    convex piece). cos θ is bounded below by 1/3, so no vertex moves more than
    three times ``distance`` at a needle-sharp corner.
    """
    vertex_normals = np.asarray(piece.vertex_normals)
    corners = piece.faces.ravel()
    cosines = np.einsum(
        "ij,ij->i", vertex_normals[corners], np.repeat(piece.face_normals, 3, axis=0)
    )
    least = np.ones(len(piece.vertices))
    np.minimum.at(least, corners, cosines)
    return piece.vertices + vertex_normals * (distance / np.clip(least, 1 / 3, 1))[:, None]


def _pieces(mesh: trimesh.Trimesh, source: str) -> list[trimesh.Trimesh]:
    """The mesh's closed pieces, each with vertices of its own.

    Two triangles belong to the same piece when they share an edge that no
    other triangle uses. Pieces touching along an edge (after vertex merging,
    an edge used by four triangles: "shared by >2") or at a corner are so told
    apart, and each must be closed on its own.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    mesh = _without_internal_walls(mesh)
    uses = np.bincount(mesh.edges_unique_inverse)
    by_edge = np.argsort(mesh.edges_unique_inverse, kind="stable")
    starts = np.concatenate([[0], np.cumsum(uses)[:-1]])
    manifold = np.flatnonzero(uses == 2)
    pairs = by_edge[np.stack([starts[manifold], starts[manifold] + 1], axis=1)] // 3
    count = len(mesh.faces)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(count, count))
    _, labels = connected_components(graph, directed=False)
    pieces = [
        mesh.submesh([np.flatnonzero(labels == k)], append=True) for k in range(labels.max() + 1)
    ]
    for index, piece in enumerate(pieces):
        if not piece.is_watertight:
            raise MeshError(
                f"{source}: the mesh's pieces touch along edges that more than two triangles "
                f"use, and cannot be told apart into closed pieces (piece {index} of "
                f"{len(pieces)}, {len(piece.faces)} triangles, is open); give each piece "
                "vertices of its own"
            )
    return pieces


def _without_internal_walls(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    """The mesh without pairs of triangles on the same three vertices wound opposite ways:
    the shared wall of two pieces touching face to face, inside the solid."""
    key = np.sort(mesh.faces, axis=1)
    _, inverse, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    walls = counts[inverse.ravel()] == 2
    if not walls.any():
        return mesh
    return trimesh.Trimesh(mesh.vertices, mesh.faces[~walls], process=False)


def _apart_message(
    source: str, pieces: list[trimesh.Trimesh], bodies: list[trimesh.Trimesh], size: float
) -> str:
    """Which pieces stay apart after the union, and their gap to the rest."""
    smallest = min(range(len(bodies)), key=lambda k: (bodies[k].volume, k))
    body = bodies[smallest]
    rest = trimesh.util.concatenate([b for k, b in enumerate(bodies) if k != smallest])
    gap = min(
        trimesh.proximity.closest_point(rest, body.vertices)[1].min(),
        trimesh.proximity.closest_point(body, rest.vertices)[1].min(),
    )
    gap = float(gap) + 2 * _GROWTH * size  # the bodies are of grown pieces
    inside = body.contains([piece.vertices.mean(axis=0) for piece in pieces])
    named = ", ".join(str(k) for k in np.flatnonzero(inside)[:5]) or "?"
    return (
        f"{source}: the mesh has {len(pieces)} pieces that do not join into one solid "
        f"({len(bodies)} bodies): piece(s) {named} lie {gap * 1e3:.3g} mm from the others, "
        f"more than the {JOIN_GAP * size * 1e3:.2g} mm ({JOIN_GAP:g} of the size) within "
        "which touching pieces are joined"
    )
