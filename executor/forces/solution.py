"""The answer of the force QP: per-finger forces and friction margins, status, JSON fields.

Built by :mod:`executor.forces.solve`; read by the CLI, the run and the torque check.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from executor.forces.problem import ForceProblem

SOLVER_DUST = 1e-9
"""N: forces and margins smaller than this are rounding left by the solver, not a push. A
finger whose normal force is below it does not press (``f_min`` 0): its margin ratio is None."""


@dataclass(frozen=True, eq=False)
class FingerForce:
    """One finger's force: object frame, contact frame (t1, t2, n) and friction margin."""

    finger: int
    point: np.ndarray
    normal: np.ndarray
    frame: np.ndarray
    force: np.ndarray
    force_contact: np.ndarray
    f_normal: float
    f_tangential: float
    margin: float
    margin_ratio: float | None

    def as_dict(self) -> dict:
        """JSON fields; ``frame`` rows are t1, t2, n; margin = μ f_n − |f_t| (N).

        ``margin_ratio`` = margin / (μ f_n), None when the finger does not press (f_n = 0).
        """
        return {
            "finger": self.finger,
            "point": self.point,
            "normal": self.normal,
            "force": self.force,
            "force_contact": self.force_contact,
            "frame": self.frame.T,
            "f_normal": self.f_normal,
            "f_tangential": self.f_tangential,
            "margin": self.margin,
            "margin_ratio": self.margin_ratio,
        }


@dataclass(frozen=True, eq=False)
class ForceSolution:
    """The answer of the force QP: forces or the reason there are none.

    ``status`` is "optimal", "infeasible" (no forces hold the load within the
    cones and limits: a valid negative answer) or "failed" (the solvers gave
    up on a feasible problem). ``solver``/``solver_status`` are those of the
    last solve, the one that answered; ``attempts`` lists every solve as
    (margin, solver, status), so a fallback shows. ``residual`` is |G f + w|
    (N, N·m); ``solve_time`` is the wall time spent in the solvers, set-up included.
    """

    status: str
    reason: str | None
    solver: str
    solver_status: str
    fingers: tuple[FingerForce, ...]
    residual: float | None
    margin_target: float
    margin_used: float | None
    solve_time: float
    problem: ForceProblem
    attempts: tuple[tuple[float, str, str], ...] = ()

    @property
    def ok(self) -> bool:
        """True when forces were found."""
        return self.status == "optimal"

    @property
    def exit_code(self) -> int:
        """0 forces found, 1 none exist (infeasible), 3 the solvers failed (an internal failure)."""
        return {"optimal": 0, "infeasible": 1}.get(self.status, 3)

    @property
    def forces(self) -> np.ndarray:
        """The (k, 3) forces in the object frame (empty when there are none)."""
        return np.array([finger.force for finger in self.fingers]).reshape(-1, 3)

    def as_dict(self) -> dict:
        """The JSON document of issue 6 (without "schema", which print_json adds).

        An infinite ``f_max`` (no limit on that finger's normal force) is null.
        """
        problem = self.problem
        return {
            "status": self.status,
            "reason": self.reason,
            "solver": self.solver,
            "solver_status": self.solver_status,
            "attempts": [
                {"margin": margin, "solver": solver, "status": status}
                for margin, solver, status in self.attempts
            ],
            "solve_time": self.solve_time,
            "mass": problem.mass,
            "gravity": problem.gravity,
            "external_wrench": problem.external_wrench,
            "mu": problem.mu,
            "cone_sides": problem.cone_sides,
            "margin_target": self.margin_target,
            "margin_used": self.margin_used,
            "f_min": problem.f_min,
            "f_max": [float(v) if np.isfinite(v) else None for v in problem.f_max],
            "fingers": [finger.as_dict() for finger in self.fingers],
            "residual": self.residual,
        }
