"""A second method for the closure tests: the LP margin of the origin in a wrench hull."""

import numpy as np
from scipy.optimize import linprog


def closure_margin(wrenches: np.ndarray) -> float:
    """max t s.t. W^T λ = 0, Σλ = 1, λ_i >= t, with λ free.

    t > 0 iff some combination with all weights positive vanishes: with rank 6, iff the
    origin is strictly inside the convex hull. t < 0 says how far from that it is.
    """
    k = len(wrenches)
    cost = np.zeros(k + 1)
    cost[-1] = -1.0
    a_eq = np.zeros((7, k + 1))
    a_eq[:6, :k] = wrenches.T
    a_eq[6, :k] = 1.0
    b_eq = np.zeros(7)
    b_eq[6] = 1.0
    a_ub = np.hstack([-np.eye(k), np.ones((k, 1))])
    result = linprog(
        cost,
        A_ub=a_ub,
        b_ub=np.zeros(k),
        A_eq=a_eq,
        b_eq=b_eq,
        bounds=[(None, None)] * (k + 1),
        method="highs",
    )
    return -result.fun if result.status == 0 else -1.0
