"""URDF objects: the mesh, its scale and origin, and the mass properties of a one-link robot.

An object URDF (pybullet_data's ``random_urdfs``, most object datasets) is one
link with a ``<collision>`` mesh, a ``<visual>`` mesh and an ``<inertial>``.
The planner takes the collision geometry, or the visual one when the link has
no collision mesh, with the element's ``scale`` and ``<origin>``; the link
frame is the object frame. Several links, several meshes or none, and
primitive shapes (box, cylinder, sphere) are refused: each is a different
object than one polyhedron.
"""

from __future__ import annotations

import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fcgrasp.errors import MeshError


@dataclass(frozen=True)
class UrdfObject:
    """What an object URDF says of its one link, in the link frame (metres, kilograms).

    ``transform`` (4, 4) maps the mesh file's (scaled) coordinates into the link
    frame; ``scale`` is the mesh element's per-axis scale. ``center_of_mass``,
    ``mass`` and ``inertia`` (3, 3, about the centre of mass) come from
    ``<inertial>``, None when it is missing.
    """

    path: Path
    mesh: Path
    geometry: str
    scale: np.ndarray
    transform: np.ndarray
    mass: float | None
    center_of_mass: np.ndarray | None
    inertia: np.ndarray | None


def read_urdf(path: str | Path) -> UrdfObject:
    """Read an object URDF; :class:`~fcgrasp.errors.MeshError` names what is wrong."""
    path = Path(path)
    try:
        root = ElementTree.parse(path).getroot()
    except (ElementTree.ParseError, OSError) as error:
        raise MeshError(f"{path}: cannot read the URDF ({error})") from None
    if root.tag != "robot":
        raise MeshError(f"{path}: not a URDF (its root element is <{root.tag}>, not <robot>)")
    links = root.findall("link")
    if len(links) != 1:
        raise MeshError(f"{path}: the URDF has {len(links)} links; an object URDF has exactly one")
    link = links[0]
    geometry, element = _geometry(path, link)
    mesh_element = element.find("geometry/mesh")
    filename = mesh_element.get("filename", "").strip()
    if not filename:
        raise MeshError(f"{path}: the {geometry} mesh has no filename")
    mesh = _resolve(path, filename)
    scale = _floats(path, mesh_element.get("scale", "1 1 1"), f"{geometry} mesh scale", 3)
    if not (np.isfinite(scale).all() and (scale > 0).all()):
        raise MeshError(f"{path}: the {geometry} mesh scale must be positive, got {scale.tolist()}")
    transform = _origin(path, element.find("origin"), geometry)
    transform[:3, :3] = transform[:3, :3] @ np.diag(scale)
    mass, center, inertia = _inertial(path, link.find("inertial"))
    return UrdfObject(path, mesh, geometry, scale, transform, mass, center, inertia)


def _geometry(path: Path, link) -> tuple[str, ElementTree.Element]:
    """The collision element with a mesh, else the visual one."""
    for kind in ("collision", "visual"):
        elements = link.findall(kind)
        meshes = [e for e in elements if e.find("geometry/mesh") is not None]
        if len(meshes) > 1:
            raise MeshError(
                f"{path}: the link has {len(meshes)} {kind} meshes; one mesh is one object"
            )
        if meshes:
            return kind, meshes[0]
        shapes = [child.tag for e in elements for child in e.findall("geometry/*")]
        if shapes:
            raise MeshError(
                f"{path}: the link's {kind} geometry is a {shapes[0]}, not a mesh; "
                "the planner takes polyhedral meshes"
            )
    raise MeshError(f"{path}: the link has no collision or visual mesh")


def _resolve(path: Path, filename: str) -> Path:
    """A mesh filename relative to the URDF's folder (``file://`` and ``package://`` stripped)."""
    for prefix in ("file://", "package://"):
        if filename.startswith(prefix):
            filename = filename[len(prefix) :]
            if prefix == "package://":
                filename = filename.split("/", 1)[-1]
    mesh = Path(filename)
    if not mesh.is_absolute():
        mesh = path.parent / mesh
    if not mesh.is_file():
        raise MeshError(f"{path}: its mesh {filename!r} is not a file ({mesh})")
    return mesh


def _origin(path: Path, element, what: str) -> np.ndarray:
    """The 4x4 transform of an ``<origin xyz rpy>`` element (fixed-axis roll, pitch, yaw)."""
    transform = np.eye(4)
    if element is None:
        return transform
    xyz = _floats(path, element.get("xyz", "0 0 0"), f"{what} origin xyz", 3)
    roll, pitch, yaw = _floats(path, element.get("rpy", "0 0 0"), f"{what} origin rpy", 3)
    cr, sr, cp, sp, cy, sy = (
        np.cos(roll),
        np.sin(roll),
        np.cos(pitch),
        np.sin(pitch),
        np.cos(yaw),
        np.sin(yaw),
    )
    transform[:3, :3] = np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )
    transform[:3, 3] = xyz
    return transform


def _inertial(path: Path, element):
    """Mass, centre of mass and inertia tensor of ``<inertial>`` (Nones when missing)."""
    if element is None:
        return None, None, None
    mass_element = element.find("mass")
    mass = None
    if mass_element is not None:
        (mass,) = _floats(path, mass_element.get("value", ""), "inertial mass", 1)
        if not (np.isfinite(mass) and mass > 0):
            raise MeshError(f"{path}: the inertial mass must be positive, got {mass}")
        mass = float(mass)
    center = _origin(path, element.find("origin"), "inertial")[:3, 3]
    inertia = None
    tensor = element.find("inertia")
    if tensor is not None:
        keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
        values = [_floats(path, tensor.get(k, "0"), f"inertia {k}", 1)[0] for k in keys]
        ixx, ixy, ixz, iyy, iyz, izz = values
        inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    return mass, center, inertia


def _floats(path: Path, text: str, what: str, count: int) -> np.ndarray:
    """``count`` numbers from an attribute, else :class:`MeshError` naming it."""
    try:
        values = np.array([float(word) for word in text.split()])
    except ValueError:
        raise MeshError(f"{path}: the {what} must be {count} number(s), got {text!r}") from None
    if len(values) != count or not np.isfinite(values).all():
        raise MeshError(f"{path}: the {what} must be {count} finite number(s), got {text!r}")
    return values
