"""The squeeze chosen with the expected loads in view (issue 19).

The least squeeze (:mod:`executor.forces.solve`) balances the weight alone with its
friction margin; a push then has only the margins to draw on, since the executor's
controller keeps the planned normal forces (docs/execution.md). Pushing down with half
the weight dropped the box, the cube and the L. Here the planned forces f are the least
ones such that each expected load d_j is balanced too by forces f^j with the *same*
normal forces and tangential forces anywhere in the pyramid of (1 − ρ/2) μ (half the
planning margin ρ):

    minimise    ½ |f|² + ½ ε Σ_j |f^j|²
    subject to  G f = −w,  G f^j = −(w + d_j),  N f^j = N f
                f in the pyramid of (1 − ρ) μ,  f^j in that of (1 − ρ/2) μ
                f_min <= N f <= f_max

so every d_j is within the squeeze capacity (docs/forces.md) with room: load_squeeze < 1.
Where no such forces exist within f_max, the least squeeze is kept (and the run warns of
the loads it cannot resist, :func:`executor.forces.disturbance_margin.warn_unresisted`).
"""

from __future__ import annotations

import time
import warnings

import numpy as np
import scipy.linalg

from executor.forces.problem import ForceProblem, constraint_matrices
from executor.forces.solution import ForceSolution
from executor.forces.solve import FEASIBILITY_TOLERANCE, OSQP_SETTINGS, positive
from executor.native_output import silenced

DEFAULT_LOAD_FRACTION = 0.5
"""The default expected loads: this fraction of the weight, along ±x, ±y and ±z (world)."""
EPSILON = 1e-6
"""Weight of the loaded forces f^j in the objective (they only need to exist)."""


def default_loads(mass: float, rotation: np.ndarray) -> np.ndarray:
    """(6, 6) wrenches in the object frame: half the weight along ±x, ±y, ±z of the world
    (R_WO ``rotation``), no torque."""
    push = DEFAULT_LOAD_FRACTION * 9.81 * mass
    forces = np.vstack([np.eye(3), -np.eye(3)]) * push @ rotation  # rows: Rᵀ e
    return np.hstack([forces, np.zeros((6, 3))])


def squeeze_for_loads(
    problem: ForceProblem, loads: np.ndarray, margin: float
) -> ForceSolution | None:
    """The least forces of ``problem`` (friction margin ``margin``) whose normal forces also
    balance each of ``loads`` ((J, 6) wrenches [F; τ], object frame, on top of the load);
    None when there are none (or the solver gives none)."""
    import qpsolvers

    loads = np.asarray(loads, dtype=float).reshape(-1, 6)
    if not len(loads):
        return None
    nominal = constraint_matrices(problem, margin)
    loaded = constraint_matrices(problem, 0.5 * margin)
    n, count = 3 * problem.count, len(loads)
    grasp, normal = nominal.grasp, nominal.normal
    blocks = [np.hstack([grasp, np.zeros((6, n * count))])]
    targets = [-problem.load()]
    for j, load in enumerate(loads):
        row = np.zeros((6, n * (count + 1)))
        row[:, n * (j + 1) : n * (j + 2)] = grasp
        blocks.append(row)
        targets.append(-(problem.load() + load))
        same = np.zeros((problem.count, n * (count + 1)))
        same[:, :n], same[:, n * (j + 1) : n * (j + 2)] = -normal, normal
        blocks.append(same)
        targets.append(np.zeros(problem.count))
    a, b = np.vstack(blocks), np.concatenate(targets)
    pyramids = scipy.linalg.block_diag(nominal.pyramid, *[loaded.pyramid] * count)
    limits = np.hstack([normal, np.zeros((problem.count, n * count))])
    finite = np.isfinite(problem.f_max)
    g = np.vstack([pyramids, -limits, limits[finite]])
    h = np.concatenate([np.zeros(len(pyramids)), -problem.f_min, problem.f_max[finite]])
    p = np.diag(np.concatenate([np.ones(n), np.full(n * count, EPSILON)]))
    started = time.perf_counter()
    with warnings.catch_warnings(), silenced():
        warnings.simplefilter("ignore")
        x = qpsolvers.solve_qp(
            p, np.zeros(len(p)), g, h, a, b, solver="osqp", **OSQP_SETTINGS, raise_error=False
        )
    elapsed = time.perf_counter() - started
    if x is None:
        return None
    scale = max(1.0, float(np.abs(b).max()))
    if np.abs(a @ x - b).max() > 1e-6 * scale or (g @ x - h).max() > FEASIBILITY_TOLERANCE:
        return None
    return positive(problem, nominal, x[:n], ((margin, "osqp", "solved for the loads"),), elapsed)
