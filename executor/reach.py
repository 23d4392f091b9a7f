"""Reachability of planned grasps: can the hand put its fingertips on the contacts?

A grasp is **reachable** when the IK (:mod:`executor.ik`) finds a wrist pose and
finger joint values, inside the joint limits, such that

1. every fingertip-sphere centre is within ``position_tolerance`` (0.5 mm) of
   its target c_i = P_i - r n_i (the sphere touches P_i from outside);
2. every pad direction is within ``pad_limit`` (60 deg) of its contact's inward
   normal, so the contact lies on the pad side of the fingertip;
3. nothing collides (:mod:`executor.hand_collision`): palm and phalanges clear
   of the object and above the table z = 0 by 1 mm, fingertips not into the
   object by more than 0.5 mm nor below the table, no two digits overlapping
   and no digit (beyond its base) overlapping the palm.

Before any IK, a grasp whose thumb-to-finger (or finger-to-finger) target
distance exceeds the hand's span is rejected with that reason, and so is one
whose finger order puts the palm under the table: fingers 1 and 2 decide which
side of the contacts the palm is on (docs/hand.md), and when every IK start
(the Fig. 1a hand fitted to the targets, and its turns) has the palm wholly
below z = 0, the IK could only fight the table clearance (it spent 200
iterations, 0.9 s, on the box's top grasp). Fingers 1 and 2 swapped put the
palm on the other side. Last, a grasp whose targets force a fingertip collision
(:func:`executor.hand_collision.forced_collisions`: a fingertip target less than
r - 0.5 mm above the table, or two closer than 2r - 1 mm) is rejected: no
configuration within the tolerance of those targets passes rule 3, so the IK
could only spend its 5 starts on it (321 iterations, 3 s, for the shipped cube
at 0.3 scale, whose side contacts are 7.5 mm up; 1200, 25-52 s, before the
world-axis fingertip task).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from executor.force_problem import finite_array
from executor.hand import Hand
from executor.hand_collision import Scene, forced_collisions, highest_point, palm_object
from executor.ik import IKOptions, IKResult, Targets, solve_grasp_ik, start_poses
from executor.json_fields import JsonFields
from executor.kinematics import fingertips
from executor.object_pose import TABLE_TOLERANCE, check_pose_values
from executor.plan_file import (
    PlannedContacts,
    check_unit_normal,
    grasp_contacts,
    planned_grasps,
)
from fcgrasp.errors import InputError
from fcgrasp.faces import DEFAULT_ANGLE_TOLERANCE
from fcgrasp.limits import check_mu, normal_lengths

if TYPE_CHECKING:
    from fcgrasp.planner import Plan as PlannerPlan
    from fcgrasp.polyhedron import Polyhedron


@dataclass(frozen=True)
class PlannedGrasp:
    """One grasp of a plan: contact points and inward normals (object frame), rows = fingers 1-3."""

    index: int
    points: np.ndarray
    normals: np.ndarray
    fingers_swapped: bool = False
    faces: tuple[int | None, ...] | None = None
    """The face id each contact names (plan files), None where it names none."""

    def with_fingers_swapped(self) -> PlannedGrasp:
        """The same contacts with fingers 1 and 2 exchanged: the palm on the other side."""
        order = [1, 0, 2]
        faces = None if self.faces is None else tuple(self.faces[i] for i in order)
        return PlannedGrasp(
            self.index, self.points[order], self.normals[order], not self.fingers_swapped, faces
        )


@dataclass(frozen=True)
class Plan:
    """What reach needs from a planner's JSON: the object's mesh and the ranked grasps."""

    source: str
    scale: float
    grasps: tuple[PlannedGrasp, ...]
    support_faces: tuple[int, ...] = ()
    angle_tolerance: float = DEFAULT_ANGLE_TOLERANCE
    name: str = "plan"
    """The plan file, for messages."""


@dataclass(frozen=True)
class Report:
    """The reachability of one grasp (world frame, SI units; degrees where named _deg)."""

    grasp_index: int
    reachable: bool
    reason: str | None
    fingers_swapped: bool = False
    q: np.ndarray | None = None
    targets: Targets | None = None
    tips: np.ndarray | None = None
    errors: np.ndarray | None = None
    pad_angles: np.ndarray | None = None
    joint_margins: dict[str, float] = field(default_factory=dict)
    collisions: tuple = ()
    iterations: int = 0
    seconds: float = 0.0
    start: int | None = None


def parse_plan(document: dict, base: Path | None = None, fields: JsonFields | None = None) -> Plan:
    """The object and the grasps (in rank order) of a planner JSON document (schema 1).

    Read with JSON's types (:mod:`executor.plan_file`); ``fields`` names the
    file in the errors (default: "plan"). A relative mesh path that does not
    exist as given is taken relative to ``base``, the plan file's directory.
    The mesh is reloaded with the plan's ``angle_tolerance`` (radians), so that
    its face ids are the plan's.
    """
    fields = fields or JsonFields(Path("plan"))
    fields.schema(document)
    obj = fields.field(document, "object")
    _check_physics(document, obj, fields)
    source = fields.field(obj, "source", "object")
    if not isinstance(source, str) or not source:
        raise fields.error("object.source", "a mesh file name", source)
    scale = fields.number(obj.get("scale", 1.0), "object.scale")
    if not (math.isfinite(scale) and scale > 0):
        raise fields.error("object.scale", "a positive finite number", scale)
    grasps = tuple(
        _planned_grasp(
            grasp_contacts(fields, grasp, key), k, fields, _contact_faces(fields, grasp, key)
        )
        for k, grasp in enumerate(planned_grasps(document, fields))
        for key in [f"grasps[{k}]"]
    )
    support = obj.get("support_faces", [])
    if not isinstance(support, list):
        raise fields.error("object.support_faces", "a list of face ids", support)
    support_faces = tuple(
        fields.integer(face, f"object.support_faces[{k}]") for k, face in enumerate(support)
    )
    angle = obj.get("angle_tolerance", DEFAULT_ANGLE_TOLERANCE)
    angle = fields.number(angle, "object.angle_tolerance")
    if not 0 <= angle < math.pi / 2:
        raise fields.error("object.angle_tolerance", "an angle in [0, pi/2) radians", angle)
    mesh = _mesh_path(source, base, fields)
    return Plan(mesh, scale, grasps, support_faces, angle, str(fields.source))


def _check_physics(document: dict, obj: dict, fields: JsonFields) -> None:
    """InputError for a ``mu`` or ``object.center_of_mass`` that check and forces refuse.

    reach uses neither, but a plan they refuse (NaN centre of mass, mu = 0) is bad
    input for every command. Either may be absent (a hand-made plan for reach).
    """
    mu = fields.number(document["mu"], "'mu'") if "mu" in document else None
    com = obj.get("center_of_mass")
    com = None if com is None else fields.vector(com, 3, "object.center_of_mass")
    try:
        if mu is not None:
            check_mu(mu)
        if com is not None:
            finite_array(com, "the centre of mass")
    except InputError as error:
        raise InputError(f"{fields.source}: {error}") from None


def _contact_faces(fields: JsonFields, grasp: dict, key: str) -> tuple[int | None, ...]:
    """The ``face`` each contact of a grasp names (an integer, or absent), fingers 1, 2, 3."""
    faces = {}
    for k, contact in enumerate(grasp["contacts"]):  # grasp_contacts checked their shape
        face = contact.get("face")
        faces[contact["finger"]] = (
            None if face is None else fields.integer(face, f"{key}.contacts[{k}].face")
        )
    return tuple(faces[f] for f in (1, 2, 3))


def _mesh_path(source: str, base: Path | None, fields: JsonFields) -> str:
    """The plan's mesh file: as given, else beside the plan file; an error naming both."""
    path = Path(source)
    if path.is_file():
        return source
    beside = None if base is None or path.is_absolute() else base / path
    if beside is not None and beside.is_file():
        return str(beside)
    where = f" (nor {beside})" if beside is not None else ""
    raise InputError(f"{fields.source}: object.source {source}: no such file{where}")


def from_planner(planned: PlannerPlan, scale: float) -> Plan:
    """The reach stage's view of a plan in memory: its mesh and verified grasps.

    ``scale`` is the one the polyhedron was loaded with: reach reloads the mesh.
    """
    grasps = tuple(
        PlannedGrasp(
            k, np.array(grasp.points, dtype=float), grasp.normals, faces=grasp.face_set.ids
        )
        for k, grasp in enumerate(planned.grasps)
    )
    polyhedron = planned.polyhedron
    return Plan(
        polyhedron.source, scale, grasps, polyhedron.support_faces, polyhedron.angle_tolerance
    )


def _planned_grasp(
    contacts: PlannedContacts, index: int, fields: JsonFields, faces: tuple | None = None
) -> PlannedGrasp:
    """A grasp's contacts as arrays; each normal of length 1 within
    :data:`executor.plan_file.UNIT_TOLERANCE` (as check and forces read it), made unit."""
    points, normals = np.array(contacts.points), np.array(contacts.normals)
    where = f"{fields.source}: grasps[{index}]"
    if not (np.isfinite(points).all() and np.isfinite(normals).all()):
        raise InputError(f"{where}: contact points and normals must be finite")
    try:
        lengths = normal_lengths(normals)
    except InputError as error:
        raise InputError(f"{where}: {error}") from None
    for i, normal in enumerate(normals.tolist()):
        check_unit_normal(normal, f"{where}: the normal of finger {i + 1}")
    return PlannedGrasp(index, points, normals / lengths[:, None], faces=faces)


def object_pose(values: list[float] | None, min_z: float) -> pin.SE3:
    """World pose of the object: X Y Z ROLL PITCH YAW (m, rad), or on the table by default."""
    if values is None:
        return pin.SE3(np.eye(3), np.array([0.0, 0.0, -min_z]))
    values = check_pose_values(values, "object pose")
    return pin.SE3(pin.rpy.rpyToMatrix(*values[3:]), np.array(values[:3]))


def hand_span(hand: Hand) -> float:
    """An upper bound on the distance between two fingertip centres of different digits.

    The distance between the two farthest digit bases plus twice the base-to-tip
    length of a straight digit (triangle inequality).
    """
    model = hand.model
    data = model.createData()
    pin.forwardKinematics(model, data, hand.configuration(pin.SE3.Identity()))
    pin.updateFramePlacements(model, data)
    bases = np.array(
        [data.oMf[model.getFrameId(f"{d}_abd")].translation for d in ("f1", "f2", "th")]
    )
    tips = fingertips(hand, hand.configuration(pin.SE3.Identity(), np.zeros(9))).centres
    reach = float(np.linalg.norm(tips - bases, axis=1).max())
    spread = max(np.linalg.norm(a - b) for a in bases for b in bases)
    return float(spread + 2 * reach)


def palm_top(hand: Hand, wrist: pin.SE3) -> float:
    """The highest world z of the palm box with the palm frame at ``wrist``."""
    palm = palm_object(hand)
    return highest_point(palm.geometry, wrist * palm.placement)


def _margins(hand: Hand, q: np.ndarray) -> dict[str, float]:
    values = np.asarray(q[7:])
    margin = np.minimum(values - hand.lower, hand.upper - values)
    return dict(zip(hand.joint_names, margin.tolist(), strict=True))


def _reason(result: IKResult, options: IKOptions) -> str:
    best = result.best
    far = [
        f"finger {i + 1} {e * 1e3:.1f} mm"
        for i, e in enumerate(best.errors)
        if e > options.position_tolerance
    ]
    if far:
        return (
            "out of reach: fingertip error "
            + ", ".join(far)
            + (f" > {options.position_tolerance * 1e3:g} mm")
        )
    bad = [
        f"finger {i + 1} {math.degrees(a):.0f} deg"
        for i, a in enumerate(best.pad_angles)
        if a > options.pad_limit + 1e-9
    ]
    if bad:
        return f"contact off the pad: {', '.join(bad)} > {math.degrees(options.pad_limit):g} deg"
    return "collision: " + "; ".join(str(c) for c in best.collisions)


def rejected_before_ik(hand: Hand, targets: Targets, options: IKOptions) -> str | None:
    """Why a grasp's targets are unreachable before any IK (the module docstring), or None."""
    span = hand_span(hand)
    widest = max(
        float(np.linalg.norm(targets.centres[i] - targets.centres[j]))
        for i, j in ((0, 2), (1, 2), (0, 1))
    )
    if widest > span:
        return (
            f"wider than the hand's span: fingertip targets {widest * 1e3:.0f} mm apart "
            f"> {span * 1e3:.0f} mm"
        )
    top = max(palm_top(hand, wrist) for wrist in start_poses(hand, targets, options.starts))
    if top < 0.0:
        return (
            "palm under the table: fingers 1 and 2 in this order put the palm on the table's "
            f"side of the contacts (every IK start has it {-top * 1e3:.0f} mm or more below)"
        )
    forced = forced_collisions(hand, targets.centres, options.position_tolerance)
    if forced:
        return (
            "collision whatever the IK: "
            + "; ".join(str(c) for c in forced)
            + f" at best, fingertips within {options.position_tolerance * 1e3:g} mm of the targets"
        )
    return None


def assess(
    hand: Hand,
    grasp: PlannedGrasp,
    pose: pin.SE3,
    scene: Scene | None,
    options: IKOptions | None = None,
) -> Report:
    """Reachability of one grasp with the object at ``pose`` (see the module docstring)."""
    options = IKOptions() if options is None else options
    points = np.array([pose.act(p) for p in grasp.points])
    normals = grasp.normals @ pose.rotation.T
    targets = Targets.from_contacts(points, normals, hand.tip_radius)
    reason = rejected_before_ik(hand, targets, options)
    if reason is not None:
        return Report(grasp.index, False, reason, grasp.fingers_swapped, targets=targets)
    result = solve_grasp_ik(hand, targets, scene, options)
    best = result.best
    reachable = best.feasible(options)
    return Report(
        grasp.index,
        reachable,
        None if reachable else _reason(result, options),
        grasp.fingers_swapped,
        q=best.q,
        targets=targets,
        tips=fingertips(hand, best.q).centres,
        errors=best.errors,
        pad_angles=best.pad_angles,
        joint_margins=_margins(hand, best.q),
        collisions=best.collisions,
        iterations=result.iterations,
        seconds=result.seconds,
        start=best.start,
    )


def scene_for(
    plan: Plan, pose_values: list[float] | None, polyhedron: Polyhedron | None = None
) -> tuple[pin.SE3, Scene]:
    """The object's world pose and collision scene for a plan.

    ``polyhedron`` is the plan's mesh when the caller has loaded it already (``fcgrasp
    run``, at the plan's scale and angle tolerance); otherwise it is loaded from
    ``plan.source``.

    Without ``pose_values`` the object rests on the plan's support faces
    (:func:`executor.plan_mesh.resting_on_support`). Every support face id is checked against the
    mesh (:meth:`~fcgrasp.polyhedron.Polyhedron.with_support_faces`), whatever
    the pose, and so is every contact (:func:`executor.plan_mesh.check_contacts`).
    An explicit pose must not put the object's lowest point more than
    ``TABLE_TOLERANCE`` (1 mm) below the table z = 0 (above it is fine for reach).
    """
    from executor.plan_mesh import check_contacts, resting_on_support
    from fcgrasp.loading import load_polyhedron

    if polyhedron is None:
        polyhedron = load_polyhedron(
            plan.source, scale=plan.scale, angle_tolerance=plan.angle_tolerance
        )
    try:
        polyhedron = polyhedron.with_support_faces(plan.support_faces)
    except InputError as error:  # a support face id the mesh does not have
        raise InputError(f"plan ({plan.source}): {error}") from None
    check_contacts(polyhedron, plan.grasps, plan.name, plan.scale)
    vertices = np.asarray(polyhedron.vertices, dtype=float)
    if pose_values is None:  # resting: its lowest point is on z = 0
        pose = resting_on_support(polyhedron, plan.support_faces)
    else:
        pose = object_pose(pose_values, float(vertices[:, 2].min()))
    world = vertices @ pose.rotation.T + pose.translation
    lowest = float(world[:, 2].min())
    if pose_values is not None and lowest < -TABLE_TOLERANCE:
        raise InputError(
            f"object pose {list(pose_values)}: puts the object's lowest point "
            f"{-lowest * 1e3:.1f} mm below the table z = 0 (at most {TABLE_TOLERANCE * 1e3:g} mm)"
        )
    return pose, Scene.from_mesh(world, np.asarray(polyhedron.triangles))


def candidates(plan: Plan) -> list[PlannedGrasp]:
    """The grasps to try: in rank order, each as planned and then with fingers 1 and 2 swapped.

    The planner's finger order decides the side of the contacts the palm is on
    (docs/hand.md); the swapped order is the same contacts with the palm on
    the other side. The labelling is geometric, not a quality, so a grasp in
    either order comes before the next grasp (an L extrusion turned so that
    its grasps 0-3 needed swapped fingers executed grasp 4, Q = 0, when grasp
    0 swapped, Q = 0.744, was reachable).
    """
    return [order for grasp in plan.grasps for order in (grasp, grasp.with_fingers_swapped())]


def reach_plan(
    hand: Hand,
    plan: Plan,
    pose_values: list[float] | None = None,
    options: IKOptions | None = None,
) -> tuple[Report | None, list[Report]]:
    """Try the :func:`candidates` in order; the first reachable one (or None) and every report."""
    pose, scene = scene_for(plan, pose_values)
    return reach_at(hand, plan, pose, scene, options)


def reach_at(
    hand: Hand, plan: Plan, pose: pin.SE3, scene: Scene, options: IKOptions | None = None
) -> tuple[Report | None, list[Report]]:
    """:func:`reach_plan` with the object already placed (:func:`scene_for`)."""
    tried = []
    for grasp in candidates(plan):
        report = assess(hand, grasp, pose, scene, options)
        tried.append(report)
        if report.reachable:
            return report, tried
    return None, tried
