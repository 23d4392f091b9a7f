"""Grasp IK: on target, inside the limits, deterministic; starts; the step QP."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from test_reach_plans import GRASPS, OBJECTS

from executor.hand.collision import Scene
from executor.hand.kinematics import fingertips
from executor.hand.model import default_hand
from executor.reaching.ik import (
    IKOptions,
    Targets,
    fit_wrist,
    solve_from,
    solve_grasp_ik,
    start_poses,
)
from executor.reaching.ik_qp import StepQP, StepQPError
from fcgrasp.loading import load_polyhedron


@pytest.fixture(scope="module")
def hand():
    return default_hand()


@pytest.fixture(scope="module")
def cube():
    polyhedron = load_polyhedron(OBJECTS / "cube.stl")
    return Scene.from_mesh(polyhedron.vertices, polyhedron.triangles)


def _targets(hand, name="cube.stl", k=0) -> Targets:
    points, normals = GRASPS[name][k]
    return Targets.from_contacts(points, normals, hand.tip_radius)


def test_solution_is_on_target_inside_limits_and_near_fig1a(hand, cube):
    result = solve_grasp_ik(hand, _targets(hand), cube)
    best = result.best
    assert best.feasible(result.options) and best.converged
    assert best.residual < 2e-5
    joints = best.q[7:]
    assert np.all(joints >= hand.lower - 1e-9) and np.all(joints <= hand.upper + 1e-9)
    tips = fingertips(hand, best.q)
    np.testing.assert_allclose(tips.centres, _targets(hand).centres, atol=2e-5)
    # The posture term keeps the joints within a sensible distance of Fig. 1a.
    assert np.abs(joints - hand.poses["fig1a"]).max() < np.radians(60)


def test_results_are_identical_across_runs(hand, cube):
    first = solve_grasp_ik(hand, _targets(hand, "cube.stl", 1), cube)
    second = solve_grasp_ik(hand, _targets(hand, "cube.stl", 1), cube)
    assert np.array_equal(first.best.q, second.best.q)
    assert [a.iterations for a in first.attempts] == [a.iterations for a in second.attempts]


def test_out_of_reach_targets_are_not_feasible(hand):
    # Thumb and fingers 25 cm apart: more than two straight digits can bridge.
    targets = Targets(
        np.array([[0.125, -0.02, 0.1], [0.125, 0.02, 0.1], [-0.125, 0.0, 0.1]]),
        np.array([[-1.0, 0, 0], [-1.0, 0, 0], [1.0, 0, 0]]),
    )
    result = solve_grasp_ik(hand, targets, None, IKOptions(starts=2))
    assert not result.best.feasible(result.options)
    assert result.best.residual > 0.005 and len(result.attempts) == 2


def test_pad_angle_above_the_limit_is_reported_as_off_the_pad(hand, cube):
    from executor.plans.reader import PlannedGrasp
    from executor.reaching.reach import assess

    points, normals = GRASPS["cube.stl"][0]
    grasp = PlannedGrasp(0, np.array(points, dtype=float), np.array(normals, dtype=float))
    loose = assess(hand, grasp, pin.SE3.Identity(), cube)
    assert loose.reachable and np.all(loose.pad_angles < np.radians(60))
    # The default solution's finger pads are about 21 deg off; 15 deg cannot be met.
    strict = assess(hand, grasp, pin.SE3.Identity(), cube, IKOptions(pad_limit=np.radians(15)))
    assert not strict.reachable and strict.reason.startswith("contact off the pad")


def test_fitted_wrist_puts_the_palm_above_a_table_grasp(hand):
    wrist = fit_wrist(hand, _targets(hand))
    assert wrist.rotation[2, 2] < -0.9  # palm normal points down at the object
    poses = start_poses(hand, _targets(hand), 5)
    assert len(poses) == 5 and poses[0].isApprox(wrist)
    assert all(not a.isApprox(b) for i, a in enumerate(poses) for b in poses[i + 1 :])


def test_step_qp_matches_the_constrained_minimiser():
    rng = np.random.default_rng(11)
    m = rng.normal(size=(4, 4))
    P = m @ m.T + np.eye(4)
    c = rng.normal(size=4)
    free = -np.linalg.solve(P, c)
    # Box |x_k| <= half of the free minimiser's largest entry: at least one active bound.
    bound = 0.5 * np.abs(free).max()
    G = np.vstack([np.eye(4), -np.eye(4)])
    h = np.full(8, bound)
    qp = StepQP(4, 8)
    x = qp.solve(P, c, G, h)
    assert np.all(G @ x <= h + 1e-6) and qp.solver_calls == 1
    # KKT by brute force: no feasible random point is better.
    cost = lambda y: 0.5 * y @ P @ y + c @ y  # noqa: E731
    samples = rng.uniform(-bound, bound, size=(2000, 4))
    assert cost(x) <= min(cost(s) for s in samples) + 1e-6
    # An inactive box is solved without the solver, exactly.
    y = qp.solve(P, c, G, np.full(8, 10 * np.abs(free).max()))
    np.testing.assert_allclose(y, free)
    assert qp.shortcuts == 1


def test_wrist_of_identity_configuration_round_trips(hand):
    wrist = pin.SE3(pin.exp3(np.array([0.1, -0.2, 0.3])), np.array([0.1, 0.2, 0.3]))
    q = hand.configuration(wrist, {"f1_prox": 0.4})
    assert hand.wrist_pose(q).isApprox(wrist)
    assert hand.joint_values(q)["f1_prox"] == 0.4


def test_a_step_the_solver_solves_neither_with_nor_without_clearance_ends_the_start(
    hand, cube, monkeypatch
):
    def fail(self, P, c, G, h):
        raise StepQPError("daqp: exit flag -1")

    monkeypatch.setattr(StepQP, "solve", fail)
    targets = _targets(hand)
    q = hand.configuration(start_poses(hand, targets, 1)[0])
    attempt = solve_from(hand, targets, q, cube, IKOptions())
    assert attempt.iterations == 1 and attempt.qp_failures == 1 and not attempt.converged
    assert np.array_equal(attempt.q, q)


def test_the_l_extrusion_grasp_whose_fallback_step_failed_gets_an_answer():
    """The StepQPError of the fallback step (no clearance rows) left the IK: reach exited 2,
    "bad input", on this valid plan (the L extrusion at 0.6 scale, moved on the table).
    OSQP failed both steps there (out of iterations); daqp solves every step, and the IK
    converges to a fingertip 1.27 mm into the object: an answer, unreachable. The failure
    path itself: ``test_a_step_the_solver_solves_neither_with_nor_without_clearance_...``."""
    from test_reach_plans import plan_document

    from executor.plans.reader import parse_plan
    from executor.reaching.reach import scene_for

    points = [[0.048, 0.009, 0.012], [0.0261174934726, 0.018, 0.012], [0.0, 0.009, 0.012]]
    normals = [[-1, 0, 0], [0, -1, 0], [1, 0, 0]]
    plan = parse_plan(plan_document(OBJECTS / "l_extrusion.obj", [(points, normals)], 0.6))
    values = [-0.26344942359397827, -0.03493654590245954, 0.0, 0.0, -0.0, 2.392995275360833]
    pose, scene = scene_for(plan, values)
    hand = default_hand()
    grasp = plan.grasps[0]
    targets = Targets.from_contacts(
        [pose.act(p) for p in grasp.points], grasp.normals @ pose.rotation.T, hand.tip_radius
    )
    result = solve_grasp_ik(hand, targets, scene, IKOptions(starts=1))
    attempt = result.attempts[0]
    assert attempt.qp_failures == 0 and attempt.converged
    assert not attempt.feasible(result.options)
    assert [(c.body, c.other) for c in attempt.collisions] == [("f2_tip", "object")]


def test_clearance_rows_skip_only_shapes_that_are_far_from_the_object(hand, cube, monkeypatch):
    # Along the IK from the fitted start: the rows left inactive without a distance query
    # (bounding sphere beyond the activation distance of the object's box) are the rows
    # that the query of every shape gives.
    import pink

    from executor.hand.kinematics import update
    from executor.reaching.ik import start_poses
    from executor.reaching.ik_terms import ClearanceLimit

    limit = ClearanceLimit(hand, cube, slack=2e-4)
    targets = _targets(hand)
    skipped = 0
    for wrist in start_poses(hand, targets, 5):
        q = hand.configuration(wrist)
        configuration = pink.Configuration(hand.model, update(hand, q), q)
        rows, bounds = limit.compute_qp_inequalities(configuration, 1.0)
        centres = np.array(
            [configuration.data.oMi[o.parentJoint].act(o.placement).translation
             for o in hand.collision_model.geometryObjects]
        )[limit.avoiding]  # fmt: skip
        skipped += int(np.sum(cube.box_distance(centres) - limit.radii > limit.activation))
        with monkeypatch.context() as patch:
            patch.setattr(cube, "box_distance", lambda points: np.zeros(len(points)))
            every_rows, every_bounds = limit.compute_qp_inequalities(configuration, 1.0)
        assert np.array_equal(rows, every_rows) and np.array_equal(bounds, every_bounds)
    assert 0 < skipped < 5 * len(limit.avoiding)  # some shapes skipped, some queried


def test_collision_checks_skip_only_shapes_that_keep_their_rule(hand, cube, monkeypatch):
    # Configurations about the IK starts, some colliding: the collisions found with the
    # bounding-box shortcut are those found by asking coal for every shape.
    from executor.hand.collision import find_collisions
    from executor.hand.kinematics import update
    from executor.reaching.ik import start_poses

    rng = np.random.default_rng(6)
    found_some = 0
    for wrist in start_poses(hand, _targets(hand), 5):
        for _ in range(6):
            joints = rng.uniform(hand.lower, hand.upper)
            data = update(hand, np.concatenate([hand.configuration(wrist)[:7], joints]))
            fast = find_collisions(hand, data, cube)
            with monkeypatch.context() as patch:
                patch.setattr(cube, "box_distance", lambda points: np.zeros(len(points)))
                every = find_collisions(hand, data, cube)
            assert fast == every
            found_some += any(c.other == "object" for c in fast)
    assert found_some > 0
