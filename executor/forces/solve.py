"""Fingertip forces: the least squeeze that holds the object with a friction margin (a QP).

Variables: the k fingertip forces f = [f_1; ...; f_k] (N, object frame).

    minimise    ½ Σ |f_i|²
    subject to  G f = −w                          equilibrium, w = [m g + F_ext; τ_ext]
                f_i in the inscribed m-sided pyramid of the cone of μ_s = (1 − ρ) μ
                f_min,i <= n_i · f_i <= f_max,i

ρ (``margin``, default 0.2) keeps every force a fraction ρ of its friction
limit away from slipping: μ f_n − |f_t| >= ρ μ f_n against the true cone.
A pure minimum-norm force would sit on the cone's boundary and slip at the
first disturbance. When no force holds the object with that margin, the QP
is solved again with ρ = 0 (the result says which margin it met).

Equilibrium is eliminated rather than handed to the solver: f = f_p + N z with
f_p = −G⁺ w and N an orthonormal basis of ker G. Since f_p ⟂ ker G the
objective is ½|f_p|² + ½|z|², so the solver sees min ½|z|² over a few
inequalities, and G f = −w holds to rounding whatever the solver's tolerance.

Two ways in: :func:`solve_forces` goes through qpsolvers (any installed
solver), :class:`OsqpForceSolver` keeps OSQP's set-up and only updates the
bounds when the same contacts are solved again with another load. When the
first solver gives no acceptable answer (OSQP stops at its iteration limit on
badly scaled problems, or calls a problem at the edge of feasibility
infeasible), the same reduced QP is solved again with the active-set solver
daqp (:data:`FALLBACK_SOLVER`); ``attempts`` records every solve.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from executor.forces.capacity import infeasibility_reason
from executor.forces.grasp_map import friction_margins
from executor.forces.problem import ConstraintMatrices, ForceProblem, constraint_matrices
from executor.forces.solution import SOLVER_DUST, FingerForce, ForceSolution
from executor.native_output import silenced

DEFAULT_SOLVER = "osqp"
FALLBACK_SOLVER = "daqp"
"""Dual active set: exact on its active set, indifferent to the scale that stalls OSQP."""
OSQP_SETTINGS = {
    "eps_abs": 1e-9,
    "eps_rel": 1e-9,
    "polishing": True,
    "max_iter": 20000,
    "verbose": False,
}
"""Tight tolerances and polishing: the polished solution is exact on its active set."""
FEASIBILITY_TOLERANCE = 1e-6
"""N: largest violation of a planned constraint accepted from a solver."""


@dataclass(frozen=True, eq=False)
class ReducedQP:
    """min ½|z|² s.t. lower <= A z <= upper; forces f = f_p + N z (equilibrium eliminated)."""

    matrices: ConstraintMatrices
    null: np.ndarray
    pinv: np.ndarray
    rank: int
    inequalities: np.ndarray

    def bounds(self, problem: ForceProblem) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """f_p, lower, upper and the equilibrium residual |G f_p + w| for the problem's load."""
        load = problem.load()
        particular = -self.pinv @ load
        residual = float(np.linalg.norm(self.matrices.grasp @ particular + load))
        pyramid = self.matrices.pyramid @ particular
        normal = self.matrices.normal @ particular
        lower = np.concatenate([np.full(len(pyramid), -np.inf), problem.f_min - normal])
        upper = np.concatenate([-pyramid, problem.f_max - normal])
        return particular, lower, upper, residual


def reduce(problem: ForceProblem, margin: float) -> ReducedQP:
    """Eliminate equilibrium from the problem's QP planned with friction margin ``margin``."""
    matrices = constraint_matrices(problem, margin)
    u, s, vt = np.linalg.svd(matrices.grasp)
    rank = int((s > 1e-10 * max(s[0], 1.0)).sum())
    null = vt[rank:].T
    pinv = vt[:rank].T @ np.diag(1.0 / s[:rank]) @ u[:, :rank].T
    inequalities = np.vstack([matrices.pyramid, matrices.normal]) @ null
    return ReducedQP(matrices, null, pinv, rank, inequalities)


Backend = Callable[[ReducedQP, np.ndarray, np.ndarray, float], tuple[np.ndarray | None, str]]
"""(reduced QP, lower, upper, margin) -> (z or None, the solver's status)."""


def solve_forces(
    problem: ForceProblem,
    solver: str = DEFAULT_SOLVER,
    relax_margin: bool = True,
    fallback: str | None = FALLBACK_SOLVER,
) -> ForceSolution:
    """The least-squeeze forces of ``problem`` with a qpsolvers solver (OSQP by default).

    When ``solver`` gives no acceptable answer, ``fallback`` (daqp; None: none) tries again.
    """
    check_solver(solver)
    return _solve(problem, [(solver, _qpsolvers_backend(solver))], relax_margin, fallback)


class OsqpForceSolver:
    """OSQP used directly, set up once per contact set and reused for new loads.

    :meth:`solve` takes a whole :class:`ForceProblem`; when its contacts, μ,
    pyramid and margin are those of the previous call (only the load or the
    force limits changed) the QP matrices are the same, so only the bounds are
    updated (``OSQP.update(l=..., u=...)``) and OSQP warm-starts from its last
    solution. Otherwise it sets up again.
    """

    def __init__(self, fallback: str | None = FALLBACK_SOLVER, **settings) -> None:
        self.settings = {**OSQP_SETTINGS, **settings}
        self.fallback = fallback
        self._structure: ForceProblem | None = None
        self._instances: dict[float, tuple[ReducedQP, object]] = {}
        self.setups = 0

    def solve(self, problem: ForceProblem, relax_margin: bool = True) -> ForceSolution:
        """The least-squeeze forces of ``problem`` (same contract as :func:`solve_forces`)."""
        if self._structure is None or not self._structure.same_structure(problem):
            self._instances.clear()
            self._structure = problem
        return _solve(
            problem, [("osqp", self._backend)], relax_margin, self.fallback, self._reduced
        )

    def _reduced(self, problem: ForceProblem, margin: float) -> ReducedQP:
        if margin not in self._instances:
            self._instances[margin] = (reduce(problem, margin), None)
        return self._instances[margin][0]

    def _backend(self, reduced: ReducedQP, lower: np.ndarray, upper: np.ndarray, margin: float):
        import osqp
        import scipy.sparse as sp

        solver = self._instances[margin][1]
        if solver is None:
            count = reduced.inequalities.shape[1]
            solver = osqp.OSQP()
            solver.setup(
                sp.eye(count, format="csc"),
                np.zeros(count),
                sp.csc_matrix(reduced.inequalities),
                lower,
                upper,
                **self.settings,
            )
            self._instances[margin] = (reduced, solver)
            self.setups += 1
        else:
            solver.update(l=lower, u=upper)
        result = solver.solve(raise_error=False)
        found = result.info.status_val in (
            osqp.SolverStatus.OSQP_SOLVED,
            osqp.SolverStatus.OSQP_SOLVED_INACCURATE,
        )
        return (np.array(result.x) if found else None), str(result.info.status)


def check_solver(solver: str) -> None:
    """:class:`InputError` unless ``solver`` is an installed qpsolvers backend."""
    import qpsolvers

    if solver not in qpsolvers.available_solvers:
        from fcgrasp.errors import InputError

        raise InputError(
            f"QP solver {solver!r} is not installed; available: "
            + ", ".join(sorted(qpsolvers.available_solvers))
        )


def _qpsolvers_backend(solver: str) -> Backend:
    def backend(reduced: ReducedQP, lower: np.ndarray, upper: np.ndarray, margin: float):
        return _qpsolvers_solve(solver, reduced, lower, upper)

    return backend


def _solve(
    problem: ForceProblem,
    solvers: list[tuple[str, Backend]],
    relax_margin: bool,
    fallback: str | None,
    reducer: Callable[[ForceProblem, float], ReducedQP] = reduce,
) -> ForceSolution:
    """Solve with the problem's margin, then (if allowed and needed) with none.

    Each margin is tried with every solver in turn (the fallback after the first) until one
    answers within the constraints. All output is discarded meanwhile
    (:func:`~executor.native_output.silenced`): OSQP prints "Polishing not needed ..." even
    when not verbose, which corrupted ``--json`` output.
    """
    if fallback is not None and fallback != solvers[0][0]:
        check_solver(fallback)
        solvers = [*solvers, (fallback, _qpsolvers_backend(fallback))]
    margins = [problem.margin] + ([0.0] if relax_margin and problem.margin > 0 else [])
    elapsed, attempts = 0.0, []
    for margin in margins:
        reduced = reducer(problem, margin)
        particular, lower, upper, residual = reduced.bounds(problem)
        if residual > 1e-9 * max(1.0, float(np.linalg.norm(problem.load()))):
            reason = (
                f"the contacts cannot balance the load: the grasp map has rank {reduced.rank} "
                f"< 6 and the load has a part outside its range ({residual:.3g})"
            )
            return _negative(problem, "infeasible", reason, solvers[0][0], "not solved", elapsed)
        for name, backend in solvers:
            start = time.perf_counter()
            if reduced.null.shape[1] == 0:
                z, status = np.zeros(0), "fixed by equilibrium"
                if not _within(reduced.inequalities @ z, lower, upper):
                    z, status = None, "infeasible"
            else:
                with silenced():
                    z, status = backend(reduced, lower, upper, margin)
            elapsed += time.perf_counter() - start
            attempts.append((margin, name, status))
            if z is not None and _within(reduced.inequalities @ z, lower, upper):
                forces = particular + reduced.null @ z
                return positive(problem, reduced.matrices, forces, attempts, elapsed)
            if reduced.null.shape[1] == 0:
                break  # no solver involved: another one would not change the answer
    solver, status = attempts[-1][1:]
    reason = infeasibility_reason(problem, margins[-1])
    if reason is None:
        names = [name for name, _ in solvers]
        what = f"solvers {' and '.join(names)}" if len(names) > 1 else f"solver {names[0]}"
        reason = f"{what} did not find the forces (status: {status})"
        return _negative(problem, "failed", reason, solver, status, elapsed, attempts)
    return _negative(problem, "infeasible", reason, solver, status, elapsed, attempts)


def _within(values: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> bool:
    return bool(
        np.all(values >= lower - FEASIBILITY_TOLERANCE)
        and np.all(values <= upper + FEASIBILITY_TOLERANCE)
    )


def _qpsolvers_solve(solver: str, reduced: ReducedQP, lower, upper):
    """One solve through qpsolvers' Problem/solve_problem, inequalities as G z <= h."""
    import qpsolvers

    finite_upper, finite_lower = np.isfinite(upper), np.isfinite(lower)
    a = reduced.inequalities
    g = np.vstack([a[finite_upper], -a[finite_lower]])
    h = np.concatenate([upper[finite_upper], -lower[finite_lower]])
    count = a.shape[1]
    qp = qpsolvers.Problem(np.eye(count), np.zeros(count), g, h)
    settings = {**OSQP_SETTINGS, "raise_error": False} if solver == "osqp" else {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # qpsolvers warns on every infeasible problem
        solution = qpsolvers.solve_problem(qp, solver=solver, **settings)
    found = bool(solution.found) and solution.x is not None
    return (np.asarray(solution.x) if found else None), ("solved" if found else "not found")


def positive(problem, matrices, forces, attempts, elapsed) -> ForceSolution:
    """The solution of ``problem`` with ``forces`` (its constraint ``matrices``)."""
    forces = forces.reshape(-1, 3)
    frames = matrices.frames
    f_normal, f_tangential, margins = friction_margins(forces, frames, problem.mu)
    fingers = tuple(
        FingerForce(
            finger=problem.fingers[i],
            point=problem.points[i],
            normal=problem.normals[i],
            frame=frames[i],
            force=forces[i],
            force_contact=frames[i].T @ forces[i],
            f_normal=float(f_normal[i]),
            f_tangential=float(f_tangential[i]),
            margin=float(margins[i]),
            margin_ratio=float(margins[i] / (problem.mu * f_normal[i]))
            if f_normal[i] >= SOLVER_DUST
            else None,
        )
        for i in range(problem.count)
    )
    residual = float(np.linalg.norm(matrices.grasp @ forces.ravel() + problem.load()))
    margin, solver, status = attempts[-1]
    return ForceSolution(
        "optimal", None, solver, status, fingers, residual, problem.margin, margin, elapsed,
        problem, tuple(attempts),
    )  # fmt: skip


def _negative(problem, status, reason, solver, solver_status, elapsed, attempts=()):
    return ForceSolution(
        status, reason, solver, solver_status, (), None, problem.margin, None, elapsed,
        problem, tuple(attempts),
    )  # fmt: skip
