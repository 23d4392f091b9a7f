"""Force-distribution analysis: closed-form capacities of the cube grasp, consistency with the QP.

Cube of half-side a, fingers 1 and 2 antipodal on the x faces, the thumb on
the −y face, f_min = 0. An extra vertical force s along ∓z is carried by the
fingers' friction only: the thumb's z-friction is zero by the x-torque
balance, and each finger carries at most μ f_max along z (z is a vertex
direction of the inscribed 8-sided pyramid in both fingers' frames, so the
pyramid reaches the round cone there). Hence

    capacity(−z) = 2 μ f_max − m g,     capacity(+z) = 2 μ f_max + m g.

With f_min > 0 the thumb pushes f_min along +y, which the fingers' friction
balances (−f_min/2 each along y): at full friction along z that tangent lies
on the pyramid face next to the z vertex, which gives up (f_min/2) tan(π/8)
per finger, so both capacities drop by f_min tan(π/8).
"""

from __future__ import annotations

from functools import partial

import cube_grasp
import numpy as np
import pytest

from executor.forces.capacity import fibonacci_sphere, grasp_capacity, limit_scale
from executor.forces.capacity_plot import plot_capacity
from executor.forces.disturbance_margin import (
    DisturbanceWarning,
    disturbance_loads,
    squeeze_problem,
    warn_unresisted,
)
from executor.forces.problem import ForceProblem
from executor.forces.solve import solve_forces
from executor.sim.types import Disturbance
from fcgrasp.errors import InputError

cube_problem = partial(cube_grasp.cube_problem, f_min=0.0)  # the docstring's f_min = 0


@pytest.mark.parametrize("f_min", [0.0, 0.5, 2.0])
def test_vertical_capacity_matches_the_closed_form(f_min):
    # With f_min > 0 the fingers' friction also balances the thumb's push f_min: along the
    # face next to the z vertex that costs f_min tan(π/8) (docs/forces.md said "exactly
    # 2 μ f_max ∓ m g" for any f_min).
    problem = cube_problem(f_min=f_min)
    result = grasp_capacity(problem, np.array([[0.0, 0.0, -1.0], [0.0, 0.0, 1.0]]))
    weight, thumb = 0.2 * 9.81, f_min * np.tan(np.pi / 8)
    # The LP's pyramid is shrunk by 1e-6 (MARGIN_FLOOR): hence the tolerance.
    assert result.force[0] == pytest.approx(2 * 0.5 * 20.0 - thumb - weight, rel=1e-5)
    assert result.force[1] == pytest.approx(2 * 0.5 * 20.0 - thumb + weight, rel=1e-5)
    assert result.holds_load


def test_limit_scale_is_the_needed_normal_force_over_f_max():
    # Holding the weight alone needs N = m g / (2 μ) at each finger (vertex direction).
    problem = cube_problem()
    assert limit_scale(problem) * 20.0 == pytest.approx(0.2 * 9.81 / (2 * 0.5), rel=1e-5)


def test_capacity_is_where_the_qp_stops_finding_forces():
    problem = cube_problem(f_min=0.5, margin=0.0)
    result = grasp_capacity(problem, 12)
    assert result.holds_load and np.all(result.force > 0) and np.all(result.torque > 0)
    for d, force, torque in zip(result.directions, result.force, result.torque, strict=True):
        for wrench in (
            np.concatenate([d * force, np.zeros(3)]),
            np.concatenate([0 * d, d * torque]),
        ):
            inside = solve_forces(problem.replace(external_wrench=0.99 * wrench))
            outside = solve_forces(problem.replace(external_wrench=1.01 * wrench))
            assert inside.ok and outside.status == "infeasible"


def test_minimum_and_json_name_the_weakest_direction():
    result = grasp_capacity(cube_problem(), 16)
    document = result.as_dict()
    weakest = int(np.argmin(result.force))
    assert document["min_force"] == pytest.approx(result.force.min())
    np.testing.assert_allclose(document["min_force_direction"], result.directions[weakest])
    assert len(document["force"]) == len(document["torque"]) == 16


def test_capacity_is_zero_when_the_load_cannot_be_held():
    result = grasp_capacity(cube_problem(f_max=1.0), 8)
    assert not result.holds_load and result.limit_scale > 1.0
    assert np.all(result.force == 0) and np.all(result.torque == 0)


def test_unlimited_fingers_resist_any_force_of_a_force_closure_grasp():
    result = grasp_capacity(cube_problem(f_max=np.inf), 6)
    assert np.all(np.isinf(result.force))
    assert result.as_dict()["min_force"] is None


def test_fibonacci_directions_are_unit_deterministic_and_spread():
    directions = fibonacci_sphere(64)
    np.testing.assert_allclose(np.linalg.norm(directions, axis=1), 1.0)
    np.testing.assert_array_equal(directions, fibonacci_sphere(64))
    distances = np.linalg.norm(directions[:, None] - directions[None], axis=2)
    np.fill_diagonal(distances, np.inf)
    assert distances.min() > 0.3  # no two directions crowd together
    assert np.abs(directions.mean(axis=0)).max() < 0.05  # balanced over the sphere


@pytest.mark.parametrize(
    ("directions", "message"),
    [
        # A count of 0 and zero or NaN vectors raised numpy's or linprog's ValueError.
        (0, "at least 1 direction, got 0"),
        (True, "a count or vectors"),
        (np.zeros((2, 3)), "non-zero finite 3-vectors"),
        ([[np.nan, 0, 1]], "non-zero finite 3-vectors"),
        (np.zeros((0, 3)), "non-zero finite 3-vectors"),
        ([[1, 0]], "3-vectors of numbers"),
    ],
)
def test_bad_directions_are_input_errors(directions, message):
    with pytest.raises(InputError, match=message):
        grasp_capacity(cube_problem(), directions)


def test_plot_of_coplanar_directions_is_an_input_error(tmp_path):
    # Qhull's QhullError came out raw.
    angles = np.linspace(0, 2 * np.pi, 6, endpoint=False)
    ring = np.column_stack([np.cos(angles), np.sin(angles), np.zeros(6)])
    with pytest.raises(InputError, match="lie in one plane"):
        plot_capacity(grasp_capacity(cube_problem(), ring), tmp_path / "ring.png")


def test_plot_writes_a_png(tmp_path):
    path = plot_capacity(grasp_capacity(cube_problem(), 12), tmp_path / "capacity.png")
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000


def _red_pixels(path) -> tuple[int, int]:
    """The red pixels of the left (force) and right (torque) halves of a capacity picture."""
    from matplotlib.image import imread

    rgb = imread(path)[..., :3]
    red = (rgb[..., 0] > 0.8) & (rgb[..., 1] < 0.3) & (rgb[..., 2] < 0.3)
    half = red.shape[1] // 2
    return int(red[:, :half].sum()), int(red[:, half:].sum())


def test_plot_shows_the_weakest_direction_in_both_panels(tmp_path):
    # The grasp of docs/capacity_cube.png (5 cm cube, thumb on -y): its weakest torque points
    # behind the surface, and matplotlib's depth sort drew every line and text below every
    # surface, so the torque panel had no red at all.
    a = 0.025
    points = [[0, a, a], [a, 0, a], [0, -a, a]]
    normals = [[0, -1, 0], [-1, 0, 0], [0, 1, 0]]
    problem = ForceProblem(points, normals, 0.5, [0, 0, a], 0.1, f_max=10.0)
    path = plot_capacity(grasp_capacity(problem, 12), tmp_path / "capacity.png")
    force, torque = _red_pixels(path)
    assert force > 100 and torque > 100


def test_plot_refuses_a_grasp_that_drops_its_load(tmp_path):
    with pytest.raises(InputError):
        plot_capacity(grasp_capacity(cube_problem(f_max=1.0), 8), tmp_path / "x.png")


def test_squeeze_load_leaves_out_a_finger_that_does_not_press():
    # With f_min 0 the thumb's QP normal force was solver dust, -2e-17 N: the squeeze problem
    # (f_min = f_max = f_n) was refused with "f_min must be >= 0 N" (fcgrasp run, exit 2).
    problem = cube_problem(mass=0.1)
    normal = np.array([1.07, 1.07, -2.1e-17])
    push = Disturbance(force=(0.0, 0.0, -0.5))
    (load,) = disturbance_loads(problem, normal, np.eye(3), [push])
    held = squeeze_problem(problem, normal)
    assert held.fingers == (1, 2) and held.f_min.tolist() == held.f_max.tolist() == [1.07, 1.07]
    # The pressing pair carries s along -z up to 2 μ N - m g by friction (μ shrunk by 1e-6).
    assert load["load_squeeze"] == pytest.approx(0.5 / (2 * 0.5 * 1.07 - 0.1 * 9.81), rel=1e-4)
    assert squeeze_problem(problem, np.zeros(3)) is None
    (idle,) = disturbance_loads(problem, np.zeros(3), np.eye(3), [push, Disturbance()])[:1]
    assert idle["load_squeeze"] is None and idle["load_limit"] is not None


def test_a_disturbance_beyond_the_squeeze_is_warned_of_with_its_load():
    # f_min 0 or a light squeeze: load_squeeze null or >= 1, and the run's first word of it was
    # "dropped ... moved in the hand". The squeeze along -z is 2 μ N - m g = 0.089 N here.
    problem = cube_problem(mass=0.1)
    normal = np.array([1.07, 1.07, 0.0])
    disturbances = [
        Disturbance(force=(0.0, 0.0, -0.05)),  # within: no warning
        Disturbance(force=(0.0, 0.0, -0.5)),  # 5.6 times the squeeze, 3 % of the limits'
        Disturbance(force=(0.0, 0.0, -50.0)),  # beyond f_max too
    ]
    loads = disturbance_loads(problem, normal, np.eye(3), disturbances)
    with pytest.warns(DisturbanceWarning) as caught:
        warn_unresisted(loads, "cube")
    first, second = (str(w.message) for w in caught)
    assert first == (
        "scenario 'cube': execution.disturbances[1] (force [0, 0, -0.5] N, torque [0, 0, 0] N m) "
        f"is {loads[1]['load_squeeze']:.3g} times what the planned squeeze resists by friction "
        f"alone (load_squeeze {loads[1]['load_squeeze']:.3g}; fingers pressing up to f_max would "
        f"resist it: load_limit {loads[1]['load_limit']:.3g}), and the controller keeps the "
        "planned forces: the object may move in the hand"
    )
    assert "5.62 times" in first and loads[1]["load_limit"] < 1 <= loads[2]["load_limit"]
    assert second.startswith("scenario 'cube': execution.disturbances[2] (force [0, 0, -50] N")
    assert "f_max would not resist it: load_limit" in second


def test_a_squeeze_that_resists_nothing_is_warned_of_as_null():
    problem = cube_problem(mass=0.1)
    (load,) = disturbance_loads(problem, np.zeros(3), np.eye(3), [Disturbance(torque=(0, 0, 1))])
    assert load["load_squeeze"] is None  # no finger presses
    with pytest.warns(DisturbanceWarning) as caught:
        warn_unresisted([load], "cube")
    (message,) = (str(w.message) for w in caught)
    assert message.startswith(
        "scenario 'cube': execution.disturbances[0] (force [0, 0, 0] N, torque [0, 0, 1] N m) is "
        "beyond the planned squeeze, which resists none of it by friction alone (load_squeeze "
        "null; fingers pressing up to f_max "
    )
