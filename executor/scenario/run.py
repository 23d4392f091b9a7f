"""One scenario end to end: plan -> reach -> forces -> simulate, each stage's file in ``out``.

Writes plan.json, reach.json, forces.json (the formats ``fcgrasp plan/reach/forces
--json`` print), result.json, log.jsonl, grasp.png and, when the scenario asks
(``execution.state_logs``), PyBullet's logs (:data:`RUN_FILES`; a previous run's are
removed first). A stage that answers
"no" (no force-closure grasp, none reachable, no forces within the limits,
torques over the effort limits) ends the run with its reason; result.json is
written in every case.
"""

from __future__ import annotations

import json
import math
import time
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from executor.json_output import SCHEMA, to_jsonable
from executor.plans.object_pose import TABLE_TOLERANCE
from executor.scenario.file import Scenario, naming_file
from fcgrasp.errors import FcgraspError, InputError
from fcgrasp.output_dir import make_output_dir

EXIT_HELD, EXIT_NEGATIVE = 0, 1

RUN_FILES = (
    "plan.json",
    "reach.json",
    "forces.json",
    "result.json",
    "log.jsonl",
    "grasp.png",
    "pybullet_robot.bin",
    "pybullet_contacts.bin",
)
"""Every file a run writes into its output directory (executor/sim/log.py names the last four)."""


@dataclass
class RunOutcome:
    """The exit code (0 held, 1 a negative answer, 3 the force solvers failed), the reason
    and result.json's content."""

    code: int
    held: bool
    reason: str | None
    result: dict


def _write(path: Path, document: dict) -> None:
    path.write_text(json.dumps({"schema": SCHEMA, **to_jsonable(document)}, indent=2) + "\n")


@contextmanager
def scenario_key(key: str):
    """Name the scenario key in the one-line message of a file that does not load."""
    try:
        yield
    except FcgraspError as error:
        raise InputError(f"scenario key {key!r}: {error}") from None


def support_faces_at(polyhedron, pose: np.ndarray, tolerance: float = 1e-6) -> tuple[int, ...]:
    """Faces lying on the table z = 0 with the object at ``pose`` (their inward normal is +z).

    A face counts when its inward normal is within 1 deg of +z and its centroid within
    ``tolerance`` of z = 0 (a run passes TABLE_TOLERANCE, 1 mm). Looser on purpose than
    :func:`fcgrasp.support.table_support_faces`, the rule for a mesh as it stands (every
    corner within 1e-6 of its size of z = min z): an explicit pose is typed by hand and
    rounded, which tilts the face the object rests on and leaves it a fraction of a
    millimetre off the table; PyBullet's settle takes that out (TABLE_TOLERANCE), and the
    face must stay out of the planner's reach all the same.
    """
    ids = []
    for face in polyhedron.faces:
        normal = pose[:3, :3] @ np.asarray(face.normal)
        centroid = pose[:3, :3] @ np.asarray(face.centroid) + pose[:3, 3]
        if normal[2] > math.cos(math.radians(1.0)) and abs(centroid[2]) < tolerance + 1e-9:
            ids.append(int(face.id))
    return tuple(ids)


def object_pose(scenario: Scenario, polyhedron) -> np.ndarray:
    """T_WO: the resting pose ("auto") or the scenario's X Y Z ROLL PITCH YAW.

    R = Rz(yaw) Ry(pitch) Rx(roll) (Pinocchio's ``rpyToMatrix``). An explicit pose
    must put the object on the table, statically stable: :func:`check_on_table`,
    :func:`check_stable`.
    """
    from fcgrasp.support import resting_pose

    if scenario.pose is None:
        return np.asarray(resting_pose(polyhedron), dtype=float)
    pose = np.eye(4)
    pose[:3, :3] = pin.rpy.rpyToMatrix(*scenario.pose[3:])
    pose[:3, 3] = scenario.pose[:3]
    check_on_table(polyhedron, pose)
    check_stable(polyhedron, pose)
    return pose


def check_on_table(polyhedron, pose: np.ndarray) -> None:
    """:class:`InputError` unless the object's lowest point at ``pose`` is within
    :data:`TABLE_TOLERANCE` of the table z = 0."""
    lowest = float(np.min(polyhedron.mesh.vertices @ pose[2, :3] + pose[2, 3]))
    if abs(lowest) > TABLE_TOLERANCE:
        side = "below" if lowest < 0 else "above"
        raise InputError(
            f"scenario key 'object.pose': puts the object's lowest point "
            f"{abs(lowest) * 1e3:.1f} mm {side} the table z = 0 (at most "
            f"{TABLE_TOLERANCE * 1e3:g} mm either way)"
        )


def check_stable(polyhedron, pose: np.ndarray) -> None:
    """:class:`InputError` unless the centre of mass at ``pose`` is strictly over the support
    polygon: the convex hull (x, y) of the vertices within :data:`TABLE_TOLERANCE` of the
    lowest one. On an edge or a vertex the object would topple in the settle, before the
    fingers close, and the hand would grasp it elsewhere than planned."""
    from shapely.geometry import MultiPoint, Point

    world = polyhedron.mesh.vertices @ pose[:3, :3].T + pose[:3, 3]
    support = MultiPoint(world[world[:, 2] <= world[:, 2].min() + TABLE_TOLERANCE, :2])
    hull = support.convex_hull
    centre = pose[:3, :3] @ np.asarray(polyhedron.center_of_mass) + pose[:3, 3]
    if hull.geom_type == "Polygon" and hull.contains(Point(centre[:2])):
        return
    touches = {"Point": "at one vertex", "LineString": "along one edge"}.get(
        hull.geom_type, "on a polygon"
    )
    raise InputError(
        f"scenario key 'object.pose': not statically stable: the object touches the table "
        f"{touches} and its centre of mass is not strictly over it "
        f"({hull.distance(Point(centre[:2])) * 1e3:.1f} mm outside; it would topple before the "
        "grasp)"
    )


def clear_run_files(out: Path) -> None:
    """Remove a previous run's files (:data:`RUN_FILES`, nothing else) from ``out``, so that
    a run which stops earlier, or crashes, leaves no other run's result behind."""
    for name in RUN_FILES:
        path = out / name
        if path.is_dir() and not path.is_symlink():
            raise InputError(f"output directory {out}: {name} is a directory; a run writes a file")
        try:
            path.unlink(missing_ok=True)
        except OSError as error:
            raise InputError(
                f"output directory {out}: cannot remove the previous run's {name} "
                f"({error.strerror})"
            ) from None


def _pose_values(pose: np.ndarray) -> list[float]:
    return [*pose[:3, 3].tolist(), *pin.rpy.matrixToRpy(pose[:3, :3]).tolist()]


def reach_and_approach(hand, plan, pose_values, settings=None):
    """The first reachable grasp of :func:`executor.reaching.reach.candidates` that can be
    approached (:func:`executor.scenario.choice.reach_one`).

    Returns (chosen report or None, every report, the grasp used (fingers
    possibly swapped), the chosen grasp's approach or None).
    """
    from executor.reaching.reach import candidates, scene_for
    from executor.scenario.choice import reach_one

    pose, scene = scene_for(plan, pose_values)  # the run's mesh: from_planner keeps it
    tried = []
    for grasp in candidates(plan):
        report, approach = reach_one(hand, grasp, pose, scene, settings)
        tried.append(report)
        if report.reachable:
            return report, tried, grasp, approach
    return None, tried, None, None


def support_note(scenario: Scenario, run: tuple[int, ...], standing: tuple[int, ...]) -> str:
    """The note that a run rests the object on other faces than ``fcgrasp plan`` would."""
    why = "its most stable resting pose" if scenario.pose is None else "the scenario's pose"
    given = (
        f"not on face(s) {list(standing)}, on which its mesh stands as given"
        if standing
        else "while its mesh as given stands on no face (an edge or a corner is lowest)"
    )
    return (
        f"the run rests the object on face(s) {list(run)} (object.pose: {why}), {given}; "
        "a plain 'fcgrasp plan' takes the mesh as it stands, so its grasps may differ"
    )


def expected_loads(scenario: Scenario, mass: float, pose: np.ndarray) -> np.ndarray:
    """The loads the squeeze is chosen for, (J, 6) wrenches in the object frame: the
    scenario's disturbances, else half the weight along ±x, ±y, ±z of the world
    (:func:`executor.forces.expected_loads.default_loads`)."""
    from executor.forces.expected_loads import default_loads

    rotation = pose[:3, :3]
    disturbances = scenario.settings.disturbances
    if not disturbances:
        return default_loads(mass, rotation)
    return np.array(
        [[*(np.asarray(d.force) @ rotation), *(np.asarray(d.torque) @ rotation)]
         for d in disturbances]
    )  # fmt: skip


def run_scenario(scenario: Scenario, out: str | Path, cache_dir: Path | None = None) -> RunOutcome:
    """Run a scenario and write every file into ``out`` (created if needed); an InputError
    names the scenario file."""
    with naming_file(scenario.path):
        return _run(scenario, out, cache_dir)


def _run(scenario: Scenario, out: str | Path, cache_dir: Path | None) -> RunOutcome:
    from executor.forces.disturbance_margin import (
        disturbance_loads,
        warn_no_margin,
        warn_unresisted,
    )
    from executor.forces.problem import ForceProblem
    from executor.hand.model import default_hand, load_hand
    from executor.plans.reader import from_planner
    from executor.reaching.report import document as reach_document
    from executor.scenario.choice import choose, label
    from executor.scenario.object_mass import run_mass, warn_urdf_inertia
    from executor.sim.object_body import default_cache_dir, mass_properties
    from executor.sim.run_loop import simulate
    from executor.sim.types import GraspToExecute
    from fcgrasp.faces import DEFAULT_ANGLE_TOLERANCE
    from fcgrasp.loading import load_polyhedron
    from fcgrasp.planner import plan
    from fcgrasp.report import plan_document
    from fcgrasp.urdf import read_urdf

    started = time.perf_counter()
    angle = (
        DEFAULT_ANGLE_TOLERANCE if scenario.angle_tolerance is None else scenario.angle_tolerance
    )
    with scenario_key(scenario.mesh_key):
        urdf = None if scenario.object_urdf is None else read_urdf(scenario.object_urdf)
        polyhedron = load_polyhedron(scenario.mesh, scale=scenario.scale, angle_tolerance=angle)
    with scenario_key("hand.urdf"):  # before the output directory, as every bad input
        hand = default_hand() if scenario.urdf is None else load_hand(scenario.urdf)
    pose = object_pose(scenario, polyhedron)  # an explicit pose is checked against the table
    standing = tuple(polyhedron.support_faces)  # the mesh as it stands: fcgrasp plan's
    support = support_faces_at(polyhedron, pose, tolerance=TABLE_TOLERANCE)
    polyhedron = polyhedron.with_support_faces(support)
    # checked before the output exists, as the scenario's own mass is
    mass, mass_source = run_mass(scenario, polyhedron, urdf)
    properties = mass_properties(
        polyhedron.mesh, mass, None if urdf is None else polyhedron.center_of_mass
    )
    out = make_output_dir(out, "output directory")
    clear_run_files(out)
    warn_urdf_inertia(urdf, properties, scenario.scale, scenario.name)
    timing: dict[str, float] = {}
    result: dict = {"scenario": str(scenario.path), "name": scenario.name, "held": False}
    notes: list[str] = []
    if set(support) != set(standing):
        notes.append(support_note(scenario, support, standing))
    result["support_faces"] = {"run": list(support), "as_it_stands": list(standing)}
    result["notes"] = notes

    def finish(reason: str | None, stage: str, held: bool = False, code: int | None = None):
        result.update(held=held, reason=reason, stage=stage, timing=timing)
        _write(out / "result.json", result)
        code = (EXIT_HELD if held else EXIT_NEGATIVE) if code is None else code
        return RunOutcome(code, held, reason, result)

    planned = plan(
        polyhedron, scenario.mu, top_k=scenario.top_k,
        security_distance=scenario.security_distance, tip_radius=hand.tip_radius,
        up=pose[2, :3],  # the table's normal in the object frame: heights at the run's pose
    )  # fmt: skip
    plan_doc = {"schema": SCHEMA, **plan_document(planned, scale=scenario.scale)}
    _write(out / "plan.json", plan_doc)
    timing["plan"] = time.perf_counter() - started
    result.update(mass=mass, mass_source=mass_source, mu=scenario.mu, object_pose=pose)
    result["tip_radius"] = hand.tip_radius
    if not planned.grasps:
        return finish(f"no grasp: {planned.reason}", "plan")

    t = time.perf_counter()
    gravity = pose[:3, :3].T @ np.array([0.0, 0.0, -9.81])

    def problem_for(grasp):
        return ForceProblem(
            grasp.points, grasp.normals, scenario.mu, polyhedron.center_of_mass, mass=mass,
            gravity=gravity, f_min=scenario.f_min, f_max=scenario.f_max,
        )  # fmt: skip

    lowest = float(np.min(polyhedron.vertices @ pose[2, :3] + pose[2, 3]))
    choice = choose(
        hand, from_planner(planned, scenario.scale), _pose_values(pose), scenario.settings,
        problem_for, hand.tip_radius, lowest, expected_loads(scenario, mass, pose),
    )  # fmt: skip
    chosen, grasp, approach = choice.report, choice.grasp, choice.approach
    solution = choice.solution
    world = pin.SE3(pose[:3, :3], pose[:3, 3])
    no_reach = "no grasp was tried: every grasp's forces are infeasible (result.json 'skipped')"
    reach_doc = reach_document(hand, chosen, choice.tried, world, no_grasp=no_reach)
    reach_doc["tried_swapped"] = [r.fingers_swapped for r in choice.tried]  # schema 1 readers
    reach_doc["approach"] = None if approach is None else approach.as_dict()
    _write(out / "reach.json", reach_doc)
    result["skipped"] = choice.skipped
    loads = []
    if chosen is not None:
        normal = np.array([finger.f_normal for finger in solution.fingers])
        disturbances = scenario.settings.disturbances
        loads = disturbance_loads(choice.problem, normal, pose[:3, :3], disturbances)
    if solution is not None:
        forces_doc = {**solution.as_dict(), "capacity": None, "disturbances": loads}
        _write(out / "forces.json", forces_doc)
    timing["reach"] = time.perf_counter() - t  # with the force QP of every candidate
    if choice.stop is not None:
        stage, reason, code = choice.stop
        return finish(reason, stage, code=code)
    result["grasp"] = {
        "index": grasp.index,
        "fingers_swapped": grasp.fingers_swapped,
        "faces": plan_doc["grasps"][grasp.index]["faces"],
        "contacts": [
            {"finger": i + 1, "point": grasp.points[i], "normal": grasp.normals[i]}
            for i in range(3)
        ],
    }
    if choice.skipped:
        executed = label({"grasp": grasp.index, "fingers_swapped": grasp.fingers_swapped})
        notes.append(
            f"executed {executed} after skipping "
            + ", ".join(f"{label(entry)} ({entry['stage']})" for entry in choice.skipped)
        )
    result["torques"] = choice.torques.as_dict()

    warn_no_margin(solution, scenario.name)  # before the run that may then drop the object
    warn_unresisted(loads, scenario.name)
    t = time.perf_counter()
    to_execute = GraspToExecute(
        polyhedron.mesh, properties, scenario.mu, pose, chosen.q,
        solution.forces, grasp.points, grasp.normals, approach, polyhedron.convex_parts,
    )  # fmt: skip
    cache = cache_dir if cache_dir is not None else default_cache_dir()  # never beside inputs
    simulated = simulate(hand, to_execute, scenario.settings, out_dir=out, cache_dir=cache)
    timing["simulate"] = time.perf_counter() - t
    timing["total"] = time.perf_counter() - started
    result.update(simulated.as_dict())
    for load, peak in zip(loads, result["disturbances"], strict=True):
        peak.update(load_squeeze=load["load_squeeze"], load_limit=load["load_limit"])
    return finish(simulated.reason, "simulate", held=simulated.held)
