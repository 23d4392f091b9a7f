"""A plan checked against its mesh: contacts on their faces, support faces on the table.

A plan file edited by hand, or read at another ``object.scale`` than it was made
at, put the fingertips on points off the object, and reach answered
"unreachable" (exit 1) for what is bad input (exit 2). Every contact must lie on
a face of the scaled mesh (the one its ``face`` names, when it names one) within
:data:`ON_FACE`, its normal within :data:`NORMAL_ANGLE` of that face's inward
normal; every support face must lie on the table at the resting pose.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from shapely.geometry import Point, Polygon

from executor.plans.object_pose import object_pose
from fcgrasp.errors import InputError

if TYPE_CHECKING:  # the pose type only: checking contacts (fcgrasp check) loads no Pinocchio
    import pinocchio as pin

    from fcgrasp.polyhedron import Polyhedron

ON_FACE = 1e-4
"""m: how far a planned contact may be from its face (plans are written to 12 digits)."""
NORMAL_ANGLE = math.radians(0.5)
"""rad: how far a planned contact normal may be from its face's inward normal."""


def face_distance(face, point: np.ndarray) -> float:
    """Distance (m) from ``point`` to the face: off its plane and, in it, off its polygon."""
    frame = face.frame[:2]

    def flat(points) -> np.ndarray:
        return (np.asarray(points, dtype=float) - face.centroid) @ frame.T

    polygon = Polygon(flat(face.vertices), [flat(hole) for hole in face.holes])
    off_plane = float(face.normal @ point - face.offset)
    return math.hypot(off_plane, polygon.distance(Point(flat(point))))


def _offset(face, point: np.ndarray, normal: np.ndarray) -> tuple[float, float]:
    """Distance (m) and normal angle (rad) of a contact from a face; on a planar patch
    (``face.spread`` > 0) from the nearest of its true triangles, whose normal the planner
    gave the contact (fcgrasp.patches.surface_contact)."""
    if not face.spread:
        return face_distance(face, point), _angle(face.normal, normal)
    import trimesh

    triangles = np.asarray(face.triangles, dtype=float)
    cross = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    lengths = np.linalg.norm(cross, axis=1)
    solid = lengths > 0
    triangles, inward = triangles[solid], -cross[solid] / lengths[solid, None]
    closest = trimesh.triangles.closest_point(triangles, np.repeat([point], len(triangles), 0))
    distances = np.linalg.norm(closest - point, axis=1)
    angles = np.arccos(np.clip(inward @ np.asarray(normal, dtype=float), -1.0, 1.0))
    fits = (distances <= ON_FACE) & (angles <= NORMAL_ANGLE)
    best = int(np.flatnonzero(fits)[0]) if fits.any() else int(np.argmin(distances))
    return float(distances[best]), float(angles[best])


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    return math.acos(float(np.clip(a @ b, -1.0, 1.0)))


def check_contacts(polyhedron, grasps, name: str, scale: float) -> None:
    """:class:`InputError` unless every contact of ``grasps`` (PlannedGrasp, fingers as
    planned) lies on its face of ``polyhedron`` with that face's inward normal."""
    faces = polyhedron.faces
    for grasp in grasps:
        for i, (point, normal) in enumerate(zip(grasp.points, grasp.normals, strict=True)):
            where = f"{name}: grasps[{grasp.index}] finger {i + 1}"
            named = None if grasp.faces is None else grasp.faces[i]
            if named is not None and not 0 <= named < len(faces):
                raise InputError(
                    f"{where}: face {named} does not exist (faces are 0..{len(faces) - 1})"
                )
            near = faces if named is None else [faces[named]]
            off = [(*_offset(f, point, normal), f.id) for f in near]
            if any(d <= ON_FACE and a <= NORMAL_ANGLE for d, a, _ in off):
                continue
            distance, angle, face = min(off)
            raise InputError(
                f"{where}: the contact {(np.round(point, 6) + 0.0).tolist()} with normal "
                f"{(np.round(normal, 6) + 0.0).tolist()} is not on "
                f"{'its' if named is not None else 'any'} face of the mesh at scale {scale:g} "
                f"(face {face}: {distance * 1e3:.3g} mm off it, normal {math.degrees(angle):.3g} "
                f"deg from its inward normal; at most {ON_FACE * 1e3:g} mm, "
                f"{math.degrees(NORMAL_ANGLE):g} deg)"
            )


def check_support_on_table(polyhedron, rotation, translation, support_faces) -> None:
    """:class:`InputError` unless every support face, in the order given, lies on z = 0
    with the object at (``rotation``, ``translation``)."""
    tolerance = 1e-6 * polyhedron.size  # of the object's diameter
    for face in support_faces:
        heights = (polyhedron.faces[face].vertices @ rotation.T)[:, 2] + translation[2]
        if np.abs(heights).max() > tolerance:
            raise InputError(
                f"plan: the object cannot rest on its support faces {list(support_faces)}: "
                f"face {face} stays {heights.max() * 1e3:.1f} mm above the table (not on the "
                "convex hull, or not coplanar with the others); give --object-pose"
            )


def resting_on_support(
    polyhedron: Polyhedron, support_faces: tuple[int, ...] | None = None
) -> pin.SE3:
    """The pose a plan was made for: the object resting on its support faces at z = 0.

    ``support_faces`` in the plan's order (default: the polyhedron's, sorted). The
    planner kept the fingers off those faces because they lie on the table. When
    there are none, or one of them is the mesh's own bottom, the mesh stands as it
    is; otherwise it is turned onto the first (:func:`fcgrasp.support.pose_on_face`).
    Either way every support face must then lie on z = 0
    (:func:`check_support_on_table`). That is the pose of a run up
    to a turn about z and a shift along the table, which leave reachability
    unchanged (the wrist is free).
    """
    import pinocchio as pin

    from fcgrasp.support import pose_on_face, table_support_faces

    if support_faces is None:
        support_faces = polyhedron.support_faces
    vertices = np.asarray(polyhedron.vertices, dtype=float)
    standing = table_support_faces(polyhedron.faces, vertices, polyhedron.angle_tolerance)
    if not support_faces or set(support_faces) & set(standing):
        pose = object_pose(None, float(vertices[:, 2].min()))  # as it stands, lowest on z = 0
    else:
        transform = pose_on_face(polyhedron, support_faces[0])
        pose = pin.SE3(transform[:3, :3], transform[:3, 3])
    check_support_on_table(polyhedron, pose.rotation, pose.translation, support_faces)
    return pose
