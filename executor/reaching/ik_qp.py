"""One persistent OSQP workspace for the IK steps of one solve.

pink builds each step's QP (``pink.build_ik``: H, c, G, h from the tasks and
limits); ``pink.solve_ik`` would then hand it to ``qpsolvers.solve_problem``,
which converts it to sparse matrices and sets OSQP up from scratch. Measured on
this problem (15 variables, ~80 rows), that setup is about 3 of the 4 ms a step
takes, so a 5-start IK would run for a second. The IK's terms keep a fixed
shape (inactive rows are zero rows with a large bound), so one OSQP workspace
is set up per solve and then only updated (``OSQP.update``), which also warm
starts it from the previous step. The QP and the solver are the same as
qpsolvers' "osqp" backend; only the re-setup is saved.

Most steps have no active inequality, so each step first tries the
unconstrained minimiser x = -P^-1 c (one 15x15 solve): when it satisfies
G x <= h it is the QP's solution (the problem is convex) and OSQP is skipped.
"""

from __future__ import annotations

import numpy as np
import osqp
import scipy.sparse as sp

from fcgrasp.errors import FcgraspError

SETTINGS = {
    "verbose": False,
    "eps_abs": 1e-8,
    "eps_rel": 1e-8,
    "polishing": False,
    "max_iter": 20000,
    "warm_starting": True,
}


FEASIBILITY_TOLERANCE = 1e-12


class StepQPError(FcgraspError):
    """OSQP did not solve an IK step (primal infeasible or out of iterations)."""


class StepQP:
    """min 1/2 x^T P x + c^T x s.t. G x <= h, for a fixed dense shape, solved repeatedly."""

    def __init__(self, n: int, m: int) -> None:
        self.n, self.m = n, m
        rows, cols = np.triu_indices(n)
        order = np.lexsort((rows, cols))  # CSC: column-major, rows ascending
        self._p_rows, self._p_cols = rows[order], cols[order]
        self._solver: osqp.OSQP | None = None
        self._lower = np.full(m, -np.inf)
        self.shortcuts = 0
        self.osqp_calls = 0

    def _pattern(self, P: np.ndarray, G: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        p_data = P[self._p_rows, self._p_cols]
        a_data = G.T.reshape(-1)  # dense CSC data: column by column
        return p_data, a_data

    def solve(self, P: np.ndarray, c: np.ndarray, G: np.ndarray, h: np.ndarray) -> np.ndarray:
        """The minimiser; raises :class:`StepQPError` if OSQP does not solve the problem."""
        P = np.asarray(P, dtype=float)
        G = np.asarray(G, dtype=float)
        if G.shape != (self.m, self.n):
            raise ValueError(f"expected G of shape {(self.m, self.n)}, got {G.shape}")
        try:
            free = -np.linalg.solve(P, c)
        except np.linalg.LinAlgError:
            free = None
        if free is not None and np.all(G @ free <= h + FEASIBILITY_TOLERANCE):
            self.shortcuts += 1
            return free
        self.osqp_calls += 1
        p_data, a_data = self._pattern(P, G)
        if self._solver is None:
            p_matrix = sp.csc_matrix((p_data, (self._p_rows, self._p_cols)), shape=(self.n,) * 2)
            a_matrix = sp.csc_matrix(np.ones((self.m, self.n)))
            a_matrix.data[:] = a_data
            self._solver = osqp.OSQP()
            self._solver.setup(p_matrix, c, a_matrix, self._lower, h, **SETTINGS)
        else:
            self._solver.update(q=c, u=h, Px=p_data, Ax=a_data)
        result = self._solver.solve(raise_error=False)
        status = str(result.info.status)
        if not status.startswith("solved") or result.x is None:
            raise StepQPError(f"OSQP: {status}")
        return np.asarray(result.x, dtype=float)
