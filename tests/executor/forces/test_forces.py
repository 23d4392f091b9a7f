"""The force QP against answers worked out by hand, and its guarantees.

The cube of half-side a = 5 cm, centre of mass at the origin, gravity along
−z: finger 1 at (−a, 0, 0) pushing +x, finger 2 at (a, 0, 0) pushing −x (an
antipodal pair) and the thumb at (0, −a, 0) pushing +y. The problem is
mirror-symmetric in x, so the (unique) least-norm forces are symmetric:

    f_3 = (0, f_min, 0)                    the thumb presses as little as allowed
    f_1 = ( N, −f_min/2, m g/2)            the fingers carry half the weight each
    f_2 = (−N, −f_min/2, m g/2)            and balance the thumb with friction

x-torque forces the thumb's z-part to 0, y-torque makes the fingers' z-parts
equal. N is the smallest normal force that keeps the tangential part
t = (−f_min/2, m g/2) inside the pyramid of μ_s = (1 − ρ) μ. In finger 1's
contact frame (t1 = −y, towards the thumb across n, as finger 2 lies on n's
line; t2 = n × t1 = −z) t = (f_min/2, −m g/2) lies just past the pyramid
vertex at −90° (every m divisible by 4 puts a vertex there: the tests use
4, 8 and 16), on the face at φ = −π/2 + π/m:

    (f_min/2) sin(π/m) + (m g/2) cos(π/m) = μ_s cos(π/m) N
    N = (m g/2 + (f_min/2) tan(π/m)) / μ_s        (finger 2 by the mirror)
"""

from __future__ import annotations

import numpy as np
import pytest
from cube_grasp import CUBE_NORMALS, CUBE_POINTS, A, cube_problem

from executor.forces.capacity import grasp_capacity
from executor.forces.problem import (
    MARGIN_FLOOR,
    ForceProblem,
    check_settings,
    constraint_matrices,
)
from executor.forces.solve import OsqpForceSolver, solve_forces
from fcgrasp.closure import contact_frames, contact_wrenches
from fcgrasp.errors import InputError

G = 9.81


def closed_form(mass, mu, margin, f_min, sides) -> np.ndarray:
    mu_s = mu * (1.0 - max(margin, MARGIN_FLOOR))
    weight = mass * G
    normal = (weight / 2 + f_min / 2 * np.tan(np.pi / sides)) / mu_s
    return np.array(
        [
            [normal, -f_min / 2, weight / 2],
            [-normal, -f_min / 2, weight / 2],
            [0.0, f_min, 0.0],
        ]
    )


def equilibrium_error(problem: ForceProblem, forces: np.ndarray) -> float:
    """|Σ f + m g + F_ext| + |Σ (p − c) × f + τ_ext|, computed without the grasp map."""
    force = forces.sum(axis=0) + problem.mass * problem.gravity + problem.external_wrench[:3]
    arms = problem.points - problem.center_of_mass
    torque = np.cross(arms, forces).sum(axis=0) + problem.external_wrench[3:]
    return float(np.linalg.norm(force) + np.linalg.norm(torque))


def assert_inside_true_cones(problem: ForceProblem, forces: np.ndarray, margin: float) -> None:
    normal = np.einsum("ij,ij->i", forces, problem.normals)
    tangential = np.linalg.norm(forces - normal[:, None] * problem.normals, axis=1)
    assert np.all(tangential <= problem.mu * normal)
    # The planned margin holds against the round cone: |f_t| <= (1 - ρ) μ f_n.
    assert np.all(tangential <= (1.0 - margin) * problem.mu * normal + 1e-9)
    assert np.all(normal >= problem.f_min - 1e-6) and np.all(normal <= problem.f_max + 1e-6)


@pytest.mark.parametrize(
    ("mass", "mu", "margin", "f_min", "sides"),
    [(0.2, 0.5, 0.2, 0.5, 8), (0.5, 0.8, 0.0, 1.0, 4), (0.1, 0.3, 0.5, 0.2, 16)],
)
@pytest.mark.parametrize("solver", ["osqp", "daqp", "osqp-direct"])
def test_cube_forces_match_the_closed_form(mass, mu, margin, f_min, sides, solver):
    problem = cube_problem(mass=mass, mu=mu, margin=margin, f_min=f_min, cone_sides=sides)
    if solver == "osqp-direct":
        solution = OsqpForceSolver().solve(problem)
    else:
        solution = solve_forces(problem, solver=solver)
    assert solution.status == "optimal" and solution.margin_used == margin
    np.testing.assert_allclose(
        solution.forces, closed_form(mass, mu, margin, f_min, sides), atol=1e-6
    )
    assert equilibrium_error(problem, solution.forces) < 1e-6
    assert solution.residual < 1e-6


def random_grasp(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Three contacts, the first two on one normal line facing each other, and a centre of mass."""
    points = rng.uniform(-0.03, 0.03, size=(3, 3))
    normals = rng.normal(size=(3, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    points[1], normals[1] = points[0] + 0.05 * normals[0], -normals[0]
    return points, normals, rng.uniform(-0.01, 0.01, size=3)


@pytest.mark.parametrize("sides", [3, 4, 5, 6, 7, 8])
def test_pyramid_edges_are_the_closure_tests_cone_edges(sides):
    rng = np.random.default_rng(sides)
    for points, normals, com in [(CUBE_POINTS, CUBE_NORMALS, np.zeros(3))] + [
        random_grasp(rng) for _ in range(5)
    ]:
        problem = ForceProblem(points, normals, 0.4, com, 0.1, cone_sides=sides)
        matrices = constraint_matrices(problem, 0.0)
        mu = matrices.mu_planned
        closure = contact_wrenches(points, normals, mu, com, 1.0, sides)[:, :3]
        # The force QP's pyramid rows, per contact: each closure edge lies on two faces of its
        # contact's pyramid and inside the others, so the pyramid's edges are those edges.
        for i in range(3):
            block = matrices.pyramid[i * sides : (i + 1) * sides, 3 * i : 3 * i + 3]
            values = block @ closure[i * sides : (i + 1) * sides].T
            assert np.all(values <= 1e-12)
            assert np.all((np.abs(values) < 1e-12).sum(axis=0) == 2)
        np.testing.assert_allclose(matrices.frames, contact_frames(points, normals, com))


def test_pyramid_turns_with_the_grasp():
    # Rotating and moving the contacts and the centre of mass turns every pyramid row with them.
    rng = np.random.default_rng(7)
    points, normals, com = random_grasp(rng)
    rotation, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    rotation *= np.sign(np.linalg.det(rotation))
    shift = rng.normal(size=3)
    pyramids = [
        constraint_matrices(ForceProblem(p, n, 0.4, c, 0.1, cone_sides=5)).pyramid
        for p, n, c in (
            (points, normals, com),
            (points @ rotation.T + shift, normals @ rotation.T, com @ rotation.T + shift),
        )
    ]
    turned = np.einsum("rkj,ij->rki", pyramids[0].reshape(-1, 3, 3), rotation).reshape(-1, 9)
    np.testing.assert_allclose(pyramids[1], turned, atol=1e-12)


def test_solution_reports_the_contact_frame_parts_and_margins():
    problem = cube_problem()
    solution = solve_forces(problem)
    expected = closed_form(0.2, 0.5, 0.2, 0.5, 8)
    for finger, force, normal in zip(solution.fingers, expected, CUBE_NORMALS, strict=True):
        f_n = force @ normal
        f_t = np.linalg.norm(force - f_n * normal)
        assert finger.f_normal == pytest.approx(f_n, abs=1e-6)
        assert finger.f_tangential == pytest.approx(f_t, abs=1e-6)
        assert finger.margin == pytest.approx(0.5 * f_n - f_t, abs=1e-6)
        assert finger.margin_ratio == pytest.approx(1 - f_t / (0.5 * f_n), abs=1e-6)
        # The contact-frame force is the same vector in the frame (t1, t2, n).
        np.testing.assert_allclose(finger.frame @ finger.force_contact, finger.force, atol=1e-12)
        assert finger.force_contact[2] == pytest.approx(f_n, abs=1e-9)
    assert [finger.finger for finger in solution.fingers] == [1, 2, 3]


def test_random_loads_balance_to_1e6_inside_the_true_cones():
    rng = np.random.default_rng(3)
    solver = OsqpForceSolver()
    for _ in range(25):
        wrench = np.concatenate([rng.normal(scale=2.0, size=3), rng.normal(scale=0.05, size=3)])
        problem = cube_problem(external_wrench=wrench, f_max=60.0, mu=0.6)
        for solution in (solver.solve(problem), solve_forces(problem)):
            assert solution.status == "optimal", solution.reason
            assert equilibrium_error(problem, solution.forces) < 1e-6
            assert_inside_true_cones(problem, solution.forces, solution.margin_used)
    assert solver.setups == 1  # one set-up for all 25 loads: only the bounds changed


def test_osqp_and_daqp_agree_to_1e4_newton():
    rng = np.random.default_rng(11)
    tilted = np.array([[-A, 0.01, 0.02], [A, -0.01, 0.01], [0.0, -A, -0.015]])
    for points in (CUBE_POINTS, tilted):
        for _ in range(10):
            wrench = np.concatenate([rng.normal(size=3), rng.normal(scale=0.03, size=3)])
            problem = ForceProblem(
                points, CUBE_NORMALS, 0.7, np.zeros(3), 0.3, external_wrench=wrench, f_max=80.0
            )
            osqp, daqp = solve_forces(problem, "osqp"), solve_forces(problem, "daqp")
            direct = OsqpForceSolver().solve(problem)
            assert osqp.ok and daqp.ok and direct.ok
            assert np.abs(osqp.forces - daqp.forces).max() < 1e-4
            assert np.abs(direct.forces - daqp.forces).max() < 1e-4


@pytest.mark.parametrize("mu", [0.001, 0.005])
def test_daqp_answers_when_osqp_stalls_on_tiny_friction(mu):
    # N ~ m g / (2 μ) ~ 100-500 N against eps 1e-9: OSQP stops at its iteration limit.
    problem = cube_problem(mu=mu, mass=0.1, f_max=np.inf)
    expected = closed_form(0.1, mu, 0.2, 0.5, 8)
    for solution in (solve_forces(problem), OsqpForceSolver().solve(problem)):
        assert solution.ok and solution.margin_used == 0.2, solution.reason
        assert solution.solver == "daqp" and solution.attempts[0][:2] == (0.2, "osqp")
        np.testing.assert_allclose(solution.forces, expected, rtol=1e-9, atol=1e-6)
    alone = solve_forces(problem, fallback=None)
    assert alone.attempts[0] == (0.2, "osqp", "not found")  # the failure the fallback covers


TETRAHEDRON = {  # fcgrasp plan scenarios/objects/tetrahedron.stl --mu 0.5, grasp 0, renumbered
    # cyclically (finger 1 on face 3: float32 noise chose that thumb before ties had a tolerance)
    "points": [[-0.015, 0.0086602538, 0.0163299310], [0.0, -0.0173205086, 0.0163299312],
               [0.015, 0.0086602538, 0.0163299310]],
    "normals": [[0.8164965896, -0.4714045009, -0.3333333401], [0.0, 0.9428090350, -0.3333333518],
                [-0.8164965896, -0.4714045009, -0.3333333401]],
    "mu": 0.5,
    "center_of_mass": [0.0, 0.0, 0.016329931095],
}  # fmt: skip


def test_every_load_at_the_reported_capacity_is_solved():
    # At the LP's optimum the feasible set is a single point: OSQP called 18 of 32 directions
    # "primal infeasible" (or gave up), and 2 of them (a vertex of 2 pyramid faces and 2 f_max
    # rows) neither OSQP nor daqp solved; the capacity is reported BACKOFF below it.
    problem = ForceProblem(**TETRAHEDRON, mass=0.1, f_max=10.0)
    capacity = grasp_capacity(problem, 32)
    for direction, force in zip(capacity.directions, capacity.force, strict=True):
        solution = solve_forces(problem.replace(external_wrench=[*(force * direction), 0, 0, 0]))
        assert solution.ok, solution.reason
        assert equilibrium_error(solution.problem, solution.forces) < 1e-6


def test_the_fallback_leaves_osqps_answers_alone():
    solution = solve_forces(cube_problem())
    assert solution.attempts == ((0.2, "osqp", "solved"),) and solution.solver == "osqp"
    assert solution.as_dict()["attempts"] == [{"margin": 0.2, "solver": "osqp", "status": "solved"}]


def test_f_max_too_low_is_infeasible_with_the_needed_force():
    # Without margin the fingers need N = (m g/2 + (f_min/2) tan(π/8)) / μ (closed form).
    needed = closed_form(0.2, 0.5, 0.0, 0.5, 8)[0, 0]
    solution = solve_forces(cube_problem(f_max=0.9 * needed))
    assert solution.status == "infeasible" and solution.forces.shape == (0, 3)
    assert "f_max" in solution.reason and "too low" in solution.reason
    assert f"needs {needed:.4g} N" in solution.reason


def test_margin_is_relaxed_only_when_the_planned_margin_is_out_of_reach():
    loose = closed_form(0.2, 0.5, 0.0, 0.5, 8)[0, 0]
    planned = closed_form(0.2, 0.5, 0.2, 0.5, 8)[0, 0]
    problem = cube_problem(f_max=(loose + planned) / 2)
    relaxed = solve_forces(problem)
    assert relaxed.ok and relaxed.margin_target == 0.2 and relaxed.margin_used == 0.0
    np.testing.assert_allclose(relaxed.forces, closed_form(0.2, 0.5, 0.0, 0.5, 8), atol=1e-6)
    strict = solve_forces(problem, relax_margin=False)
    assert strict.status == "infeasible" and "margin 0.2" in strict.reason


def test_mu_too_small_is_infeasible_whatever_the_squeeze():
    # Fingers offset in z by ±b: their squeeze N makes a y-torque 2 b N that only
    # their z-friction can cancel, a (t1z − t2z) = −2 b N, so |f_t| >= (b/a) N:
    # no normal force helps when μ < b/a (here b/a = 0.6, μ = 0.3).
    b = 0.03
    points = np.array([[-A, 0.0, b], [A, 0.0, -b], [0.0, -A, 0.0]])
    problem = ForceProblem(points, CUBE_NORMALS, 0.3, np.zeros(3), 0.2, f_max=1e6)
    solution = solve_forces(problem)
    assert solution.status == "infeasible"
    assert solution.reason.startswith("friction too low")
    assert OsqpForceSolver().solve(problem).status == "infeasible"
    # With μ above b/a the same contacts hold the cube.
    assert solve_forces(problem.replace(mu=1.0)).ok


def test_load_outside_the_grasp_maps_range_is_infeasible():
    # Three contacts on the x axis cannot exert a torque about it.
    points = np.array([[-A, 0.0, 0.0], [A, 0.0, 0.0], [A / 2, 0.0, 0.0]])
    normals = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    problem = ForceProblem(
        points, normals, 0.5, np.zeros(3), 0.1, external_wrench=[0, 0, 0, 0.01, 0, 0]
    )
    solution = solve_forces(problem)
    assert solution.status == "infeasible" and "rank 5" in solution.reason


def test_solver_reuses_set_up_until_the_contacts_change():
    solver = OsqpForceSolver()
    first = solver.solve(cube_problem())
    again = solver.solve(cube_problem(mass=0.3, f_max=30.0))
    assert solver.setups == 1
    np.testing.assert_allclose(again.forces, closed_form(0.3, 0.5, 0.2, 0.5, 8), atol=1e-6)
    moved = solver.solve(cube_problem(mu=0.6))
    assert solver.setups == 2 and moved.ok and first.ok


def test_json_document_has_the_issue_fields():
    document = solve_forces(cube_problem()).as_dict()
    for key in ("status", "reason", "solver", "mass", "gravity", "external_wrench", "residual"):
        assert key in document
    finger = document["fingers"][0]
    for key in ("finger", "point", "normal", "force", "f_normal", "f_tangential", "margin"):
        assert key in finger
    assert document["gravity"].tolist() == [0.0, 0.0, -9.81]


@pytest.mark.parametrize(
    "changes",
    [
        {"mu": 0.0},
        {"mass": -1.0},
        {"f_min": 5.0, "f_max": 2.0},
        {"f_min": -1.0},
        {"f_max": [1.0, 2.0]},
        {"cone_sides": 2},
        {"margin": 1.0},
        {"external_wrench": [1.0, 2.0, 3.0]},
        {"normals": [[0, 0, 0], [1, 0, 0], [0, 1, 0]]},
        {"points": [[np.nan, 0, 0], [A, 0, 0], [0, -A, 0]]},
    ],
)
def test_bad_input_raises_input_error(changes):
    with pytest.raises(InputError):
        base = {"points": CUBE_POINTS, "normals": CUBE_NORMALS, "center_of_mass": np.zeros(3)}
        ForceProblem(**{**base, "mu": 0.5, "mass": 0.2, **changes})


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        # mass="0.1" and margin=None raised TypeError, mu="0.5" was taken, fingers ValueError.
        ({"mass": "0.1"}, "the mass must be a number, got '0.1'"),
        ({"margin": None}, "the friction margin must be a number, got None"),
        ({"mu": "0.5"}, "mu must be a number, got '0.5'"),
        ({"mass": True}, "the mass must be a number, got True"),
        ({"fingers": ("a", "b", "c")}, "finger numbers must be integers, got ('a', 'b', 'c')"),
        ({"fingers": (1, 2.5, 3)}, "finger numbers must be integers, got (1, 2.5, 3)"),
    ],
)
def test_settings_of_the_wrong_type_are_input_errors(changes, message):
    with pytest.raises(InputError) as raised:
        cube_problem(**changes)
    assert str(raised.value) == message


def test_settings_are_checked_without_contacts():
    check_settings(mu=0.5, center_of_mass=np.zeros(3), mass=0.2, f_max=np.inf)
    for bad in ({"mass": -1.0}, {"f_min": 3.0, "f_max": 2.0}, {"cone_sides": 2}):
        with pytest.raises(InputError):
            check_settings(mu=0.5, center_of_mass=np.zeros(3), **{"mass": 0.2, **bad})


@pytest.mark.parametrize(
    ("f_min", "f_max", "message"),
    [
        (30.0, 20.0, "f_min 30 N exceeds f_max 20 N"),
        ([0.5, 30.0, 0.5], 20.0, "f_min exceeds f_max (finger 2: f_min 30 N > f_max 20 N)"),
        (0.5, [20.0, 0.0, 20.0], "f_max must be positive, got [20, 0, 20] N"),
    ],
)
def test_force_limit_errors_name_both_limits(f_min, f_max, message):
    # "f_max must be positive and >= f_min, got [20.0, 20.0, 20.0]" blamed f_max for an f_min
    # too high and left f_min out.
    with pytest.raises(InputError) as raised:
        cube_problem(f_min=f_min, f_max=f_max)
    assert str(raised.value) == message


def test_unknown_solver_is_input_error():
    with pytest.raises(InputError, match="not installed"):
        solve_forces(cube_problem(), solver="no-such-solver")
