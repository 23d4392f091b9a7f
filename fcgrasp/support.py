"""Support faces and resting poses: how the object stands on the table.

The table is the plane z = min z of the object frame and gravity is along -z
(DESIGN.md). The faces lying in that plane carry the object and cannot be
contacted by a finger.
"""

from __future__ import annotations

import numpy as np
from shapely.geometry import Point, Polygon

from fcgrasp.faces import group_faces
from fcgrasp.polyhedron import Face, Polyhedron
from fcgrasp.tolerances import object_diameter

TABLE_NORMAL_TOLERANCE = np.radians(0.5)
"""A support face's inward normal is within this angle of +z (radians)."""

HULL_COPLANAR_TOLERANCE = np.radians(0.01)
"""Adjacent convex-hull triangles within this angle form one resting facet (radians)."""


def table_support_faces(
    faces: tuple[Face, ...], vertices: np.ndarray, angle_tolerance: float = 0.0
) -> tuple[int, ...]:
    """Ids of the faces lying in the table plane z = min z, inward normal +z.

    A face grouped from triangles up to ``angle_tolerance`` apart (radians) is
    only that flat: its corners may stand up to its extent times
    sin(angle_tolerance) off its plane (a scanned or noisy bottom), so that
    much is allowed above z = min z, besides 1e-6 of the object's size; a planar
    patch (:mod:`fcgrasp.patches`) is allowed its normals' spread instead when larger.

    This is the rule for a mesh as it stands (the planner's support faces). A run
    places the object by its scenario's pose and uses its own, looser rule on
    purpose (``executor.run.support_faces_at``): a pose typed by hand is rounded,
    so the face it rests on is tilted and off z = 0 by a fraction of a millimetre,
    which this exact test of every corner would refuse (the shipped box rolled by
    0.001 rad has no support face by this rule, its bottom by the run's).
    """
    z_min = float(vertices[:, 2].min())
    exact = 1e-6 * object_diameter(vertices)
    support = []
    for face in faces:
        extent = float(np.ptp(face.vertices, axis=0).max())
        tolerance = exact + extent * np.sin(max(angle_tolerance, face.spread))
        if face.normal[2] > np.cos(TABLE_NORMAL_TOLERANCE) and np.all(
            np.abs(face.vertices[:, 2] - z_min) <= tolerance
        ):
            support.append(face.id)
    return tuple(support)


def stable_resting_rotation(polyhedron: Polyhedron) -> np.ndarray:
    """The rotation (3x3) that puts the object on its most stable facet.

    Candidates are the facets of the convex hull whose supporting polygon
    contains the projection of the centre of mass; the most stable is the one
    whose centre of mass is lowest above it (least potential energy), ties
    broken by the larger distance from the projected centre of mass to the
    facet's boundary, then in favour of the facet the mesh stands on as given
    (a box standing on its bottom stays so, not on its equally stable top),
    then by facet order; heights compare to 1e-9 m. Deterministic: no sampling.
    """
    hull = polyhedron.convex_hull
    com = polyhedron.center_of_mass
    # Planar facets of the hull, single triangles included (trimesh's ``facets`` omits them).
    labels = group_faces(hull, HULL_COPLANAR_TOLERANCE)
    outward = np.zeros((int(labels.max()) + 1, 3))
    np.add.at(outward, labels, hull.face_normals * hull.area_faces[:, None])
    best_key, best_rotation = None, None
    for facet_index, normal in enumerate(outward):
        triangles = hull.faces[labels == facet_index]
        rotation = _rotation_taking(normal, np.array([0.0, 0.0, -1.0]))
        points = hull.vertices[np.unique(triangles)] @ rotation.T
        outline = Polygon(points[:, :2]).convex_hull
        centre = Point((rotation @ com)[:2])
        if not outline.contains(centre):
            continue
        height = float((rotation @ com)[2] - points[:, 2].mean())
        moved = not np.allclose(rotation, np.eye(3), atol=1e-12)
        key = (round(height, 9), -outline.exterior.distance(centre), moved, facet_index)
        if best_key is None or key < best_key:
            best_key, best_rotation = key, rotation
    if best_rotation is None:  # every hull facet tips: keep the pose as given
        return np.eye(3)
    return best_rotation


def resting_pose(polyhedron: Polyhedron) -> np.ndarray:
    """A 4x4 transform putting the object on its most stable facet, resting on z = 0."""
    return _on_table(polyhedron, stable_resting_rotation(polyhedron))


def pose_on_face(polyhedron: Polyhedron, face_id: int) -> np.ndarray:
    """A 4x4 transform resting the object on a face: its inward normal up, lowest point z = 0.

    The shortest rotation that turns the face's inward normal to +z (none when
    it is within :data:`TABLE_NORMAL_TOLERANCE` of +z already, so a mesh that
    stands on that face keeps its frame); the same rotation as
    :func:`resting_pose` for a resting facet.
    """
    normal = polyhedron.faces[face_id].normal
    up = np.array([0.0, 0.0, 1.0])
    flat = normal @ up > np.cos(TABLE_NORMAL_TOLERANCE)
    return _on_table(polyhedron, np.eye(3) if flat else _rotation_taking(normal, up))


def _on_table(polyhedron: Polyhedron, rotation: np.ndarray) -> np.ndarray:
    """The 4x4 transform of ``rotation`` that puts the object's lowest point on z = 0."""
    transform = np.eye(4)
    transform[:3, :3] = rotation
    transform[2, 3] = -float((polyhedron.vertices @ rotation.T)[:, 2].min())
    return transform


def _rotation_taking(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The shortest rotation taking unit vector ``a`` to unit vector ``b``."""
    a = a / np.linalg.norm(a)
    axis = np.cross(a, b)
    sine, cosine = np.linalg.norm(axis), float(a @ b)
    if sine < 1e-12:
        if cosine > 0:
            return np.eye(3)
        perpendicular = np.eye(3)[int(np.argmin(np.abs(a)))]
        axis = np.cross(a, perpendicular)
        axis /= np.linalg.norm(axis)
        return 2.0 * np.outer(axis, axis) - np.eye(3)
    axis /= sine
    skew = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + sine * skew + (1 - cosine) * skew @ skew
