"""The grasped object as a PyBullet body: collision shape, mass, inertia and friction.

Frames. The **object frame** O is the mesh's (docs: DESIGN.md). PyBullet puts a
body's frame at its centre of mass, so the body frame B is the **principal
frame**: origin at the centre of mass c, axes the principal axes R_p of the
inertia tensor (uniform density, trimesh). A vertex is v_B = R_pᵀ (v_O − c),
and T_WO = T_WB · T_BO with T_BO = (R_pᵀ, −R_pᵀ c).

Collision shape: a convex mesh is the convex hull of its vertices
(``GEOM_MESH`` with ``vertices=``, which Bullet hulls). A mesh joined from convex
pieces (a convex decomposition's, as pybullet_data's random_urdfs are) is those
pieces (:func:`piece_parts`), exactly the solid the planner planned on, to the
join's offset of 1e-4 of its size; V-HACD's hulls of the joined solid stood up to a
millimetre out of it, the object rocked onto them in the settle, and 23 of 26 drops
of a 100-object sample were grasps the object had moved away from before the lift.
Any other concave polyhedron is cut into convex pieces exactly
(:func:`convex_pieces`: planes of faces at its reflex edges, each side of a cut
split into its connected bodies), written as
one OBJ of parts (one ``o`` per piece, one convex hull each in Bullet) and
cached on disk (:func:`default_cache_dir`, the user's cache directory, never beside the
input files) by a hash of the mesh and of the decomposition's settings. Each cache file
starts with a line holding the SHA-256 of the rest: a file that does not match it (emptied,
cut short) or that Bullet does not load is built again, never trusted. V-HACD
(``pybullet.vhacd``) is the fallback when that fails (a mesh that would need
more than :data:`MAX_PIECES` pieces, or a piece that is not convex after all);
its console chatter goes to a log file beside the cache, not to our
stdout/stderr. V-HACD was the only way first, but its hulls stand up to 1.7 mm
outside the shipped concave meshes and it made the paper example's heptagonal
prism one hull (the notch filled in), so fingertips met the object short of
their contacts.

Collision margin: Bullet inflates a convex mesh shape by its margin (PyBullet's
default 1 mm): the object collided 1 mm outside its faces, rested 1 mm above
the table, and ate 1 mm of every clearance the reach stage had checked against
the true mesh. The body's margin is set to 0 (:data:`COLLISION_MARGIN`), so
Bullet's surface is the mesh's; the hand's shapes keep theirs inside their
dimensions (fingertip spheres, implicit cylinders, the palm box), so every
contact pair still has a margin for Bullet's GJK.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from executor.native_output import redirected_output
from fcgrasp.errors import FcgraspWarning

WOOD_DENSITY = 700.0
"""kg/m³, the default density of a scenario's object."""
MAX_PIECES = 32
"""Most convex pieces of an exact decomposition; beyond, V-HACD approximates."""
COLLISION_MARGIN = 0.0
"""m, the object's Bullet collision margin (every piece): its faces are where the mesh says."""
EXACT_VERSION = "exact-2"
"""Version of :func:`convex_pieces`, part of its cache key: change it with the algorithm, so
no cache serves a decomposition the new one would not make. 2: each side of a cut is split
into its connected bodies (version 1 kept both arms of a U as one piece, hulled into a block)."""
PIECES_VERSION = "pieces-1"
"""Version of :func:`piece_parts`, part of its cache key."""
VHACD_VERSION = "vhacd-1"
"""Version of :func:`vhacd_parts`, part of its cache key."""
VHACD_RESOLUTION = 100_000
"""V-HACD's voxel resolution, part of its cache key."""
CACHE_HEADER = "# fcgrasp cache sha256 "
"""First line of every cache file, followed by the SHA-256 (hex) of the rest of the file."""


def default_cache_dir() -> Path:
    """Where decompositions are cached: the user's cache directory (platformdirs:
    ``$XDG_CACHE_HOME/fcgrasp/convex``, by default ``~/.cache/fcgrasp/convex`` on Linux)."""
    from platformdirs import user_cache_path

    return user_cache_path("fcgrasp", appauthor=False) / "convex"


_FALLBACK_DIRS: dict[Path, Path] = {}
"""Per process: a cache directory that cannot be written -> the temporary one used instead."""


def writable_cache_dir(cache_dir: Path) -> Path:
    """``cache_dir``, created if needed; when it cannot be written (read-only, a file in the
    way), a temporary directory of this process instead, with a one-line warning (once)."""
    cache_dir = Path(cache_dir)
    if cache_dir in _FALLBACK_DIRS:
        return _FALLBACK_DIRS[cache_dir]
    try:
        cache_dir.mkdir(parents=True, exist_ok=True)
        if os.access(cache_dir, os.W_OK | os.X_OK):
            return cache_dir
        reason = "not writable"
    except OSError as error:
        reason = error.strerror or str(error)
    fallback = Path(tempfile.mkdtemp(prefix="fcgrasp-convex-"))
    _FALLBACK_DIRS[cache_dir] = fallback
    warnings.warn(
        f"cache directory {cache_dir}: {reason}; convex decompositions are kept in "
        f"{fallback} for this process only",
        FcgraspWarning,
        stacklevel=2,
    )
    return fallback


def _digest(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


def store_cached(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` after its checksum line, atomically (parallel runs never
    read a half-written file)."""
    partial = path.with_suffix(f".{os.getpid()}.partial")
    partial.write_text(f"{CACHE_HEADER}{_digest(text)}\n{text}")
    partial.replace(path)


def cached_intact(path: Path) -> bool:
    """Whether ``path`` exists and its content matches its checksum line."""
    try:
        header, _, text = path.read_text().partition("\n")
    except (OSError, UnicodeDecodeError):
        return False
    return header.startswith(CACHE_HEADER) and header[len(CACHE_HEADER) :] == _digest(text)


@dataclass(frozen=True, eq=False)
class MassProperties:
    """Mass (kg), centre of mass c (object frame, m), principal axes R_p and moments (kg m²)."""

    mass: float
    center_of_mass: np.ndarray
    principal_axes: np.ndarray
    principal_moments: np.ndarray

    def body_from_object(self) -> np.ndarray:
        """T_BO (4x4): object-frame coordinates -> principal-frame coordinates."""
        transform = np.eye(4)
        transform[:3, :3] = self.principal_axes.T
        transform[:3, 3] = -self.principal_axes.T @ self.center_of_mass
        return transform


def mass_properties(
    mesh: trimesh.Trimesh, mass: float, center_of_mass: np.ndarray | None = None
) -> MassProperties:
    """Uniform-density mass properties of a closed mesh scaled to ``mass``.

    ``center_of_mass`` (object frame; None: the solid's centroid) moves the centre of
    mass, as an object URDF's ``<inertial>`` origin does; the inertia is then the
    uniform solid's about that point (parallel axes: I_c + m (|d|² 1 − d dᵀ), d the
    offset), which is positive definite wherever the point lies.
    """
    volume = float(mesh.volume)
    inertia = np.asarray(mesh.moment_inertia, dtype=float) * (mass / (mesh.mass or volume))
    centroid = np.asarray(mesh.center_mass, float)
    center = centroid if center_of_mass is None else np.asarray(center_of_mass, float)
    offset = center - centroid
    inertia = inertia + mass * (offset @ offset * np.eye(3) - np.outer(offset, offset))
    moments, axes = np.linalg.eigh(0.5 * (inertia + inertia.T))
    if np.linalg.det(axes) < 0:
        axes[:, 2] *= -1.0
    return MassProperties(float(mass), center, axes, moments)


def _is_convex(mesh: trimesh.Trimesh) -> bool:
    hull = mesh.convex_hull
    return bool(abs(hull.volume - mesh.volume) <= 1e-6 * max(hull.volume, 1e-12))


def _reflex_edges(mesh: trimesh.Trimesh) -> np.ndarray:
    """Indices (into ``mesh.face_adjacency``) of the edges where the surface folds inwards."""
    return np.flatnonzero(~mesh.face_adjacency_convex & (mesh.face_adjacency_angles > 1e-6))


def _bodies(mesh: trimesh.Trimesh) -> list[trimesh.Trimesh]:
    """The connected bodies of a closed mesh, each a mesh of its own (slivers dropped).

    A cut can leave several bodies on one side of its plane (both arms of a U);
    taken as one piece, Bullet would make one hull of them and fill the channel.
    """
    mesh.merge_vertices()
    bodies = mesh.split(only_watertight=False) if mesh.body_count > 1 else [mesh]
    return [body for body in bodies if len(body.faces) and body.volume > 1e-15]


def _cut(mesh: trimesh.Trimesh, normal: np.ndarray, origin: np.ndarray) -> list[trimesh.Trimesh]:
    """The closed connected pieces of a mesh on either side of a plane (capped)."""
    parts = []
    for side in (1.0, -1.0):
        part = mesh.slice_plane(origin, side * normal, cap=True)
        if part is not None and len(part.faces) and part.volume > 1e-15:
            parts.extend(_bodies(part))
    return parts


def convex_pieces(mesh: trimesh.Trimesh, limit: int = MAX_PIECES) -> list[trimesh.Trimesh] | None:
    """An exact decomposition of a closed polyhedron into convex pieces, or None.

    The mesh is taken body by body (its connected components). While a piece
    has a reflex edge, it is cut by the plane of one of the faces at such an
    edge (a cut through a reflex edge leaves it convex on both sides), and each
    side of the cut is split into its connected bodies. Of the candidate
    planes the one leaving the fewest reflex edges is taken, then the one whose
    smaller piece is largest (no slivers). Every piece returned is convex (its
    hull's volume is its own, :func:`_is_convex`) and their volumes add up to
    the mesh's. None when more than ``limit`` pieces would be needed, or when a
    piece without reflex edges is not convex after all (a degenerate cut): the
    caller falls back to V-HACD.
    """
    pieces = []
    for body in _bodies(mesh.copy()):
        sub = _convex_pieces_of_body(body, limit - len(pieces))
        if sub is None or len(pieces) + len(sub) > limit:
            return None
        pieces.extend(sub)
    total = sum(piece.volume for piece in pieces)
    if not pieces or abs(total - mesh.volume) > 1e-6 * abs(mesh.volume):
        return None
    return pieces


def _convex_pieces_of_body(mesh: trimesh.Trimesh, limit: int) -> list[trimesh.Trimesh] | None:
    """:func:`convex_pieces` of one connected body."""
    if limit < 1:
        return None
    edges = _reflex_edges(mesh)
    if len(edges) == 0:
        return [mesh] if _is_convex(mesh) else None
    best, seen = None, set()
    for edge in edges:
        for face in mesh.face_adjacency[edge]:
            normal, origin = mesh.face_normals[face], mesh.triangles[face][0]
            key = tuple(np.round(np.append(normal, normal @ origin), 9))
            if key in seen:
                continue
            seen.add(key)
            parts = _cut(mesh, normal, origin)
            if len(parts) < 2:
                continue
            score = (sum(len(_reflex_edges(part)) for part in parts), -min(p.volume for p in parts))
            if best is None or score < best[0]:
                best = (score, parts)
    if best is None:
        return None
    pieces, parts = [], best[1]
    for k, part in enumerate(parts):  # one piece at least for each part still to come
        sub = _convex_pieces_of_body(part, limit - len(pieces) - (len(parts) - 1 - k))
        if sub is None or len(pieces) + len(sub) > limit:
            return None
        pieces.extend(sub)
    return pieces


def _mesh_key(vertices_b: np.ndarray, triangles: np.ndarray, settings: str) -> str:
    """A cache key: a hash of the mesh's content and of the decomposition's settings."""
    return hashlib.sha256(
        settings.encode()
        + np.round(vertices_b, 9).tobytes()
        + np.asarray(triangles, np.int64).tobytes()
    ).hexdigest()[:16]


def exact_parts(
    vertices_b: np.ndarray, triangles: np.ndarray, cache_dir: Path, rebuild: bool = False
) -> Path | None:
    """An OBJ of the exact convex pieces of a body-frame mesh, or None (both cached: the
    answer None as a ``.none`` file).

    ``rebuild`` ignores a cached file (one Bullet did not load)."""
    cache_dir = writable_cache_dir(cache_dir)
    key = _mesh_key(vertices_b, triangles, f"{EXACT_VERSION} max_pieces={MAX_PIECES}")
    out, failed = cache_dir / f"convex_{key}.obj", cache_dir / f"convex_{key}.none"
    if not rebuild and cached_intact(out):
        return out
    if not rebuild and cached_intact(failed):  # the search for pieces takes seconds: once
        return None
    pieces = convex_pieces(trimesh.Trimesh(vertices_b, triangles, process=True), MAX_PIECES)
    if pieces is None:
        store_cached(failed, f"no exact decomposition in at most {MAX_PIECES} pieces\n")
        return None
    store_cached(out, _parts_obj(pieces))
    return out


def _parts_obj(pieces: list[trimesh.Trimesh]) -> str:
    """An OBJ of parts: one ``o`` per piece, which Bullet makes one convex hull of."""
    lines, offset = [], 1
    for k, piece in enumerate(pieces):
        lines.append(f"o piece_{k}")
        lines.extend(f"v {x:.9f} {y:.9f} {z:.9f}" for x, y, z in piece.vertices)
        lines.extend(f"f {a + offset} {b + offset} {c + offset}" for a, b, c in piece.faces)
        offset += len(piece.vertices)
    return "\n".join(lines) + "\n"


def piece_parts(parts_b: tuple[np.ndarray, ...], cache_dir: Path, rebuild: bool = False) -> Path:
    """An OBJ of the hulls of given convex pieces (body-frame vertices), cached by content:
    Bullet's mesh shape reads parts from a file only, and remembers a file by its name.

    ``rebuild`` ignores a cached file (one Bullet did not load)."""
    cache_dir = writable_cache_dir(cache_dir)
    counts = np.array([len(part) for part in parts_b])
    key = _mesh_key(np.concatenate(parts_b), counts[:, None], PIECES_VERSION)
    out = cache_dir / f"pieces_{key}.obj"
    if not rebuild and cached_intact(out):
        return out
    hulls = [trimesh.Trimesh(part, process=False).convex_hull for part in parts_b]
    store_cached(out, _parts_obj(hulls))
    return out


def vhacd_parts(
    vertices_b: np.ndarray,
    triangles: np.ndarray,
    cache_dir: Path,
    client: int,
    rebuild: bool = False,
) -> Path:
    """The V-HACD decomposition (an OBJ of convex parts) of a body-frame mesh, cached."""
    import pybullet as p

    cache_dir = writable_cache_dir(cache_dir)
    key = _mesh_key(vertices_b, triangles, f"{VHACD_VERSION} resolution={VHACD_RESOLUTION}")
    out = cache_dir / f"vhacd_{key}.obj"
    if not rebuild and cached_intact(out):
        return out
    pid = os.getpid()
    source = cache_dir / f"mesh_{key}.{pid}.obj"
    trimesh.Trimesh(vertices_b, triangles, process=False).export(source)
    log = cache_dir / "vhacd.log"
    partial = cache_dir / f"vhacd_{key}.{pid}.obj"
    try:
        with redirected_output(log):
            p.vhacd(
                str(source), str(partial), str(log),
                resolution=VHACD_RESOLUTION, physicsClientId=client,
            )  # fmt: skip
        store_cached(out, partial.read_text())
    finally:
        source.unlink(missing_ok=True)
        partial.unlink(missing_ok=True)
    return out


def _parts_shape(client: int, parts: Path, rebuild: Callable[[], Path | None]) -> int:
    """Bullet's collision shape of an OBJ of parts; a cached file that Bullet does not load
    is built again (``rebuild``) once, and read under a fresh name (Bullet remembers a
    file name that failed)."""
    import shutil

    import pybullet as p

    try:
        return p.createCollisionShape(p.GEOM_MESH, fileName=str(parts), physicsClientId=client)
    except p.error:
        rebuilt = rebuild()
        if rebuilt is None:
            raise
    fresh = rebuilt.with_name(f"{rebuilt.stem}.{os.getpid()}.reload.obj")
    shutil.copyfile(rebuilt, fresh)
    try:
        return p.createCollisionShape(p.GEOM_MESH, fileName=str(fresh), physicsClientId=client)
    finally:
        fresh.unlink(missing_ok=True)


def create_object_body(
    client: int,
    mesh: trimesh.Trimesh,
    properties: MassProperties,
    mu: float,
    pose: np.ndarray,
    cache_dir: Path | None = None,
    convex_parts: tuple[np.ndarray, ...] = (),
) -> tuple[int, str]:
    """The object's body at world pose T_WO ``pose``; returns (body id, collision shape).

    The shape is "convex hull", "source convex pieces" (``convex_parts``, the
    object-frame vertices of the convex pieces the mesh was joined from), "exact convex
    pieces" or "V-HACD"; a concave object's pieces are cached in ``cache_dir`` (None:
    :func:`default_cache_dir`).
    """
    import pybullet as p

    body_from_object = properties.body_from_object()
    rotation, translation = body_from_object[:3, :3], body_from_object[:3, 3]
    vertices_b = mesh.vertices @ rotation.T + translation
    cache_dir = default_cache_dir() if cache_dir is None else Path(cache_dir)
    if _is_convex(mesh):
        kind = "convex hull"
        shape = p.createCollisionShape(
            p.GEOM_MESH, vertices=vertices_b.tolist(), physicsClientId=client
        )
    elif convex_parts:
        kind = "source convex pieces"
        parts_b = tuple(part @ rotation.T + translation for part in convex_parts)
        rebuild = lambda: piece_parts(parts_b, cache_dir, rebuild=True)  # noqa: E731
        shape = _parts_shape(client, piece_parts(parts_b, cache_dir), rebuild)
    else:
        kind, parts = "exact convex pieces", exact_parts(vertices_b, mesh.faces, cache_dir)
        rebuild = lambda: exact_parts(vertices_b, mesh.faces, cache_dir, rebuild=True)  # noqa: E731
        if parts is None:
            kind, parts = "V-HACD", vhacd_parts(vertices_b, mesh.faces, cache_dir, client)
            rebuild = lambda: vhacd_parts(vertices_b, mesh.faces, cache_dir, client, True)  # noqa: E731
        shape = _parts_shape(client, parts, rebuild)
    visual = p.createVisualShape(
        p.GEOM_MESH,
        vertices=vertices_b.tolist(),
        indices=np.asarray(mesh.faces, int).reshape(-1).tolist(),
        rgbaColor=[0.85, 0.75, 0.55, 1.0],
        physicsClientId=client,
    )
    world_body = pose @ np.linalg.inv(body_from_object)
    position, orientation = pose_to_pybullet(world_body)
    body = p.createMultiBody(
        baseMass=properties.mass,
        baseCollisionShapeIndex=shape,
        baseVisualShapeIndex=visual,
        basePosition=position,
        baseOrientation=orientation,
        physicsClientId=client,
    )
    p.changeDynamics(
        body,
        -1,
        lateralFriction=mu,
        localInertiaDiagonal=properties.principal_moments.tolist(),
        collisionMargin=COLLISION_MARGIN,
        physicsClientId=client,
    )
    return body, kind


def push(client: int, body: int, force, torque) -> None:
    """A force through the body's centre of mass and a torque, both world frame, for one step.

    The body frame is the principal frame (its origin is the centre of mass), so
    the base position is where the force acts; with ``WORLD_FRAME``
    ``applyExternalForce`` takes that point in world coordinates. PyBullet
    clears external forces and torques after every ``stepSimulation``: call
    this before each step of the disturbance. ``applyExternalTorque`` on a base
    had WORLD_FRAME and LINK_FRAME swapped in older PyBullet (bullet3 issue
    #1949, fixed by PR #3950, 2021); tests/executor/test_simulation.py checks
    the installed one against Δv = F t / m and ΔL = τ t in world axes.
    """
    import pybullet as p

    position, _ = p.getBasePositionAndOrientation(body, physicsClientId=client)
    p.applyExternalForce(
        body, -1, [float(v) for v in force], position, p.WORLD_FRAME, physicsClientId=client
    )
    p.applyExternalTorque(
        body, -1, [float(v) for v in torque], p.WORLD_FRAME, physicsClientId=client
    )


def pose_to_pybullet(transform: np.ndarray) -> tuple[list[float], list[float]]:
    """A 4x4 transform as PyBullet's (position, quaternion xyzw)."""
    import pinocchio as pin

    quaternion = pin.Quaternion(np.ascontiguousarray(transform[:3, :3])).coeffs()
    return transform[:3, 3].tolist(), quaternion.tolist()


def pose_from_pybullet(position, orientation) -> np.ndarray:
    """PyBullet's (position, quaternion xyzw) as a 4x4 transform.

    Pinocchio's (Eigen's) quaternion conversions, not SciPy's Rotation: these
    run several times per simulation step, and SciPy's take 25 µs a call
    against 3 µs (a tenth of a box run's wall time).
    """
    import pinocchio as pin

    x, y, z, w = orientation  # the scalars straight in: no array to build (the same quaternion)
    transform = np.eye(4)
    transform[:3, :3] = pin.Quaternion(w, x, y, z).toRotationMatrix()
    transform[:3, 3] = position
    return transform
