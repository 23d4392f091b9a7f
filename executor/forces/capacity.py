"""Force-distribution analysis: how much extra load a grasp can resist, direction by direction.

For a unit direction d of external force (or torque, about the centre of
mass), the capacity is the largest s >= 0 for which some fingertip forces f
hold the object against its load w (weight plus the problem's external
wrench) plus s d:

    maximise s   subject to   G f + s [d; 0] = −w   (or [0; d] for a torque)
                              f_i in the inscribed m-sided pyramid of μ
                              f_min,i <= n_i · f_i <= f_max,i

a linear program (HiGHS through scipy) per direction. The pyramid is the
true one (no planning margin), so the capacity is what the contacts can take
before a finger slips or exceeds f_max; it is conservative against the round
cone by at most the factor cos(π/m) on μ. The same LP machinery gives the
reason a force problem is infeasible (:func:`infeasibility_reason`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog

from executor.forces.problem import ConstraintMatrices, ForceProblem, constraint_matrices
from fcgrasp.errors import InputError

DEFAULT_DIRECTIONS = 64
BACKOFF = 1e-6
"""Relative: the capacity is reported this much below the LP's optimum. At the optimum the
feasible forces are a single point (a vertex of the pyramids and limits), where OSQP and daqp
can both fail; just below it they solve, so a load at the reported capacity is one that
``fcgrasp forces`` answers."""


def fibonacci_sphere(count: int) -> np.ndarray:
    """(count, 3) unit vectors spread evenly and deterministically over the sphere."""
    i = np.arange(count) + 0.5
    z = 1.0 - 2.0 * i / count
    r = np.sqrt(np.maximum(0.0, 1.0 - z * z))
    phi = np.pi * (3.0 - np.sqrt(5.0)) * np.arange(count)
    return np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


def _linprog(cost, a_ub, b_ub, a_eq, b_eq, bounds):
    """HiGHS on the LP; (status, x): 0 optimal, 2 infeasible, 3 unbounded."""
    result = linprog(
        cost, A_ub=a_ub, b_ub=b_ub, A_eq=a_eq, b_eq=b_eq, bounds=bounds, method="highs"
    )
    return result.status, result.x


def _limit_rows(problem: ForceProblem, matrices: ConstraintMatrices, f_max_column: bool):
    """A_ub x <= b_ub over x = [f, extra]: pyramid, f_min and the finite f_max rows.

    With ``f_max_column`` the f_max rows read n_i · f_i − λ f_max,i <= 0 (λ the
    extra variable); otherwise n_i · f_i <= f_max,i.
    """
    finite = np.isfinite(problem.f_max)
    pyramid, normal = matrices.pyramid, matrices.normal
    a_ub = np.vstack([pyramid, -normal, normal[finite]])
    extra = np.zeros((len(a_ub), 1))
    b_ub = np.concatenate([np.zeros(len(pyramid)), -problem.f_min, problem.f_max[finite]])
    if f_max_column:
        extra[len(pyramid) + len(normal) :, 0] = -problem.f_max[finite]
        b_ub[len(pyramid) + len(normal) :] = 0.0
    return np.hstack([a_ub, extra]), b_ub


def limit_scale(problem: ForceProblem, margin: float = 0.0) -> float | None:
    """The smallest λ such that forces with n_i · f_i <= λ f_max,i hold the load.

    The grasp holds the load within its limits iff λ <= 1; λ f_max is then the
    normal force it needs. None when no normal force, however large, holds it
    (in the pyramid of (1 − margin) μ, with n_i · f_i >= f_min,i).
    """
    matrices = constraint_matrices(problem, margin)
    size = matrices.grasp.shape[1]
    a_ub, b_ub = _limit_rows(problem, matrices, f_max_column=True)
    a_eq = np.hstack([matrices.grasp, np.zeros((6, 1))])
    cost = np.zeros(size + 1)
    cost[-1] = 1.0
    bounds = [(None, None)] * size + [(0.0, None)]
    status, x = _linprog(cost, a_ub, b_ub, a_eq, -problem.load(), bounds)
    return float(x[-1]) if status == 0 else None


def infeasibility_reason(problem: ForceProblem, margin: float = 0.0) -> str | None:
    """Why no forces hold the load within the cones and limits, or None if some do."""
    scale = limit_scale(problem, margin)
    cones = f"mu = {problem.mu:g}, {problem.cone_sides}-sided pyramid, margin {margin:g}"
    if scale is None:
        if problem.f_min.any() and limit_scale(problem.replace(f_min=0.0), margin) is not None:
            return (
                f"f_min = {_newtons(problem.f_min)} is too high: pressing that hard, "
                f"friction ({cones}) cannot balance the squeeze"
            )
        return (
            f"friction too low: no forces inside the friction cones ({cones}) balance the "
            "load, however hard the fingers press"
        )
    if scale > 1.0 + 1e-9:
        return (
            f"f_max = {_newtons(problem.f_max)} is too low: holding the load needs "
            f"{_newtons(scale * problem.f_max)} ({cones})"
        )
    return None


def _newtons(values: np.ndarray) -> str:
    values = np.asarray(values, dtype=float)
    if np.allclose(values, values[0]):
        return f"{values[0]:.4g} N"
    return "[" + ", ".join(f"{v:.4g}" for v in values) + "] N"


def resistible_magnitude(
    problem: ForceProblem, matrices: ConstraintMatrices, direction: np.ndarray
) -> float:
    """The largest s >= 0 for which the grasp holds its load plus s · direction (a 6-vector).

    0 when it cannot hold even the load alone; inf when no finite s breaks it. The LP's
    optimum is reduced by :data:`BACKOFF` (relative), the margin the QP needs.
    """
    size = matrices.grasp.shape[1]
    a_ub, b_ub = _limit_rows(problem, matrices, f_max_column=False)
    a_eq = np.hstack([matrices.grasp, np.asarray(direction, dtype=float)[:, None]])
    cost = np.zeros(size + 1)
    cost[-1] = -1.0
    bounds = [(None, None)] * size + [(0.0, None)]
    status, x = _linprog(cost, a_ub, b_ub, a_eq, -problem.load(), bounds)
    if status == 3:
        return float("inf")
    return float(x[-1]) * (1.0 - BACKOFF) if status == 0 else 0.0


@dataclass(frozen=True, eq=False)
class CapacityResult:
    """Per direction: the extra force (N) and torque (N·m) the grasp resists.

    ``limit_scale`` is λ of :func:`limit_scale`, None when the load cannot be held at any
    λ or when no finger has a finite f_max.
    """

    directions: np.ndarray
    force: np.ndarray
    torque: np.ndarray
    holds_load: bool
    limit_scale: float | None
    problem: ForceProblem

    @property
    def min_force(self) -> float:
        """The weakest direction's force capacity (N)."""
        return float(self.force.min())

    @property
    def min_torque(self) -> float:
        """The weakest direction's torque capacity (N·m)."""
        return float(self.torque.min())

    def rows(self) -> list[list]:
        """Table rows: direction, force capacity, torque capacity."""
        return [[d, f, t] for d, f, t in zip(self.directions, self.force, self.torque, strict=True)]

    def as_dict(self) -> dict:
        """JSON fields (capacities of inf become null, and the weakest direction when all are)."""

        def finite(values):
            return [float(v) if np.isfinite(v) else None for v in values]

        def weakest(values):  # no weakest direction when every one is unbounded
            return self.directions[int(np.argmin(values))] if np.isfinite(values).any() else None

        return {
            "definition": "largest extra force (N) / torque about the centre of mass (N*m) "
            "along each direction held within the friction pyramids (no margin) and f_min..f_max",
            "holds_load": self.holds_load,
            "limit_scale": self.limit_scale,
            "directions": self.directions,
            "force": finite(self.force),
            "torque": finite(self.torque),
            "min_force": finite([self.min_force])[0],
            "min_force_direction": weakest(self.force),
            "min_torque": finite([self.min_torque])[0],
            "min_torque_direction": weakest(self.torque),
        }


def _directions(directions) -> np.ndarray:
    """(n, 3) unit directions from a count or from vectors, or :class:`InputError`."""
    if isinstance(directions, bool):
        raise InputError(f"capacity directions must be a count or vectors, got {directions!r}")
    if isinstance(directions, int | np.integer):
        if directions < 1:
            raise InputError(f"the capacity needs at least 1 direction, got {directions}")
        return fibonacci_sphere(int(directions))
    try:
        vectors = np.asarray(directions, dtype=float).reshape(-1, 3)
    except (TypeError, ValueError):
        raise InputError("capacity directions must be 3-vectors of numbers") from None
    lengths = np.linalg.norm(vectors, axis=1)
    if not len(vectors) or not (np.isfinite(lengths).all() and (lengths > 0).all()):
        raise InputError("capacity directions must be non-zero finite 3-vectors")
    return vectors / lengths[:, None]


def grasp_capacity(
    problem: ForceProblem, directions: int | np.ndarray = DEFAULT_DIRECTIONS
) -> CapacityResult:
    """Force and torque capacity over a Fibonacci sphere of directions (or given vectors).

    Given vectors are normalised; a count below 1, no vectors, or a zero or non-finite
    vector is an :class:`InputError`.
    """
    directions = _directions(directions)
    matrices = constraint_matrices(problem, 0.0)
    scale = limit_scale(problem)
    holds = scale is not None and scale <= 1.0 + 1e-9
    if not np.isfinite(problem.f_max).any():
        scale = None  # no finger has a limit to scale: λ is meaningless (the LP gave 0)
    zeros = np.zeros(3)
    force = np.zeros(len(directions))
    torque = np.zeros(len(directions))
    if holds:
        for i, d in enumerate(directions):
            force[i] = resistible_magnitude(problem, matrices, np.concatenate([d, zeros]))
            torque[i] = resistible_magnitude(problem, matrices, np.concatenate([zeros, d]))
    return CapacityResult(directions, force, torque, holds, scale, problem)
