"""The squeeze chosen for expected loads: each load within its squeeze capacity, the least
such forces, and none when f_max does not allow it (executor/forces/expected_loads.py)."""

from __future__ import annotations

import numpy as np

from executor.forces.disturbance_margin import disturbance_loads
from executor.forces.expected_loads import default_loads, squeeze_for_loads
from executor.forces.problem import ForceProblem
from executor.forces.solve import solve_forces
from executor.sim.types import Disturbance

# Three fingers round a vertical axis, pressing horizontally (a box's side faces, roughly).
ANGLES = np.radians([0.0, 120.0, 240.0])
POINTS = 0.03 * np.column_stack([np.cos(ANGLES), np.sin(ANGLES), np.zeros(3)])
NORMALS = -POINTS / 0.03


def problem(f_max: float = 20.0) -> ForceProblem:
    return ForceProblem(POINTS, NORMALS, 0.5, np.zeros(3), mass=0.1, f_max=f_max)


def test_every_default_load_is_within_the_squeeze_capacity_of_the_chosen_forces():
    least = solve_forces(problem())
    loads = default_loads(0.1, np.eye(3))
    pushes = [Disturbance(force=tuple(load[:3]), duration=0.1) for load in loads]
    before = disturbance_loads(problem(), [f.f_normal for f in least.fingers], np.eye(3), pushes)
    assert max(load["load_squeeze"] for load in before) > 1  # the least squeeze gives way
    chosen = squeeze_for_loads(problem(), loads, 0.2)
    normal = np.array([f.f_normal for f in chosen.fingers])
    after = disturbance_loads(problem(), normal, np.eye(3), pushes)
    assert max(load["load_squeeze"] for load in after) < 1
    assert chosen.residual < 1e-9 and min(f.margin_ratio for f in chosen.fingers) >= 0.2 - 1e-6
    assert normal.sum() > sum(f.f_normal for f in least.fingers)


def test_loads_beyond_f_max_leave_no_such_squeeze():
    loads = default_loads(0.1, np.eye(3)) * 100.0
    assert squeeze_for_loads(problem(), loads, 0.2) is None


def test_the_default_loads_are_half_the_weight_along_the_worlds_axes_in_the_object_frame():
    rotation = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # yaw 90 deg
    loads = default_loads(0.2, rotation)
    assert np.allclose(np.linalg.norm(loads[:, :3], axis=1), 0.5 * 0.2 * 9.81)
    assert np.allclose(loads[0, :3] @ rotation.T, [0.981, 0.0, 0.0])  # +x of the world
    assert not loads[:, 3:].any()
