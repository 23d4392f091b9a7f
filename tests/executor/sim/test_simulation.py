"""The PyBullet execution on its own: mass properties, and physics that can drop an object."""

from __future__ import annotations

import dataclasses
import json
import re
import struct
from pathlib import Path

import numpy as np
import pytest
import trimesh
from pybullet_probe import PROBE_RADIUS, probed

from executor.json_output import to_jsonable
from executor.sim.object_body import mass_properties
from executor.sim.run_loop import simulate
from executor.sim.types import GraspToExecute, SimSettings
from executor.sim.verdict import Peaks

ROOT = Path(__file__).resolve().parents[3]


def test_cube_mass_properties_are_the_closed_form():
    mesh = trimesh.creation.box((0.05, 0.05, 0.05))
    mesh.apply_translation([0.0, 0.0, 0.025])
    properties = mass_properties(mesh, 0.2)
    assert properties.center_of_mass == pytest.approx([0.0, 0.0, 0.025])
    assert properties.principal_moments == pytest.approx([0.2 * 0.05**2 / 6] * 3)


def test_principal_frame_round_trip():
    mesh = trimesh.creation.box((0.1, 0.02, 0.04))
    mesh.apply_transform(trimesh.transformations.rotation_matrix(0.4, [1, 1, 0]))
    properties = mass_properties(mesh, 0.3)
    body_from_object = properties.body_from_object()
    centre = body_from_object[:3, :3] @ properties.center_of_mass + body_from_object[:3, 3]
    assert centre == pytest.approx(np.zeros(3), abs=1e-15)  # the body frame is at the centre
    # the inertia tensor is diagonal in the body frame
    rotation = properties.principal_axes
    inertia_body = rotation.T @ (mesh.moment_inertia * 0.3 / mesh.mass) @ rotation
    assert np.abs(inertia_body - np.diag(np.diag(inertia_body))).max() < 1e-12


@pytest.fixture(scope="module")
def box_grasp():
    from executor.forces.problem import ForceProblem
    from executor.forces.solve import solve_forces
    from executor.hand.model import default_hand
    from executor.plans.reader import from_planner
    from executor.reaching.reach import reach
    from fcgrasp.loading import load_polyhedron
    from fcgrasp.planner import plan

    polyhedron = load_polyhedron(ROOT / "scenarios" / "objects" / "box.obj")
    planned = from_planner(plan(polyhedron, 0.5, top_k=4), scale=1.0)
    hand = default_hand()
    chosen, _ = reach(hand, planned)
    grasp = planned.grasps[chosen.grasp_index]
    if chosen.fingers_swapped:  # the contacts in the order the fingers reached them
        grasp = grasp.with_fingers_swapped()
    mass = 0.168
    solution = solve_forces(
        ForceProblem(grasp.points, grasp.normals, 0.5, polyhedron.center_of_mass, mass=mass)
    )
    mesh = polyhedron.mesh
    return hand, GraspToExecute(
        mesh, mass_properties(mesh, mass), 0.5, np.eye(4), chosen.q,
        solution.forces, grasp.points, grasp.normals,
    )  # fmt: skip


SHORT = SimSettings(hold_time=0.2, lift_height=0.04, lift_time=0.4)


def test_planned_forces_hold_the_box_and_the_run_is_deterministic(box_grasp):
    hand, grasp = box_grasp
    first = simulate(hand, grasp, SHORT)
    second = simulate(hand, grasp, SHORT)
    assert first.held, first.reason
    assert list(first.phases) == ["settle", "close", "squeeze", "lift", "hold"]
    assert all(finger["slip"] is not None for finger in first.fingers)
    assert first.phases["hold"]["object_xyz_end"] == pytest.approx(
        second.phases["hold"]["object_xyz_end"], abs=1e-12
    )


def test_pybullet_state_logs_are_written_when_asked_and_change_nothing_else(box_grasp, tmp_path):
    hand, grasp = box_grasp
    plain, logged = tmp_path / "plain", tmp_path / "logged"
    plain.mkdir(), logged.mkdir()
    without = simulate(hand, grasp, SHORT, out_dir=plain)
    with_logs = simulate(hand, grasp, dataclasses.replace(SHORT, state_logs=True), out_dir=logged)
    assert sorted(p.name for p in plain.iterdir()) == ["grasp.png", "log.jsonl"]
    # PyBullet's generic-robot log: a header, then one record a body (hand, object) a step
    keys, fmt, records = (logged / "pybullet_robot.bin").read_bytes().split(b"\n", 2)
    assert keys.startswith(b"stepCount,timeStamp,objectId,posX")
    assert len(records) >= 2 * with_logs.steps * struct.calcsize(fmt.decode())
    keys, _, records = (logged / "pybullet_contacts.bin").read_bytes().split(b"\n", 2)
    assert keys.startswith(b"stepCount,timeStamp,contactFlag") and records
    # the logs only watch: the same run, step for step
    assert (plain / "log.jsonl").read_bytes() == (logged / "log.jsonl").read_bytes()
    documents = []
    for result in (without, with_logs):
        document = to_jsonable(result.as_dict())
        del document["wall_time"], document["phase_wall_times"]
        documents.append(json.dumps(document))
    assert documents[0] == documents[1]


def test_without_the_squeeze_the_box_stays_on_the_table(box_grasp):
    hand, grasp = box_grasp
    no_force = GraspToExecute(
        grasp.mesh, grasp.properties, grasp.mu, grasp.pose, grasp.q,
        np.zeros((3, 3)), grasp.points, grasp.normals,
    )  # fmt: skip
    result = simulate(hand, no_force, SHORT)
    assert not result.held
    assert "dropped" in result.reason
    assert result.phases["hold"]["object_xyz_end"][2] < 0.03  # never left the table


def test_fingertips_off_their_planned_contacts_are_not_the_planned_grasp(box_grasp):
    # A box tilted onto an edge (0.2 rad) toppled in the settle and was reported held
    # with fingertips 13.9, 5.6, 2.5 mm from their contacts: the verdict only looked at
    # the motion from the end of the squeeze on. Here the plan's contacts are 5 mm off.
    hand, grasp = box_grasp
    shifted = GraspToExecute(
        grasp.mesh, grasp.properties, grasp.mu, grasp.pose, grasp.q,
        grasp.forces, grasp.points + np.array([0.0, 0.0, 0.005]), grasp.normals,
    )  # fmt: skip
    result = simulate(hand, shifted, SHORT)
    assert not result.held
    assert re.fullmatch(
        r"not the planned grasp: fingertip 1 (4\.9|5\.0) mm, 2 (4\.9|5\.0) mm, 3 (4\.9|5\.0) mm "
        r"from its planned contact at the end of the squeeze \(limit 3 mm\)",
        result.reason,
    ), result.reason
    assert result.placement["moved_before_lift"] < 0.001
    # That verdict is known at the squeeze's end: the run stops there, lift and hold unrun.
    assert list(result.phases) == ["settle", "close", "squeeze"]
    assert result.simulated_time == pytest.approx(
        SHORT.settle_time + SHORT.close_time + SHORT.squeeze_time
    )
    assert all(f["measured_force_hold"] is None and f["slip"] is None for f in result.fingers)


def test_an_object_that_moved_before_the_lift_is_not_the_planned_grasp():
    from executor.sim.verdict import placement_reason

    placed = {"moved_before_lift": 0.0062, "moved_before_lift_deg": 11.5, "tip_offsets": [0] * 3}
    assert placement_reason(placed) == (
        "not the planned grasp: the object moved 6.2 mm and 11.5 deg before the lift "
        "(settle, close, squeeze; limits 2 mm, 2 deg)"
    )
    placed.update(moved_before_lift=0.00015, moved_before_lift_deg=0.1)  # the shipped cube's
    assert placement_reason(placed) is None


def test_where_a_dropped_object_ended_is_told_by_its_lowest_point_and_centre_of_mass():
    # A cube lying tipped on the table "ended 25.0 mm above where it rested" (its mesh
    # origin's height), a tetrahedron 13.4 m away "21.7 mm above".
    from types import SimpleNamespace

    from executor.sim.verdict import where_it_ended

    mesh = trimesh.creation.box((0.05, 0.05, 0.05))
    mesh.apply_translation([0.025, 0.025, 0.025])  # origin at a corner, as the shipped cube
    run = SimpleNamespace(grasp=SimpleNamespace(mesh=mesh, properties=mass_properties(mesh, 0.1)))
    tipped = trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0])
    tipped[:3, 3] = [0.3, 0.05, 0.0]  # on its side, 0.3 m along x
    assert where_it_ended(run, tipped, np.eye(4)) == (
        "it fell: it ended on the table, 300.0 mm from where it rested"
    )
    up = np.eye(4)
    up[2, 3] = 0.04
    assert where_it_ended(run, up, np.eye(4)) == (
        "it moved in the hand: it ended off the table, lowest point 40.0 mm up"
    )


# -- disturbances: a force through the centre of mass and a torque, world frame --------------


@pytest.fixture()
def free_body():
    """A free-floating 3 x 2 x 1 box (no gravity, no damping) at a tilted pose away from 0."""
    from executor.native_output import redirected_output
    from executor.sim.object_body import create_object_body

    with redirected_output(Path("/dev/null")):
        import pybullet as p
    client = p.connect(p.DIRECT)
    p.setGravity(0, 0, 0, physicsClientId=client)
    p.setPhysicsEngineParameter(fixedTimeStep=1e-3, physicsClientId=client)
    mesh = trimesh.creation.box((0.06, 0.04, 0.02))
    properties = mass_properties(mesh, 0.3)
    pose = trimesh.transformations.euler_matrix(0.7, -0.4, 1.1)
    pose[:3, 3] = [0.4, -0.2, 0.3]
    body, _ = create_object_body(client, mesh, properties, 0.5, pose, Path("/tmp"))
    p.changeDynamics(body, -1, linearDamping=0, angularDamping=0, physicsClientId=client)
    yield p, client, body, properties
    p.disconnect(client)


def _push_for(p, client, body, force, torque, steps):
    from executor.sim.object_body import push

    for _ in range(steps):
        push(client, body, force, torque)  # cleared by every step: applied before each one
        p.stepSimulation(physicsClientId=client)
    linear, angular = p.getBaseVelocity(body, physicsClientId=client)
    return np.array(linear), np.array(angular)


def test_a_force_through_the_centre_of_mass_gives_dv_f_t_over_m_and_no_spin(free_body):
    p, client, body, properties = free_body
    force, steps = np.array([0.6, -0.3, 0.15]), 200  # 0.2 s
    linear, angular = _push_for(p, client, body, force, [0, 0, 0], steps)
    assert linear == pytest.approx(force * steps * 1e-3 / properties.mass, rel=1e-9, abs=1e-12)
    # applied anywhere but at the centre of mass (e.g. posObj in the wrong frame) it would spin
    assert np.linalg.norm(angular) < 1e-9


def test_a_world_torque_gives_angular_momentum_tau_t_about_the_world_axis(free_body):
    p, client, body, properties = free_body
    torque, steps = np.array([0.002, 0.0, 0.0]), 200
    linear, angular = _push_for(p, client, body, [0, 0, 0], torque, steps)
    _, orientation = p.getBasePositionAndOrientation(body, physicsClientId=client)
    rotation = np.array(p.getMatrixFromQuaternion(orientation)).reshape(3, 3)
    inertia_world = rotation @ np.diag(properties.principal_moments) @ rotation.T
    momentum = inertia_world @ angular
    # along world x (a torque taken in the body frame would give R_WB tau, far off x)
    assert momentum == pytest.approx(torque * steps * 1e-3, rel=2e-3, abs=2e-3 * 4e-4)
    assert np.linalg.norm(linear) < 1e-12


def test_disturbance_steps_are_counted_from_the_hold(box_grasp):
    from executor.sim.types import Disturbance

    hand, grasp = box_grasp
    settings = SimSettings(
        hold_time=0.2, lift_height=0.04, lift_time=0.4,
        disturbances=(Disturbance(force=(0, 0, -30.0), start=0.05, duration=0.1),),
    )  # fmt: skip
    result = simulate(hand, grasp, settings)
    assert not result.held and "dropped" in result.reason  # 30 N down tears the box out
    (record,) = result.disturbances
    assert record["start"] == 0.05 and record["max_relative_to_hand"] > 0.01


# -- the object's collision shape -------------------------------------------------------------


@pytest.mark.parametrize(("mesh", "pieces"), [("l_extrusion.obj", 2)])
def test_concave_objects_are_cut_into_exact_convex_pieces(mesh, pieces):
    from executor.sim.object_body import _is_convex, convex_pieces

    original = trimesh.load(ROOT / "scenarios" / "objects" / mesh)
    parts = convex_pieces(original)
    assert len(parts) == pieces and all(_is_convex(part) for part in parts)
    assert sum(part.volume for part in parts) == pytest.approx(original.volume, rel=1e-9)
    # the pieces' union is the object: a point is inside one piece iff inside the object
    points = np.random.default_rng(0).uniform(*original.bounds, size=(2000, 3))
    inside = np.any([part.contains(points) for part in parts], axis=0)
    assert np.mean(inside == original.contains(points)) > 0.999


def test_pybullet_sees_the_l_extrusions_notch(tmp_path):
    """Distances from PyBullet equal the true ones: exact pieces (V-HACD: not), margin 0."""
    mesh = trimesh.load(ROOT / "scenarios" / "objects" / "l_extrusion.obj")
    with probed(mesh, tmp_path) as (distance, shape):
        assert shape == "exact convex pieces"
        points = np.random.default_rng(1).uniform(mesh.bounds[0] - 0.01, mesh.bounds[1] + 0.01,
                                                  size=(300, 3))  # fmt: skip
        true = -trimesh.proximity.signed_distance(mesh, points)
        near = [(point, d) for point, d in zip(points, true, strict=True) if 0 < d < 0.02]
        errors = [distance(point) - d for point, d in near]
        assert len(errors) > 20
        # the probe's radius (was 1.1 mm: the collision margin)
        assert np.allclose(errors, -PROBE_RADIUS, atol=1e-5)


def test_pybullet_sees_the_hand_as_the_reach_stage_does(tmp_path):
    """At an IK configuration on the L extrusion, PyBullet's distance from every hand link to
    the object is coal's, which the reach stage checked (it was up to 2 mm less: the margins
    of the object's pieces and of the cylinders PyBullet had meshed). Implicit cylinders round
    their rims, so PyBullet may see a little more clearance, never less."""
    from test_reach_plans import GRASPS, OBJECTS, plan_document

    from executor.hand.collision import body_name, object_distances
    from executor.hand.kinematics import update
    from executor.hand.model import default_hand
    from executor.native_output import redirected_output
    from executor.plans.reader import parse_plan
    from executor.reaching.reach import reach, scene_for
    from executor.sim.hand_body import load_hand_body
    from executor.sim.object_body import create_object_body

    with redirected_output(Path("/dev/null")):
        import pybullet as p
    hand = default_hand()
    plan = parse_plan(plan_document(OBJECTS / "l_extrusion.obj", GRASPS["l_extrusion.obj"]))
    chosen, _ = reach(hand, plan)
    pose, scene = scene_for(plan, None)
    expected = {
        body_name(hand, d.geometry): d.distance
        for d in object_distances(hand, update(hand, chosen.q), scene)
    }
    mesh = trimesh.load(plan.source)
    client = p.connect(p.DIRECT)
    try:
        body, _ = create_object_body(
            client, mesh, mass_properties(mesh, 0.1), 0.5, pose.homogeneous, tmp_path
        )
        wrist = hand.wrist_pose(chosen.q).homogeneous
        hand_body = load_hand_body(client, hand, wrist, chosen.q[7:])
        seen = {}
        for link, name in hand_body.links.items():
            closest = p.getClosestPoints(
                hand_body.body, body, 0.02, linkIndexA=link, physicsClientId=client
            )
            if closest:
                seen[name] = min(c[8] for c in closest) - expected[name]
        assert {"f1_distal", "f2_distal", "th_distal", "f1_tip", "f2_tip", "th_tip"} <= set(seen)
        assert all(-5e-5 < error < 5e-4 for error in seen.values()), seen
    finally:
        p.disconnect(client)


def test_held_is_judged_on_the_largest_motion_in_lift_and_hold_not_only_at_the_end():
    """A 15 mm excursion during the hold that comes back counts, as does one during the lift."""
    peaks = Peaks(windows=[(5, 10)], hold_steps=20)
    reference = np.eye(4)
    moved = np.eye(4)
    moved[0, 3] = 0.015
    peaks.record("lift", 3, np.eye(4), reference)
    peaks.record("hold", 6, moved, reference)
    peaks.record("hold", 19, np.eye(4), reference)
    assert peaks.largest[0] == pytest.approx(0.015)
    assert peaks.of("lift")["max_relative_to_hand"] == 0.0
    assert peaks.disturbances([_Push()])[0]["max_relative_to_hand"] == pytest.approx(0.015)
    turned = np.eye(4)
    turned[:3, :3] = [[1, 0, 0], [0, 0, -1], [0, 1, 0]]  # 90 degrees about x
    lift_only = Peaks(windows=[], hold_steps=20)
    lift_only.record("lift", 1, turned, reference)
    assert lift_only.largest[1] == pytest.approx(np.pi / 2)


def test_every_disturbance_window_is_sampled_however_short():
    """A window shorter than PEAK_EVERY steps had no sample (its peak read 0), and one
    starting at the hold's last step raised "min() arg is an empty sequence"."""
    peaks = Peaks(windows=[(4, 1), (7, 1), (19, 1)], hold_steps=20)
    assert [k for k in range(20) if peaks.due("hold", k)] == [4, 6, 7, 9, 18, 19]
    assert not peaks.due("lift", 4) and peaks.due("lift", 9)
    moved = np.eye(4)
    moved[1, 3] = 0.002
    for k in (4, 6, 7, 19):
        peaks.record("hold", k, moved if k in (4, 19) else np.eye(4), np.eye(4))
    each = [d["max_relative_to_hand"] for d in peaks.disturbances([_Push()] * 3)]
    assert each == pytest.approx([0.002, 0.0, 0.002])
    past_the_hold = Peaks(windows=[(20, 0)], hold_steps=20)  # raised; simulate refuses it now
    assert past_the_hold.disturbances([_Push()])[0]["max_relative_to_hand"] == 0.0


def test_disturbance_steps_are_whole_steps_inside_the_hold():
    from executor.sim.types import Disturbance, disturbance_steps
    from fcgrasp.errors import InputError

    def steps(hold_time, *windows):
        disturbances = tuple(Disturbance((1.0, 0, 0), start=a, duration=d) for a, d in windows)
        return disturbance_steps(SimSettings(hold_time=hold_time, disturbances=disturbances))

    assert steps(2.0, (0.2, 0.5), (1.0, 0.3)) == [(400, 1000), (2000, 600)]  # the shipped ones
    assert steps(0.5, (0.4995, 0.0005)) == [(999, 1)]  # the hold's last step
    # 0.50025 / 0.0005 is 1000.4999999999999: rounded to even, the hold had 1000 steps and a
    # one-step push from 0.49975 s started at step 1000, after it
    assert steps(0.50025, (0.49975, 0.0005)) == [(1000, 1)]
    for window in ((0.4999, 0.0001), (0.5, 0.0), (0.2, 0.0002)):
        with pytest.raises(InputError, match="acts for no whole time step"):
            steps(0.5, window)


def test_simulate_refuses_a_disturbance_shorter_than_a_step_before_starting_pybullet():
    from executor.sim.types import Disturbance
    from fcgrasp.errors import InputError

    settings = SimSettings(hold_time=0.5, disturbances=(Disturbance(start=0.5, duration=0.0),))
    with pytest.raises(InputError, match=r"disturbance 0 \(start 0.5 s, duration 0 s\)"):
        simulate(None, None, settings)  # neither hand nor grasp is looked at


class _Push:
    force, torque, start, duration = (1.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0, 0.1
