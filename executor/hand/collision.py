"""Collision checks of the hand against the object, the table and itself.

The hand's collision shapes are the URDF's primitives (palm box, phalanx
cylinders, fingertip spheres) placed by Pinocchio; distances come from coal
(Pinocchio's collision library) against the object's triangle mesh. A triangle
mesh is a surface, so a shape wholly inside the object would be at a positive
distance from it: a winding-number test of the shape's centre catches that case.

Rules (stated in docs/hand.md):

- palm and phalanges: at least :data:`OBJECT_MARGIN` from the object and
  :data:`TABLE_MARGIN` above the table plane z = 0;
- fingertip spheres touch their contacts, so they may touch the object but
  penetrate it at most :data:`TIP_PENETRATION`, and may not go below the table;
- shapes of different digits may not overlap, and the palm box may not overlap
  a digit's proximal phalanx, distal phalanx or fingertip (self-collision, both
  at :data:`SELF_MARGIN`). A digit's base is not checked against the palm: it
  hangs from the palm by one joint whose axis lies in the palm face, so it
  always touches it (see :func:`palm_digit_shapes`).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from functools import lru_cache
from itertools import combinations

import coal
import numpy as np
import pinocchio as pin

from executor.hand.model import DIGITS, Hand
from fcgrasp.errors import FcgraspWarning

OBJECT_MARGIN = 0.001
TABLE_MARGIN = 0.001
TIP_PENETRATION = 0.0005
SELF_MARGIN = 0.0
FORCED_SLACK = 1e-9
"""How much deeper than a rule's threshold (m) a violation must be to be :func:`forced_collisions`'s
(rounding of the targets and of coal's distances)."""
FAR_SLACK = 1e-6
"""m: how much farther than a clearance a shape's lower bound on its distance to the object
(:meth:`Scene.box_distance` less :func:`bounding_radius`) must be for that clearance to be
taken as kept without asking coal (:meth:`Scene.surely_farther`; covers coal's rounding)."""


def millimetres(value: float, limit: float, decimals: int = 2) -> str:
    """``value`` (m) in mm with ``decimals`` decimals, more (up to 6) until it differs from
    ``limit`` (m) rounded alike, never "-0.0": a message compares them, and 0.998 mm against
    a 1 mm clearance read "1.00 mm", a retraction of -1e-9 m "-0.0 mm"."""
    value, limit = value * 1e3, limit * 1e3
    while decimals < 6 and round(value, decimals) == round(limit, decimals):
        decimals += 1
    return f"{round(value, decimals) + 0.0:.{decimals}f}"


@dataclass(frozen=True)
class Collision:
    """One violated clearance: ``body`` against ``other`` ("object", "table" or a body)."""

    body: str
    other: str
    distance: float
    limit: float = 0.0
    """The clearance (m) the distance is below."""

    def as_dict(self) -> dict:
        return {"body": self.body, "other": self.other, "distance_mm": self.distance * 1e3}

    def __str__(self) -> str:
        return f"{self.body} vs {self.other} ({millimetres(self.distance, self.limit)} mm)"


@dataclass(eq=False)
class Scene:
    """The object's world-frame mesh (for coal and the inside test) above the table z = 0,
    and its axis-aligned bounding box (``lower``, ``upper``)."""

    vertices: np.ndarray
    triangles: np.ndarray
    bvh: coal.BVHModelOBBRSS
    lower: np.ndarray = field(init=False, repr=False)
    upper: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.lower, self.upper = self.vertices.min(axis=0), self.vertices.max(axis=0)

    def box_distance(self, points: np.ndarray) -> np.ndarray:
        """Each point's distance to the bounding box (0 inside it): a lower bound on its
        distance to the object, which lies in the box."""
        points = np.asarray(points, dtype=float)
        outside = np.maximum(self.lower - points, 0.0) + np.maximum(points - self.upper, 0.0)
        return np.linalg.norm(outside, axis=-1)

    def surely_farther(self, centres: np.ndarray, radii: np.ndarray, clearance) -> np.ndarray:
        """Whether each sphere (``centres``, ``radii``) is farther than ``clearance`` (per
        sphere or one for all) from the object, without asking coal: its lower bound on the
        distance, the box distance less its radius, is beyond the clearance by
        :data:`FAR_SLACK` (coal's rounding)."""
        return self.box_distance(centres) - radii > np.asarray(clearance) + FAR_SLACK

    @classmethod
    def from_mesh(cls, vertices: np.ndarray, triangles: np.ndarray) -> Scene:
        vertices = np.ascontiguousarray(vertices, dtype=float)
        triangles = np.ascontiguousarray(triangles, dtype=np.int32)
        bvh = coal.BVHModelOBBRSS()
        bvh.beginModel(len(triangles), len(vertices))
        bvh.addVertices(vertices)
        bvh.addTriangles(triangles)
        bvh.endModel()
        return cls(vertices, triangles, bvh)

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Inside test by the generalised winding number (exact for closed meshes).

        Only the points in the bounding box are tested: outside it (so outside the convex
        hull) the mesh lies in a half-space of the point, whose solid angle is at most 2π,
        a winding number of at most 1/2, never inside. Each tested point's number is the
        same as when all are tested (one row of the same arrays).
        """
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        inside = np.zeros(len(points), dtype=bool)
        boxed = np.flatnonzero(self.box_distance(points) == 0.0)
        if len(boxed):
            inside[boxed] = self._winding_inside(points[boxed])
        return inside

    def _winding_inside(self, points: np.ndarray) -> np.ndarray:
        corners = self.vertices[self.triangles]  # (m, 3, 3)
        rel = corners[None, :, :, :] - points[:, None, None, :]
        a, b, c = rel[:, :, 0], rel[:, :, 1], rel[:, :, 2]
        la, lb, lc = (np.linalg.norm(v, axis=-1) for v in (a, b, c))
        numerator = np.einsum("pti,pti->pt", a, np.cross(b, c))
        denominator = (
            la * lb * lc
            + np.einsum("pti,pti->pt", a, b) * lc
            + np.einsum("pti,pti->pt", b, c) * la
            + np.einsum("pti,pti->pt", c, a) * lb
        )
        winding = np.arctan2(numerator, denominator).sum(axis=1) / (2 * np.pi)
        return np.abs(winding) > 0.5


_IDENTITY = coal.Transform3s()


def box_support_scale() -> float:
    """The factor by which coal's support function of a box scales the box's negative
    half-sides in this process (see :func:`_fix_box_support`), read from the distance of a
    2 m cube to a ball of radius 0.5 m centred 3 m from it along -x: 1.5 m less the cube's
    extra reach (the ball's support along an axis is exact)."""
    ball = coal.Transform3s(np.eye(3), np.array([-3.0, 0.0, 0.0]))
    distance = coal.distance(
        coal.Box(2.0, 2.0, 2.0), _IDENTITY, coal.Ellipsoid(0.5, 0.5, 0.5), ball,
        coal.DistanceRequest(), coal.DistanceResult(),
    )  # fmt: skip
    return 1.0 + (1.5 - float(distance))


def _fix_box_support() -> float:
    """Make this process's box support scale 1 by asking coal about a box before anything
    else does; returns the scale (:func:`box_support_scale`).

    coal 3.0's support function of a box (``getShapeSupport(const Box*, ...)``, which GJK
    and EPA call for a box against a mesh or another shape) scales the box's negative
    half-sides by a factor held in a function-local ``static const`` that the process's
    first call sets: 1 + 1e-10 if that call's direction has a zero component, else 1. Every
    later distance to the palm box carries that factor in its last bits, and the IK's steps
    amplify them, so a reach's answer depended on which box query a process made first: a
    clearance row of the palm against the object (its first GJK direction is axis-aligned
    in the box's frame: 1 + 1e-10) or a digit against the palm (turned: 1). In a batch
    worker that was the first object's, and random_urdfs 204 reached after 201 had one IK
    attempt end 7.1 mm from its target instead of 1.8 mm (docs/dataset.md). Here the first
    call is a cylinder against a box turned about all three axes, so the box gets a
    direction with no zero component: the scale is 1, and the box is the URDF's. A process
    that asked coal about a box before importing this module keeps the scale it got, which
    a warning reports.
    """
    turned = coal.Transform3s(pin.rpy.rpyToMatrix(0.3, 0.5, 0.7), np.array([1.0, 0.0, 0.0]))
    coal.distance(
        coal.Cylinder(0.1, 0.2), _IDENTITY, coal.Box(0.2, 0.2, 0.2), turned,
        coal.DistanceRequest(), coal.DistanceResult(),
    )  # fmt: skip
    scale = box_support_scale()
    if scale != 1.0:
        warnings.warn(
            f"coal was asked about a box before executor.hand.collision was imported: its box "
            f"support scale is {scale!r}, not 1 (coal keeps the first call's), so the hand's "
            "distances may differ from another process's in their last bits",
            FcgraspWarning,
            stacklevel=2,
        )
    return scale


BOX_SUPPORT_SCALE = _fix_box_support()
"""This process's box support scale (:func:`_fix_box_support`): 1 unless coal was asked about
a box before this module was imported."""


@dataclass(frozen=True)
class ObjectDistance:
    """Distance of one hand shape to the object, with the witness points (world)."""

    geometry: int
    distance: float
    on_hand: np.ndarray
    on_object: np.ndarray


def palm_index(hand: Hand) -> int:
    """The index of the palm's collision object among the hand's geometries."""
    objects = hand.collision_model.geometryObjects
    return next(k for k, obj in enumerate(objects) if obj.name.startswith("palm"))


def palm_object(hand: Hand):
    """The palm's collision object (a box on the palm frame)."""
    return hand.collision_model.geometryObjects[palm_index(hand)]


def shape_kind(hand: Hand, geometry: int) -> str:
    """ "palm", "tip" or "phalanx" for a collision geometry index."""
    name = hand.collision_model.geometryObjects[geometry].name
    if name.startswith("palm"):
        return "palm"
    return "tip" if "_tip" in name else "phalanx"


def body_name(hand: Hand, geometry: int) -> str:
    """The link name of a collision geometry (URDF names get a ``_0`` suffix)."""
    return hand.collision_model.geometryObjects[geometry].name.rsplit("_", 1)[0]


def placements(hand: Hand, data: pin.Data) -> list[pin.SE3]:
    """World placements of the collision geometries (data has frame placements)."""
    out = []
    for obj in hand.collision_model.geometryObjects:
        out.append(data.oMi[obj.parentJoint] * obj.placement)
    return out


@lru_cache(maxsize=8)
def object_rules(hand: Hand) -> tuple[np.ndarray, np.ndarray]:
    """Per collision geometry: its :func:`bounding_radius` and the least distance (m) to the
    object its rule allows (−:data:`TIP_PENETRATION` for a fingertip, else
    :data:`OBJECT_MARGIN`). Read once per hand (a Hand hashes by identity)."""
    objects = hand.collision_model.geometryObjects
    radii = np.array([bounding_radius(obj.geometry) for obj in objects])
    allowed = np.array(
        [-TIP_PENETRATION if shape_kind(hand, k) == "tip" else OBJECT_MARGIN
         for k in range(len(objects))]
    )  # fmt: skip
    return radii, allowed


def bounding_radius(geometry) -> float:
    """The radius of the smallest sphere about a box's, cylinder's or sphere's centre that
    holds it."""
    if isinstance(geometry, coal.Sphere):
        return float(geometry.radius)
    if isinstance(geometry, coal.Box):
        return float(np.linalg.norm(geometry.halfSide))
    if isinstance(geometry, coal.Cylinder):
        return float(math.hypot(geometry.radius, geometry.halfLength))
    raise TypeError(f"unsupported collision shape {type(geometry).__name__}")


def object_distances(
    hand: Hand,
    data: pin.Data,
    scene: Scene,
    geometries: list[int] | None = None,
    poses: list[pin.SE3] | None = None,
) -> list[ObjectDistance]:
    """Signed distances (negative: penetration) of hand shapes to the object's surface;
    ``poses``: :func:`placements` when the caller has them."""
    objects = hand.collision_model.geometryObjects
    poses = placements(hand, data) if poses is None else poses
    indices = range(len(objects)) if geometries is None else geometries
    request, result = coal.DistanceRequest(), coal.DistanceResult()
    out = []
    for k in indices:
        result.clear()
        distance = coal.distance(
            objects[k].geometry, poses[k], scene.bvh, _IDENTITY, request, result
        )
        out.append(
            ObjectDistance(
                k,
                float(distance),
                np.array(result.getNearestPoint1()),
                np.array(result.getNearestPoint2()),
            )
        )
    return out


def highest_point(geometry, pose: pin.SE3) -> float:
    """The highest world z of a box, cylinder (axis z) or sphere at a pose (they are symmetric)."""
    return 2.0 * float(pose.translation[2]) - lowest_point(geometry, pose)


def lowest_point(geometry, pose: pin.SE3) -> float:
    """The lowest world z of a box, cylinder (axis z) or sphere at a pose."""
    z = pose.translation[2]
    if isinstance(geometry, coal.Sphere):
        return z - geometry.radius
    rz = pose.rotation[2]  # world z components of the shape's axes
    if isinstance(geometry, coal.Box):
        return z - float(np.abs(rz) @ geometry.halfSide)
    if isinstance(geometry, coal.Cylinder):
        axial = abs(rz[2]) * geometry.halfLength
        radial = geometry.radius * np.sqrt(max(0.0, 1.0 - rz[2] ** 2))
        return z - axial - radial
    raise TypeError(f"unsupported collision shape {type(geometry).__name__}")


def find_collisions(hand: Hand, data: pin.Data, scene: Scene | None) -> list[Collision]:
    """Every clearance rule of the module docstring that the hand violates."""
    objects = hand.collision_model.geometryObjects
    poses = placements(hand, data)
    found: list[Collision] = []
    for k, obj in enumerate(objects):
        kind = shape_kind(hand, k)
        margin = 0.0 if kind == "tip" else TABLE_MARGIN
        low = lowest_point(obj.geometry, poses[k])
        if low < margin - 1e-12:
            found.append(Collision(body_name(hand, k), "table", low, margin))
    if scene is not None:
        centres = np.array([pose.translation for pose in poses])
        inside = scene.contains(centres)
        radii, allowed_of = object_rules(hand)
        # A shape surely farther than its rule asks is outside the box, so outside the
        # object: no collision, no coal query.
        near = np.flatnonzero(~scene.surely_farther(centres, radii, allowed_of))
        for item in object_distances(hand, data, scene, near.tolist(), poses):
            allowed = float(allowed_of[item.geometry])
            distance = -abs(item.distance) if inside[item.geometry] else item.distance
            if distance < allowed:
                found.append(Collision(body_name(hand, item.geometry), "object", distance, allowed))
    found.extend(_self_collisions(hand, poses))
    return found


def forced_collisions(hand: Hand, centres: np.ndarray, tolerance: float) -> list[Collision]:
    """Fingertip collisions that every configuration with its fingertip centres within
    ``tolerance`` of ``centres`` (rows = fingers 1, 2, 3, world) has, whatever the wrist and joints.

    A fingertip sphere (radius r) centred within ``tolerance`` of c_i reaches down to
    z = c_i,z + tolerance - r at best: below the table when that is negative. Two
    fingertip spheres are |c_i - c_j| + 2 tolerance - r_i - r_j apart at best (coal's
    sphere-sphere distance is that exactly, signed): an overlap when that is below
    :data:`SELF_MARGIN`. Each collision carries that best-case distance. These are
    the rules of :func:`find_collisions` for the fingertips, so a configuration that
    :func:`find_collisions` passes is never within ``tolerance`` of targets that
    this function rejects: reach rejects such targets before any IK.
    """
    objects = hand.collision_model.geometryObjects
    tips = [
        next(k for k, obj in enumerate(objects) if obj.name.startswith(digit + "_tip"))
        for digit in DIGITS
    ]
    radii = [float(objects[k].geometry.radius) for k in tips]
    centres = np.asarray(centres, dtype=float).reshape(3, 3)
    found = []
    for k, centre, radius in zip(tips, centres, radii, strict=True):
        low = float(centre[2]) + tolerance - radius
        if low < -1e-12 - FORCED_SLACK:
            found.append(Collision(body_name(hand, k), "table", low))
    for (i, a), (j, b) in combinations(enumerate(tips), 2):
        gap = float(np.linalg.norm(centres[i] - centres[j])) + 2 * tolerance - radii[i] - radii[j]
        if gap < SELF_MARGIN - FORCED_SLACK:
            found.append(Collision(body_name(hand, a), body_name(hand, b), gap, SELF_MARGIN))
    return found


def palm_digit_shapes(hand: Hand) -> list[int]:
    """The digit shapes checked against the palm box: all but those one joint from the palm.

    A shape whose joint hangs directly from the palm (the ``*_base`` cylinders:
    the abduction joint sits on the palm face) always touches the palm, so it is
    left out. The proximal phalanges are checked: their joint is 15 mm above the
    palm face and their radius 9 mm, so over the whole abduction x flexion range
    they stay at least 6 mm from the palm (measured with coal, the minimum at
    90 deg flexion; 9.8-11.5 mm in the shipped scenarios' IK solutions). They
    are checked anyway, at no cost to a legitimate pose. The distal phalanges
    and fingertips can curl into the palm within the joint limits.
    """
    model = hand.model
    palm = palm_object(hand)
    return [
        k
        for k, obj in enumerate(hand.collision_model.geometryObjects)
        if obj.name.startswith(tuple(digit + "_" for digit in DIGITS))
        and obj.parentJoint != palm.parentJoint
        and model.parents[obj.parentJoint] != palm.parentJoint
    ]


def _self_collisions(hand: Hand, poses: list[pin.SE3]) -> list[Collision]:
    """Overlaps between shapes of different digits and between the palm and a digit."""
    objects = hand.collision_model.geometryObjects
    by_digit = {
        digit: [k for k, obj in enumerate(objects) if obj.name.startswith(digit + "_")]
        for digit in DIGITS
    }
    pairs = [
        (i, j)
        for first, second in combinations(DIGITS, 2)
        for i in by_digit[first]
        for j in by_digit[second]
    ]
    pairs += [(j, palm_index(hand)) for j in palm_digit_shapes(hand)]
    request, result = coal.DistanceRequest(), coal.DistanceResult()
    found = []
    for i, j in pairs:
        result.clear()
        d = coal.distance(
            objects[i].geometry, poses[i], objects[j].geometry, poses[j], request, result
        )
        if d < SELF_MARGIN:
            found.append(Collision(body_name(hand, i), body_name(hand, j), float(d), SELF_MARGIN))
    return found
