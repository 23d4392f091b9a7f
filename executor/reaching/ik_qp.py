"""The QP of one IK step, solved exactly by daqp (a dual active-set method).

pink builds each step's QP (``pink.build_ik``: H, c, G, h from the tasks and
limits; 15 variables, ~80 rows, inactive rows are zero rows with a large bound).
Most steps have no active inequality, so each step first tries the
unconstrained minimiser x = -P^-1 c (one 15x15 solve): when it satisfies
G x <= h it is the QP's solution (the problem is convex) and no solver is called.

The others go to daqp (qpsolvers' "daqp" backend's solver, called directly),
which ends at the exact active set of this small dense problem. It replaced OSQP
(ADMM at 1e-8 tolerances, one warm-started workspace a solve), whose clearance-
constrained steps often ran to its 20,000-iteration limit: of random_urdfs 708's
354 OSQP calls, 133 ended there unsolved and 28 "solved inaccurate", 40 ms each.
Over 40 random_urdfs objects the reach stage took 3.4 s of CPU an object on average
with OSQP, 0.95 s with daqp, every verdict the same (docs/performance.md).
"""

from __future__ import annotations

import daqp
import numpy as np

from fcgrasp.errors import FcgraspError

FEASIBILITY_TOLERANCE = 1e-12
NO_LOWER_BOUND = -1e30
"""daqp's "no bound" (as qpsolvers passes it): every row is G x <= h only."""


class StepQPError(FcgraspError):
    """daqp did not solve an IK step (infeasible, or out of iterations)."""


class StepQP:
    """min 1/2 x^T P x + c^T x s.t. G x <= h, for a fixed dense shape, solved repeatedly."""

    def __init__(self, n: int, m: int) -> None:
        self.n, self.m = n, m
        self._lower = np.full(m, NO_LOWER_BOUND)
        self._sense = np.zeros(m, dtype=np.intc)  # 0: an inequality row
        self.shortcuts = 0
        self.solver_calls = 0

    def solve(self, P: np.ndarray, c: np.ndarray, G: np.ndarray, h: np.ndarray) -> np.ndarray:
        """The minimiser; raises :class:`StepQPError` if daqp does not solve the problem."""
        P = np.ascontiguousarray(P, dtype=float)
        G = np.ascontiguousarray(G, dtype=float)
        c, h = np.asarray(c, dtype=float), np.asarray(h, dtype=float)
        if G.shape != (self.m, self.n):
            raise ValueError(f"expected G of shape {(self.m, self.n)}, got {G.shape}")
        try:
            free = -np.linalg.solve(P, c)
        except np.linalg.LinAlgError:
            free = None
        if free is not None and np.all(G @ free <= h + FEASIBILITY_TOLERANCE):
            self.shortcuts += 1
            return free
        self.solver_calls += 1
        x, _, exitflag, _ = daqp.solve(P, c, G, h, self._lower, self._sense)
        if exitflag <= 0:
            raise StepQPError(f"daqp: exit flag {exitflag}")
        return np.asarray(x, dtype=float)
