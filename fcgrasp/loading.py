"""Reading meshes into :class:`~fcgrasp.polyhedron.Polyhedron`, with validation.

Bad input raises :class:`~fcgrasp.errors.MeshError` naming the problem; defects
that can be fixed (duplicate vertices in an indexed format, inconsistent
winding) are fixed and reported as :class:`~fcgrasp.errors.FcgraspWarning`.
STL stores every triangle's corners separately, so merging them is that
format's normal reading, not a defect, and is not reported.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import trimesh

from fcgrasp.errors import FcgraspWarning, InputError, MeshError
from fcgrasp.faces import DEFAULT_ANGLE_TOLERANCE, build_patch_faces, group_faces
from fcgrasp.limits import real_number
from fcgrasp.outlines import without_slits
from fcgrasp.patches import (
    AUTO_PATCH_FACES,
    DEFAULT_PATCH_ANGLE,
    DEFAULT_PATCH_FLATNESS,
    merge_patches,
)
from fcgrasp.polyhedron import Polyhedron
from fcgrasp.support import table_support_faces
from fcgrasp.tolerances import TIE, object_diameter

FORMATS = ("stl", "obj", "ply", "off")

MERGE_DIGITS = 9
"""Vertices closer than 10^-9 of the mesh's size are the same vertex."""

BENT_FACE = 2e-3
"""A face whose corners lie farther than this (of the mesh's size) off its plane is reported."""

SIZE_RANGE = (1e-6, 1e6)
"""Metres: the largest extent of a mesh (after ``scale``) must lie in this range.

Outside it the geometry loses its floating-point footing: trimesh gives no
normal to triangles of area below ~5e-14 m^2, and areas, volumes and
merging tolerances (size^2, size^3, 10^-digits) under- or overflow.
"""


def load_polyhedron(
    path: str | Path,
    scale: float = 1.0,
    angle_tolerance: float = DEFAULT_ANGLE_TOLERANCE,
    patch_angle: float | None = None,
    patch_distance: float | None = None,
) -> Polyhedron:
    """Read an STL, OBJ, PLY or OFF file, or an object URDF; ``scale`` converts to metres.

    A URDF gives its collision mesh (else its visual mesh) with the mesh's scale
    and origin, and its ``<inertial>`` origin as the centre of mass
    (:mod:`fcgrasp.urdf`); ``scale`` multiplies the URDF's own. ``patch_angle`` δ
    and ``patch_distance`` h (metres; None: :data:`DEFAULT_PATCH_FLATNESS` of the
    size) merge a tessellated surface into planar patches (:mod:`fcgrasp.patches`);
    ``patch_angle=None`` merges with :data:`DEFAULT_PATCH_ANGLE` only a mesh of more
    than :data:`~fcgrasp.patches.AUTO_PATCH_FACES` exact faces.
    """
    if not isinstance(path, (str, Path)):
        raise InputError(f"the mesh path must be a string or a Path, got {path!r}")
    path = Path(path)
    if path.is_dir():  # first: a directory "meshes" had an "unknown mesh format '(none)'"
        raise MeshError(f"{path}: is a directory, not a mesh file")
    file_type = path.suffix.lower().lstrip(".")
    if file_type not in (*FORMATS, "urdf"):
        raise MeshError(
            f"{path}: unknown mesh format {path.suffix or '(none)'!r}; "
            f"expected one of {', '.join('.' + f for f in (*FORMATS, 'urdf'))}"
        )
    path = _existing_file(path)
    if file_type == "urdf":
        return _load_urdf(path, scale, angle_tolerance, patch_angle, patch_distance)
    vertices, triangles = _read_mesh(path, file_type)
    return polyhedron_from_arrays(
        vertices,
        triangles,
        source=str(path),
        scale=scale,
        angle_tolerance=angle_tolerance,
        report_duplicates=file_type != "stl",
        patch_angle=patch_angle,
        patch_distance=patch_distance,
    )


def _existing_file(path: Path) -> Path:
    """The path of a non-empty file, else :class:`MeshError`."""
    if path.is_dir():
        raise MeshError(f"{path}: is a directory, not a mesh file")
    if not path.is_file():
        raise MeshError(f"{path}: no such file")
    if path.stat().st_size == 0:
        raise MeshError(f"{path}: the file is empty")
    return path


def _load_urdf(path: Path, scale, angle_tolerance, patch_angle, patch_distance) -> Polyhedron:
    """The polyhedron of an object URDF's mesh, in the link frame, its centre of mass the
    URDF's (the one a simulator of the URDF uses)."""
    from fcgrasp.urdf import read_urdf  # here: a mesh file needs no URDF reader

    urdf = read_urdf(path)
    file_type = urdf.mesh.suffix.lower().lstrip(".")
    if file_type not in FORMATS:
        raise MeshError(
            f"{path}: its mesh {urdf.mesh.name} has an unknown format; "
            f"expected one of {', '.join('.' + f for f in FORMATS)}"
        )
    vertices, triangles = _read_mesh(_existing_file(urdf.mesh), file_type)
    if np.linalg.det(urdf.transform[:3, :3]) < 0:  # a mirroring scale turns the winding
        triangles = triangles[:, ::-1]
    placed = vertices @ urdf.transform[:3, :3].T + urdf.transform[:3, 3]
    polyhedron = polyhedron_from_arrays(
        placed,
        triangles,
        source=str(path),
        scale=scale,
        angle_tolerance=angle_tolerance,
        report_duplicates=False,
        patch_angle=patch_angle,
        patch_distance=patch_distance,
    )
    if urdf.center_of_mass is None:
        return polyhedron
    center = urdf.center_of_mass * real_number(scale, "scale")
    where = f"{path}: the <inertial> origin {np.round(center, 6).tolist()} m"
    if not polyhedron.hull_contains(center):
        raise MeshError(
            f"{where} lies outside the object's convex hull, where no mass distribution over "
            "the solid can put its centre of mass; correct the URDF's <inertial> origin"
        )
    if not polyhedron.mesh.contains([center])[0]:
        warnings.warn(
            f"{where} lies outside the solid (inside its convex hull, as a concave "
            "object's centre of mass may): planning with it, as the simulator does",
            FcgraspWarning,
            stacklevel=2,
        )
    return polyhedron.replace(center_of_mass=center)


def _read_mesh(path: Path, file_type: str) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and triangles of a mesh file, every part of a scene concatenated."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            loaded = trimesh.load_mesh(str(path), file_type=file_type, process=False)
    except Exception as error:  # trimesh raises many types for unreadable files
        raise MeshError(f"{path}: cannot read the {file_type.upper()} file ({error})") from None
    if isinstance(loaded, trimesh.Scene):
        geometries = list(loaded.geometry.values())
        loaded = trimesh.util.concatenate(geometries) if geometries else trimesh.Trimesh()
    vertices = np.asarray(getattr(loaded, "vertices", np.empty((0, 3))), dtype=float)
    triangles = np.asarray(getattr(loaded, "faces", np.empty((0, 3))), dtype=np.int64)
    return vertices, triangles


def polyhedron_from_arrays(
    vertices: np.ndarray,
    triangles: np.ndarray,
    source: str = "<arrays>",
    scale: float = 1.0,
    angle_tolerance: float = DEFAULT_ANGLE_TOLERANCE,
    report_duplicates: bool = True,
    patch_angle: float | None = None,
    patch_distance: float | None = None,
) -> Polyhedron:
    """Validate a triangle mesh and build its polyhedron model.

    A mesh of closed pieces that overlap or touch is joined into one solid first
    (:mod:`fcgrasp.pieces`); the slivers a union leaves join their neighbours'
    faces. ``patch_angle`` and ``patch_distance``: see :func:`load_polyhedron`.
    """
    scale = real_number(scale, "scale")
    if not (np.isfinite(scale) and scale > 0):
        raise InputError(f"scale must be a positive number, got {scale}")
    angle_tolerance = real_number(angle_tolerance, "angle tolerance")
    if not (np.isfinite(angle_tolerance) and 0 <= angle_tolerance < np.pi / 2):
        raise InputError(f"angle tolerance must be in [0, pi/2) radians, got {angle_tolerance}")
    if patch_angle is not None:
        patch_angle = real_number(patch_angle, "patch angle")
        if not (np.isfinite(patch_angle) and 0 <= patch_angle < np.pi / 4):
            raise InputError(f"patch angle must be in [0, pi/4) radians, got {patch_angle}")
    vertices = _rows_of_three(vertices, source, "vertices") * scale
    triangles = _rows_of_three(triangles, source, "triangles", integral=True)
    if len(triangles) == 0 or len(vertices) == 0:
        raise MeshError(f"{source}: the mesh has no triangles")
    if not np.isfinite(vertices).all():
        raise MeshError(f"{source}: vertex coordinates contain NaN or infinite values")
    if triangles.min() < 0 or triangles.max() >= len(vertices):
        raise MeshError(f"{source}: a triangle refers to a vertex that does not exist")

    extent = float(np.ptp(vertices, axis=0).max())  # the range check's, as the user reads it
    if extent == 0:
        raise MeshError(f"{source}: all vertices coincide (the mesh has zero size)")
    if not SIZE_RANGE[0] <= extent <= SIZE_RANGE[1]:
        raise MeshError(
            f"{source}: the mesh is {extent:.3g} m across; expected {SIZE_RANGE[0]:g} to "
            f"{SIZE_RANGE[1]:g} m (is the scale right?)"
        )
    size = object_diameter(vertices)  # the tolerances' scale, the same however it is turned

    mesh = trimesh.Trimesh(vertices, triangles, process=False, validate=False)
    before = len(mesh.vertices)
    mesh.merge_vertices(digits_vertex=MERGE_DIGITS - int(np.floor(np.log10(max(size, 1e-300)))))
    if report_duplicates and len(mesh.vertices) < before:
        warnings.warn(
            f"{source}: merged {before - len(mesh.vertices)} duplicate vertices",
            FcgraspWarning,
            stacklevel=2,
        )
    _check_triangles(mesh, source, size)
    pieces, parts = 1, ()
    if not _one_closed_body(mesh, source):
        from fcgrasp.pieces import convex_parts, join_pieces  # here: most meshes are one body

        mesh, joined = join_pieces(mesh, source, size)
        pieces, parts = len(joined), convex_parts(joined, size)
    _orient(mesh, source)

    distance = _patch_distance(patch_distance, size)
    labels = group_faces(mesh, angle_tolerance)
    if patch_angle is None:
        patch_angle = DEFAULT_PATCH_ANGLE if labels.max() + 1 > AUTO_PATCH_FACES else 0.0
    patch_labels = merge_patches(mesh, labels, patch_angle, distance)
    tie = TIE * size
    faces = without_slits(tuple(build_patch_faces(mesh, labels, patch_labels)), tie)
    _warn_bent_faces(faces, labels, patch_labels, mesh, source, size, angle_tolerance)
    vertices = np.array(mesh.vertices)
    return Polyhedron(
        source=source,
        vertices=vertices,
        triangles=np.array(mesh.faces),
        faces=faces,
        center_of_mass=np.array(mesh.center_mass),
        volume=float(mesh.volume),
        support_faces=table_support_faces(faces, vertices, angle_tolerance),
        angle_tolerance=float(angle_tolerance),
        patch_angle=float(patch_angle),
        patch_distance=distance,
        pieces=pieces,
        convex_parts=parts,
    )


def _patch_distance(patch_distance, size: float) -> float:
    """h in metres: the given one, else :data:`DEFAULT_PATCH_FLATNESS` of the diameter."""
    if patch_distance is None:
        return DEFAULT_PATCH_FLATNESS * size
    patch_distance = real_number(patch_distance, "patch distance")
    if not (np.isfinite(patch_distance) and patch_distance >= 0):
        raise InputError(f"patch distance must be >= 0 metres, got {patch_distance}")
    return float(patch_distance)


def _rows_of_three(values, source: str, what: str, integral: bool = False) -> np.ndarray:
    """An (n, 3) array (a flat list of triples is taken too), else :class:`MeshError`.

    ``integral``: triangle vertex indices, which must be whole numbers (1.5 would
    silently become vertex 1).
    """
    try:
        array = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise MeshError(f"{source}: {what} must be numbers") from None
    if array.size % 3 or (array.ndim > 1 and array.shape[-1] != 3):
        raise MeshError(f"{source}: {what} must be rows of three numbers, got shape {array.shape}")
    if integral and not np.array_equal(array, np.round(array)):
        raise MeshError(f"{source}: triangle vertex indices must be whole numbers")
    return (array.astype(np.int64) if integral else array).reshape(-1, 3)


def _warn_bent_faces(
    faces, exact_labels, labels, mesh, source: str, size: float, angle_tolerance
) -> None:
    """Warn of faces that the angle tolerance merged but that are far from flat.

    Such a face plans as the plane of its mean normal with the friction cone
    reduced by its spread, its contacts placed on its true triangles (as a
    patch's): a large tolerance costs friction. Patches (several exact faces,
    asked for with ``patch_angle``) are not warned of.
    """
    normals = np.array([face.normal for face in faces])[labels]
    offsets = np.array([face.offset for face in faces])[labels]
    corners = np.einsum("tij,tj->ti", np.asarray(mesh.triangles), normals) - offsets[:, None]
    bend = np.zeros(len(faces))
    np.maximum.at(bend, labels, np.abs(corners).max(axis=1))
    pairs = np.unique(np.c_[labels, exact_labels], axis=0)
    patch = np.bincount(pairs[:, 0], minlength=len(faces)) > 1
    bent = np.flatnonzero((bend > BENT_FACE * size) & ~patch)
    if len(bent):
        worst = int(bent[np.argmax(bend[bent])])
        warnings.warn(
            f"{source}: {len(bent)} face(s) bend off their planes by up to "
            f"{bend[worst] * 1e3:.2g} mm (face {worst}, angle tolerance "
            f"{np.degrees(angle_tolerance):.3g} deg) and their normals by up to "
            f"{np.degrees(max(faces[k].spread for k in bent)):.3g} deg: the planner places "
            "contacts on their true triangles and reduces the friction cone by that angle",
            FcgraspWarning,
            stacklevel=3,
        )


def _check_triangles(mesh: trimesh.Trimesh, source: str, size: float) -> None:
    """Reject triangles that collapse after merging: repeated corners or zero area."""
    corners = np.sort(mesh.faces, axis=1)
    repeated = (corners[:, 0] == corners[:, 1]) | (corners[:, 1] == corners[:, 2])
    flat = mesh.area_faces <= 1e-12 * size**2
    degenerate = np.flatnonzero(repeated | flat)
    if len(degenerate):
        raise MeshError(
            f"{source}: {len(degenerate)} degenerate triangle(s) of zero area "
            f"(first: triangle {degenerate[0]})"
        )
    # trimesh gives a zero normal to a triangle whose cross product is below its tol.zero.
    unnormed = np.flatnonzero(np.linalg.norm(mesh.face_normals, axis=1) < 0.5)
    if len(unnormed):
        raise MeshError(
            f"{source}: {len(unnormed)} triangle(s) too small to have a normal "
            f"(first: triangle {unnormed[0]}, area {mesh.area_faces[unnormed[0]]:.3g} m^2)"
        )


def _one_closed_body(mesh: trimesh.Trimesh, source: str) -> bool:
    """Whether the mesh is one closed body (else it is made of pieces).

    An edge used by one triangle is an open mesh (refused). An edge used by more
    than two, or several bodies, are pieces that touch along an edge or lie
    apart; :func:`~fcgrasp.pieces.join_pieces` joins them or says which are apart.
    """
    edge_uses = np.bincount(mesh.edges_unique_inverse)
    open_edges = int((edge_uses == 1).sum())
    if open_edges:
        raise MeshError(
            f"{source}: the mesh is not closed after vertex merging ({open_edges} open edge(s))"
        )
    if (edge_uses > 2).any():
        return False
    bodies = trimesh.graph.connected_components(
        mesh.face_adjacency, nodes=np.arange(len(mesh.faces)), min_len=1
    )
    return len(bodies) == 1


def _orient(mesh: trimesh.Trimesh, source: str) -> None:
    """Fix inconsistent winding (warning); reject zero or negative volume."""
    if not mesh.is_winding_consistent:
        trimesh.repair.fix_normals(mesh)
        warnings.warn(
            f"{source}: fixed inconsistent triangle winding", FcgraspWarning, stacklevel=3
        )
    with np.errstate(divide="ignore", invalid="ignore"):  # trimesh divides by a zero volume
        volume = float(mesh.volume)
    size = object_diameter(mesh.vertices)
    if abs(volume) <= 1e-9 * size**3:
        raise MeshError(f"{source}: the mesh has zero volume")
    if volume < 0:
        raise MeshError(
            f"{source}: the mesh has negative volume ({volume:.3g} m^3): "
            "its triangles are wound inside out"
        )
