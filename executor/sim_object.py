"""The grasped object as a PyBullet body: collision shape, mass, inertia and friction.

Frames. The **object frame** O is the mesh's (docs: DESIGN.md). PyBullet puts a
body's frame at its centre of mass, so the body frame B is the **principal
frame**: origin at the centre of mass c, axes the principal axes R_p of the
inertia tensor (uniform density, trimesh). A vertex is v_B = R_pᵀ (v_O − c),
and T_WO = T_WB · T_BO with T_BO = (R_pᵀ, −R_pᵀ c).

Collision shape: a convex mesh is the convex hull of its vertices
(``GEOM_MESH`` with ``vertices=``, which Bullet hulls); a concave one is split by
V-HACD (``pybullet.vhacd``) into convex parts, cached on disk by a hash of the
mesh so the decomposition runs once per mesh; V-HACD's console chatter goes to
a log file beside the cache, not to our stdout/stderr.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

WOOD_DENSITY = 700.0
"""kg/m³, the default density of a scenario's object."""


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


def mass_properties(mesh: trimesh.Trimesh, mass: float) -> MassProperties:
    """Uniform-density mass properties of a closed mesh scaled to ``mass``."""
    volume = float(mesh.volume)
    inertia = np.asarray(mesh.moment_inertia, dtype=float) * (mass / (mesh.mass or volume))
    moments, axes = np.linalg.eigh(0.5 * (inertia + inertia.T))
    if np.linalg.det(axes) < 0:
        axes[:, 2] *= -1.0
    return MassProperties(float(mass), np.asarray(mesh.center_mass, float), axes, moments)


@contextlib.contextmanager
def redirected_output(path: Path) -> Iterator[None]:
    """Send the process's fd 1 and 2 (C-level prints included) to ``path`` for a while."""
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    saved = [os.dup(1), os.dup(2)]
    with open(path, "ab") as sink:
        os.dup2(sink.fileno(), 1)
        os.dup2(sink.fileno(), 2)
        try:
            yield
        finally:
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            for fd in saved:
                os.close(fd)


def _is_convex(mesh: trimesh.Trimesh) -> bool:
    hull = mesh.convex_hull
    return bool(abs(hull.volume - mesh.volume) <= 1e-6 * max(hull.volume, 1e-12))


def vhacd_parts(
    vertices_b: np.ndarray, triangles: np.ndarray, cache_dir: Path, client: int
) -> Path:
    """The V-HACD decomposition (an OBJ of convex parts) of a body-frame mesh, cached."""
    import pybullet as p

    key = hashlib.sha256(
        np.round(vertices_b, 9).tobytes() + np.asarray(triangles, np.int64).tobytes()
    ).hexdigest()[:16]
    cache_dir.mkdir(parents=True, exist_ok=True)
    out = cache_dir / f"vhacd_{key}.obj"
    if out.exists():
        return out
    source = cache_dir / f"mesh_{key}.obj"
    trimesh.Trimesh(vertices_b, triangles, process=False).export(source)
    log = cache_dir / "vhacd.log"
    partial = cache_dir / f"vhacd_{key}.{os.getpid()}.obj"
    with redirected_output(log):
        p.vhacd(str(source), str(partial), str(log), resolution=100000, physicsClientId=client)
    partial.replace(out)  # atomic: parallel runs never read a half-written file
    return out


def create_object_body(
    client: int,
    mesh: trimesh.Trimesh,
    properties: MassProperties,
    mu: float,
    pose: np.ndarray,
    cache_dir: Path,
) -> tuple[int, bool]:
    """The object's body at world pose T_WO ``pose``; returns (body id, convex?)."""
    import pybullet as p

    body_from_object = properties.body_from_object()
    vertices_b = mesh.vertices @ body_from_object[:3, :3].T + body_from_object[:3, 3]
    convex = _is_convex(mesh)
    if convex:
        shape = p.createCollisionShape(
            p.GEOM_MESH, vertices=vertices_b.tolist(), physicsClientId=client
        )
    else:
        parts = vhacd_parts(vertices_b, np.asarray(mesh.faces), cache_dir, client)
        shape = p.createCollisionShape(p.GEOM_MESH, fileName=str(parts), physicsClientId=client)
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
        physicsClientId=client,
    )
    return body, convex


def pose_to_pybullet(transform: np.ndarray) -> tuple[list[float], list[float]]:
    """A 4x4 transform as PyBullet's (position, quaternion xyzw)."""
    from scipy.spatial.transform import Rotation

    return (
        transform[:3, 3].tolist(),
        Rotation.from_matrix(transform[:3, :3]).as_quat().tolist(),
    )


def pose_from_pybullet(position, orientation) -> np.ndarray:
    """PyBullet's (position, quaternion xyzw) as a 4x4 transform."""
    from scipy.spatial.transform import Rotation

    transform = np.eye(4)
    transform[:3, :3] = Rotation.from_quat(orientation).as_matrix()
    transform[:3, 3] = position
    return transform
