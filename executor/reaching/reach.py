"""Reachability of planned grasps: can the hand put its fingertips on the contacts?

A grasp is **reachable** when the IK (:mod:`executor.reaching.ik`) finds a wrist pose and
finger joint values, inside the joint limits, such that

1. every fingertip-sphere centre is within ``position_tolerance`` (0.5 mm) of
   its target c_i = P_i - r n_i (the sphere touches P_i from outside);
2. every pad direction is within ``pad_limit`` (60 deg) of its contact's inward
   normal, so the contact lies on the pad side of the fingertip;
3. nothing collides (:mod:`executor.hand.collision`): palm and phalanges clear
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
(:func:`executor.hand.collision.forced_collisions`: a fingertip target less than
r - 0.5 mm above the table, or two closer than 2r - 1 mm) is rejected: no
configuration within the tolerance of those targets passes rule 3, so the IK
could only spend its 5 starts on it (321 iterations, 3 s, for the shipped cube
at 0.3 scale, whose side contacts are 7.5 mm up; 1200, 25-52 s, before the
world-axis fingertip task).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from executor.hand.collision import Scene, forced_collisions, highest_point, palm_object
from executor.hand.kinematics import fingertips
from executor.hand.model import Hand
from executor.plans.object_pose import TABLE_TOLERANCE, object_pose
from executor.plans.reader import Plan, PlannedGrasp, on_mesh
from executor.reaching.ik import IKOptions, IKResult, Targets, solve_grasp_ik, start_poses
from fcgrasp.errors import InputError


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


def scene_for(plan: Plan, pose_values: list[float] | None) -> tuple[pin.SE3, Scene]:
    """The object's world pose and collision scene for a plan.

    The plan's mesh is the one its reader loaded and checked
    (:func:`executor.plans.reader.on_mesh`: support face ids and contacts on the mesh);
    a :class:`~executor.plans.reader.Plan` made by hand has it loaded and checked here.

    Without ``pose_values`` the object rests on the plan's support faces
    (:func:`executor.plans.mesh.resting_on_support`). An explicit pose must not put the
    object's lowest point more than ``TABLE_TOLERANCE`` (1 mm) below the table z = 0
    (above it is fine for reach).
    """
    from executor.plans.mesh import resting_on_support

    polyhedron = on_mesh(plan).polyhedron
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


def reach(
    hand: Hand,
    plan: Plan,
    pose_values: list[float] | None = None,
    options: IKOptions | None = None,
) -> tuple[Report | None, list[Report]]:
    """Try the :func:`candidates` in order with the object at ``pose_values`` (X Y Z ROLL PITCH
    YAW; None: resting on the plan's support faces); the first reachable one (or None) and
    every report."""
    pose, scene = scene_for(plan, pose_values)
    return reach_at(hand, plan, pose, scene, options)


def reach_at(
    hand: Hand, plan: Plan, pose: pin.SE3, scene: Scene, options: IKOptions | None = None
) -> tuple[Report | None, list[Report]]:
    """:func:`reach` with the object already placed (:func:`scene_for`)."""
    tried = []
    for grasp in candidates(plan):
        report = assess(hand, grasp, pose, scene, options)
        tried.append(report)
        if report.reachable:
            return report, tried
    return None, tried
