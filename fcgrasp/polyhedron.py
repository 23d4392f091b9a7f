"""The polyhedron model: a closed triangle mesh grouped into planar faces.

A :class:`Polyhedron` is what every planner stage reads: its planar faces
(polygons with inward normals, the paper's A_i and n_i), its centre of mass
c_m, and which faces rest on the table (support faces, not contactable).
"""

from __future__ import annotations

import dataclasses
import numbers
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from fcgrasp.convex_partition import convex_partition
from fcgrasp.errors import InputError, MeshError
from fcgrasp.tolerances import object_diameter

if TYPE_CHECKING:  # trimesh and scipy are imported where used: planning needs neither
    import trimesh


@dataclass(frozen=True, eq=False)
class Face:
    """A planar face of the polyhedron (the paper's A_i).

    ``vertices`` is the outer boundary, counter-clockwise seen from outside;
    ``holes`` are inner boundaries (clockwise seen from outside). The plane is
    ``normal · x = offset`` with ``normal`` the inward unit normal n_i.
    ``triangles`` holds the face's triangles as a (t, 3, 3) array. ``spread`` is the
    largest angle between a triangle's normal and ``normal``: for a planar patch of a
    tessellated surface (:mod:`fcgrasp.patches`), or a face bent within the coplanarity
    tolerance; 0 for a flat face (:data:`fcgrasp.faces.FLAT_SPREAD`).
    """

    id: int
    vertices: np.ndarray
    holes: tuple[np.ndarray, ...]
    normal: np.ndarray
    area: float
    centroid: np.ndarray
    offset: float
    triangles: np.ndarray
    spread: float = 0.0

    @cached_property
    def frame(self) -> np.ndarray:
        """A (3, 3) matrix of rows (u, v, -normal): a right-handed 2-D frame in the face plane.

        Coordinates ``((x - centroid) @ u, (x - centroid) @ v)`` keep the outer
        boundary counter-clockwise.
        """
        outward = -self.normal
        seed = np.eye(3)[int(np.argmin(np.abs(outward)))]
        u = cross(seed, outward)
        u /= np.sqrt(u @ u)
        return np.array([u, cross(outward, u), outward])

    @cached_property
    def affine(self) -> np.ndarray:
        """The (3, 3) matrix of columns u, v, centroid: 3-D point = affine @ (a, b, 1)."""
        return np.array([self.frame[0], self.frame[1], self.centroid]).T

    def to_2d(self, points: np.ndarray) -> np.ndarray:
        """Coordinates of 3-D points (projected on the face plane) in :attr:`frame`."""
        return (np.asarray(points, dtype=float) - self.centroid) @ self.frame[:2].T

    def to_3d(self, points_2d: np.ndarray) -> np.ndarray:
        """3-D points of the face plane from coordinates in :attr:`frame`."""
        return self.centroid + np.asarray(points_2d, dtype=float) @ self.frame[:2]

    @cached_property
    def convex_pieces(self) -> tuple[list[tuple[float, float]], ...]:
        """The face as convex polygons in :attr:`frame` coordinates (counter-clockwise).

        A convex face without holes is one piece, its outline; any other face
        is its triangles merged into convex pieces (Hertel–Mehlhorn,
        :mod:`fcgrasp.convex_partition`). The planner's region kernel
        (:mod:`fcgrasp.convex`) works piece by piece.
        """
        outline = list(map(tuple, self.to_2d(self.vertices).tolist()))
        if not self.holes and _is_convex(outline):
            return (outline,)
        return convex_partition(self.to_2d(self.triangles.reshape(-1, 3)).reshape(-1, 3, 2))

    @cached_property
    def piece_vertices(self) -> tuple[tuple[float, float], ...]:
        """The distinct vertices of :attr:`convex_pieces`, in their coordinates: all that
        the bounding box of the face's projection needs (:func:`fcgrasp.frames.projected_box`)."""
        return tuple(dict.fromkeys(point for piece in self.convex_pieces for point in piece))


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The cross product of two 3-vectors (np.cross is slow on single vectors)."""
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


def _is_convex(ring: list[tuple[float, float]]) -> bool:
    """Does a counter-clockwise ring turn left (or go straight) at every vertex?"""
    edges = [(q[0] - p[0], q[1] - p[1]) for p, q in zip(ring, ring[1:] + ring[:1], strict=True)]
    scale = max(max(abs(x), abs(y)) for x, y in edges) ** 2
    turns = (a[0] * b[1] - a[1] * b[0] for a, b in zip(edges, edges[1:] + edges[:1], strict=True))
    return all(turn >= -1e-12 * scale for turn in turns)


MESH_CACHES = ("size", "mesh", "convex_hull", "hull_facets")
"""The cached properties of a :class:`Polyhedron` that its vertices and triangles decide."""


@dataclass(frozen=True, eq=False)
class Polyhedron:
    """A closed, connected, consistently wound polyhedron in its own frame (metres).

    ``support_faces`` are the ids of the faces that rest on the table and so
    cannot be contacted; by default those lying in the plane z = min z with
    inward normal +z (DESIGN.md, conventions). ``angle_tolerance`` (radians) is
    the one its triangles were grouped into faces with: the face ids hold for
    that tolerance only, so a plan records it.
    """

    source: str
    vertices: np.ndarray
    triangles: np.ndarray
    faces: tuple[Face, ...]
    center_of_mass: np.ndarray
    volume: float
    support_faces: tuple[int, ...]
    angle_tolerance: float
    patch_angle: float = 0.0
    """δ (radians) the faces were merged into planar patches with; 0: exact faces only."""
    patch_distance: float = 0.0
    """h (metres): how far a patch's corners may lie off its plane."""
    pieces: int = 1
    """How many closed pieces the mesh was joined from (:mod:`fcgrasp.pieces`)."""
    convex_parts: tuple[np.ndarray, ...] = ()
    """The vertices of each of those pieces when every one is convex, else (): their hulls
    make up the solid, the simulator's exact collision shape
    (:func:`fcgrasp.pieces.convex_parts`)."""
    uncontactable: dict[int, str] = dataclasses.field(default_factory=dict)
    """Faces no fingertip can touch, with the reason (:mod:`fcgrasp.contactable`)."""

    def replace(self, **changes) -> Polyhedron:
        """A copy with the given fields changed; the caches that depend on the mesh alone
        (:data:`MESH_CACHES`) carried over when its vertices and triangles stay."""
        copy = dataclasses.replace(self, **changes)
        if "vertices" not in changes and "triangles" not in changes:
            for name in MESH_CACHES:
                if name in self.__dict__:
                    copy.__dict__[name] = self.__dict__[name]
        return copy

    @property
    def spread(self) -> float:
        """The largest normal spread of a contactable patch (radians; 0 for exact faces)."""
        return max((face.spread for face in self.contactable_faces), default=0.0)

    @property
    def bounds(self) -> np.ndarray:
        """Axis-aligned bounding box as a (2, 3) array: min corner, max corner."""
        return np.array([self.vertices.min(axis=0), self.vertices.max(axis=0)])

    @cached_property
    def size(self) -> float:
        """The object's size, the scale of every tolerance: its diameter (metres,
        :func:`~fcgrasp.tolerances.object_diameter`), the same however it is turned."""
        return object_diameter(self.vertices)

    @cached_property
    def mesh(self) -> trimesh.Trimesh:
        """The triangle mesh as a trimesh object (outward winding)."""
        import trimesh

        return trimesh.Trimesh(self.vertices, self.triangles, process=False)

    @cached_property
    def convex_hull(self) -> trimesh.Trimesh:
        """The convex hull of the vertices."""
        return self.mesh.convex_hull

    def hull_contains(self, point: np.ndarray) -> bool:
        """Whether ``point`` lies in the convex hull, within 1e-9 of the object's size.

        The hull is where any mass distribution over the solid puts its centre of
        mass: a C-shaped object's lies outside the material, never outside the hull.
        """
        hull = self.convex_hull
        offsets = np.einsum("ij,ij->i", hull.face_normals, hull.vertices[hull.faces[:, 0]])
        return bool(
            np.all(hull.face_normals @ np.asarray(point, float) <= offsets + 1e-9 * self.size)
        )

    @cached_property
    def hull_facets(self) -> tuple[np.ndarray, np.ndarray]:
        """The convex hull's triangles as (unit outward normals, areas), by Qhull."""
        from scipy.spatial import ConvexHull, QhullError

        try:
            hull = ConvexHull(self.vertices)
        except QhullError as error:  # coplanar vertices: the loader refuses such a mesh
            reason = str(error).strip().splitlines()[0]
            raise MeshError(f"{self.source}: no convex hull ({reason})") from None
        corners = self.vertices[hull.simplices]
        areas = 0.5 * np.linalg.norm(
            np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]), axis=1
        )
        return hull.equations[:, :3], areas

    def silhouette_area(self, normal: np.ndarray) -> float:
        """The area of the object's projection on a plane of unit ``normal`` (§3.3's U_ob).

        Cauchy's projection formula: the shadow of a convex body is half the sum
        of |n_f · u| A_f over its facets, and an object projects as its convex
        hull does. Exact, and no 2-D hull per plane.
        """
        normals, areas = self.hull_facets
        return 0.5 * float(areas @ np.abs(normals @ np.asarray(normal, dtype=float)))

    @property
    def torque_scale(self) -> float:
        """ρ: the largest distance from the centre of mass to a vertex (metres)."""
        return float(np.linalg.norm(self.vertices - self.center_of_mass, axis=1).max())

    @property
    def contactable_faces(self) -> tuple[Face, ...]:
        """The faces a finger may touch: all but the support faces and the uncontactable."""
        excluded = set(self.support_faces) | set(self.uncontactable)
        return tuple(face for face in self.faces if face.id not in excluded)

    def with_support_faces(self, face_ids: tuple[int, ...] | list[int]) -> Polyhedron:
        """A copy whose support faces are ``face_ids`` (validated)."""
        if isinstance(face_ids, (str, bytes)) or not hasattr(face_ids, "__iter__"):
            raise InputError(f"support face ids must be a sequence of integers, got {face_ids!r}")
        for value in face_ids:
            if isinstance(value, bool) or not isinstance(value, numbers.Integral):
                raise InputError(f"support face ids must be integers, got {value!r}")
        ids = tuple(sorted({int(i) for i in face_ids}))
        unknown = [i for i in ids if not 0 <= i < len(self.faces)]
        if unknown:
            raise InputError(
                f"support face {unknown[0]} does not exist (faces are 0..{len(self.faces) - 1})"
            )
        return self.replace(support_faces=ids)
