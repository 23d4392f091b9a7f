"""Joint torques τ = Jᵀ f: Jacobians against finite differences, effort limits, the hand."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from executor.forces.torques import contact_jacobians, hand_torques, joint_torques, rotate_forces
from fcgrasp.errors import InputError


def _point(model, data, q, frame_id, offset_local) -> np.ndarray:
    pin.framesForwardKinematics(model, data, q)
    placement = data.oMf[frame_id]
    return placement.translation + placement.rotation @ offset_local


def _finite_difference_jacobian(model, q, frame_id, offset_local, step=1e-6) -> np.ndarray:
    """3 × nv Jacobian of a body-fixed point by central differences (via pin.integrate)."""
    data = model.createData()
    columns = []
    for j in range(model.nv):
        dv = np.zeros(model.nv)
        dv[j] = step
        ahead = _point(model, data, pin.integrate(model, q, dv), frame_id, offset_local)
        behind = _point(model, data, pin.integrate(model, q, -dv), frame_id, offset_local)
        columns.append((ahead - behind) / (2 * step))
    return np.column_stack(columns)


@pytest.fixture(scope="module")
def arm():
    model = pin.buildSampleModelManipulator()
    q = np.array([0.3, -0.5, 0.8, 1.1, -0.4, 0.7])
    return model, q


def test_contact_jacobians_match_finite_differences_off_the_frame_origin(arm):
    model, q = arm
    data = model.createData()
    frames = [model.getFrameId("effector_body"), model.getFrameId("elbow_body")]
    offsets = [np.array([0.02, -0.01, 0.03]), np.array([0.0, 0.05, 0.0])]
    points = [_point(model, data, q, f, o) for f, o in zip(frames, offsets, strict=True)]
    jacobians = contact_jacobians(model, model.createData(), q, frames, np.array(points))
    for jacobian, frame, offset in zip(jacobians, frames, offsets, strict=True):
        expected = _finite_difference_jacobian(model, q, frame, offset)
        np.testing.assert_allclose(jacobian, expected, atol=1e-7)


def test_torques_do_the_virtual_work_of_the_forces(arm):
    model, q = arm
    frame = model.getFrameId("effector_body")
    data = model.createData()
    point = _point(model, data, q, frame, np.zeros(3))
    force = np.array([1.5, -2.0, 0.5])
    jacobian = contact_jacobians(model, model.createData(), q, [frame], point[None])
    check = joint_torques(jacobian, force[None], model.effortLimit)
    # τ · dq = f · dp for every small joint motion dq.
    dq = np.array([1e-6, -2e-6, 0.5e-6, 1e-6, 3e-6, -1e-6])
    moved = _point(model, data, pin.integrate(model, q, dq), frame, np.zeros(3))
    assert check.torques @ dq == pytest.approx(force @ (moved - point), rel=1e-4)
    assert check.joint_names == tuple(f"q{j}" for j in range(6))


def test_effort_limits_are_checked_joint_by_joint():
    jacobians = np.zeros((1, 3, 3))
    jacobians[0] = np.array([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 0.0]])
    names = ("a", "b", "c")
    inside = joint_torques(jacobians, np.array([[0.5, 0.4, 9.0]]), [1.0, 1.0, 0.0], names)
    np.testing.assert_allclose(inside.torques, [0.5, 0.8, 0.0])
    np.testing.assert_allclose(inside.utilisation, [0.5, 0.8, 0.0])
    assert inside.within_limits and inside.worst_joint == "b"
    over = joint_torques(jacobians, np.array([[0.5, 0.6, 0.0]]), [1.0, 1.0, np.inf], names)
    assert not over.within_limits and over.worst_joint == "b"
    document = over.as_dict()
    assert document["joints"][2]["effort_limit"] is None
    assert document["joints"][1]["utilisation"] == pytest.approx(1.2)


@pytest.mark.parametrize(
    ("jacobians", "forces", "limits"),
    [
        (np.zeros((2, 3, 4)), np.zeros((3, 3)), np.ones(4)),
        (np.zeros((2, 6, 4)), np.zeros((2, 3)), np.ones(4)),
        (np.zeros((2, 3, 4)), np.zeros((2, 3)), np.ones(3)),
        (np.zeros((2, 3, 4)), np.zeros((2, 3)), [1.0, -1.0, 1.0, 1.0]),
    ],
)
def test_bad_shapes_and_limits_are_input_errors(jacobians, forces, limits):
    with pytest.raises(InputError):
        joint_torques(jacobians, forces, limits)


def test_rotate_forces_applies_the_object_rotation():
    rotation = pin.exp3(np.array([0.0, 0.0, np.pi / 2]))
    np.testing.assert_allclose(
        rotate_forces(rotation, [[1.0, 0.0, 0.0]]), [[0.0, 1.0, 0.0]], atol=1e-15
    )


def test_hand_torques_agree_with_the_hand_module_and_its_urdf_limits():
    from executor.hand.kinematics import fingertips
    from executor.hand.kinematics import joint_torques as hand_module_torques
    from executor.hand.model import default_hand

    hand = default_hand()
    q = hand.configuration(pin.SE3(pin.exp3(np.array([0.1, -0.2, 0.3])), np.array([0, 0, 0.2])))
    forces = np.array([[-2.0, 0.3, 0.1], [-2.0, -0.3, 0.1], [4.0, 0.0, -0.2]])
    check = hand_torques(hand, q, forces)
    theirs = hand_module_torques(hand, q, forces)
    assert check.joint_names == tuple(theirs)
    np.testing.assert_allclose(check.torques, list(theirs.values()), atol=1e-12)
    np.testing.assert_allclose(check.effort_limits, list(hand.effort_limits().values()))
    assert check.within_limits
    # On the pad surface, not the sphere centre: the moment arm changes the torques.
    tips = fingertips(hand, q)
    pads = tips.centres + hand.tip_radius * tips.pads
    on_pads = hand_torques(hand, q, forces, pads)
    assert np.abs(on_pads.torques - check.torques).max() > 1e-4
    # Check those against finite differences of the pad points on finger joints.
    model, data = hand.model, hand.model.createData()
    offsets = []
    pin.framesForwardKinematics(model, data, q)
    for frame, pad in zip(hand.tip_frame_ids, pads, strict=True):
        offsets.append(data.oMf[frame].rotation.T @ (pad - data.oMf[frame].translation))
    expected = sum(
        _finite_difference_jacobian(model, q, frame, offset).T @ force
        for frame, offset, force in zip(hand.tip_frame_ids, offsets, forces, strict=True)
    )
    np.testing.assert_allclose(on_pads.torques, expected[6:], atol=1e-6)


def test_planned_cube_grasp_end_to_end_at_the_ik_configuration():
    """Plan contacts -> forces (QP) -> IK configuration (executor.reaching) -> τ within limits."""
    from executor.forces.problem import ForceProblem
    from executor.forces.solve import solve_forces
    from executor.forces.torques import grasp_torques
    from executor.hand.model import default_hand
    from executor.plans.reader import Plan, PlannedGrasp
    from executor.reaching.reach import assess, scene_for

    # Fingers side by side on the +x face, the thumb opposite on −x (a grasp the
    # hand reaches; the planner's top cube grasp puts finger 2 on a side face,
    # which this hand's IK reports off the pad).
    points = np.array([[0.025, -0.012, 0.03], [0.025, 0.012, 0.03], [-0.025, 0.0, 0.03]])
    normals = np.array([[-1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    grasp = PlannedGrasp(0, points, normals)
    hand = default_hand()
    pose, scene = scene_for(Plan("scenarios/objects/cube.stl", 1.0, (grasp,)), None)
    report = assess(hand, grasp, pose, scene)
    assert report.reachable, report.reason
    problem = ForceProblem(points, normals, 0.5, [0, 0, 0.025], 0.1)
    solution = solve_forces(problem)
    assert solution.ok
    check = grasp_torques(hand, report.q, solution, pose)
    assert check.within_limits and len(check.torques) == 9
    assert np.abs(check.torques).max() > 1e-3  # the fingers work against the squeeze
    # The IK put the fingertip spheres on the contacts (centre = P - r n, within 0.5 mm),
    # so the moment arms used for τ are the real ones.
    world_points = points @ pose.rotation.T + pose.translation
    centres = world_points - hand.tip_radius * (normals @ pose.rotation.T)
    assert np.linalg.norm(report.tips - centres, axis=1).max() < 5e-4
    # For a turned object, grasp_torques moves forces and contacts into the world.
    turned = pin.SE3(pin.rpy.rpyToMatrix(0.1, -0.2, 0.4), np.array([0.01, -0.02, 0.03]))
    by_hand = hand_torques(
        hand,
        report.q,
        solution.forces @ turned.rotation.T,
        points @ turned.rotation.T + turned.translation,
    )
    np.testing.assert_allclose(
        grasp_torques(hand, report.q, solution, turned).torques, by_hand.torques, atol=1e-12
    )
