"""The PyBullet execution on its own: mass properties, and physics that can drop an object."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh

from executor.sim_object import mass_properties
from executor.simulation import GraspToExecute, SimSettings, simulate

ROOT = Path(__file__).resolve().parents[2]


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
    from executor.force_problem import ForceProblem
    from executor.forces import solve_forces
    from executor.hand import default_hand
    from executor.reach import parse_plan, reach_plan
    from fcgrasp.loading import load_polyhedron
    from fcgrasp.planner import plan
    from fcgrasp.report import plan_document

    polyhedron = load_polyhedron(ROOT / "scenarios" / "objects" / "box.obj")
    document = {"schema": 1, **plan_document(plan(polyhedron, 0.5, top_k=4))}
    hand = default_hand()
    chosen, _ = reach_plan(hand, parse_plan(document))
    grasp = parse_plan(document).grasps[chosen.grasp_index]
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
    assert first.phases["hold"]["object_xyz_end"] == pytest.approx(
        second.phases["hold"]["object_xyz_end"], abs=1e-12
    )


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
