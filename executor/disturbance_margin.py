"""How large a scenario's disturbances are against what the planned grasp can resist.

For a disturbance wrench w_d = [F; τ] (world frame, at the centre of mass),
two capacities from the force LP of :mod:`executor.capacity` (the true
friction pyramid, no planning margin), each the largest multiple s of w_d
that some fingertip forces balance on top of the weight:

- **squeeze** capacity: the normal forces held at the QP's values
  (f_min = f_max = the planned f_n,i), only the tangential forces free. This
  is what the QP's friction margins (μ f_n − |f_t| in forces.json) resist
  without any finger pressing harder, the situation of the executor's
  controller: it commands fixed joint torques τ = Jᵀf (+ gravity, + a PD
  term), so the fingertip forces change only as much as the PD's stiffness
  and the contact geometry let them.
- **limit** capacity: the normal forces free in [f_min, f_max] (the
  scenario's limits): what any fingertip forces within the limits resist, an
  upper bound for every controller.

``load_squeeze`` = 1 / s_squeeze is the fraction of the squeeze capacity the
disturbance uses (< 1: the planned forces hold it by their margins alone);
``load_limit`` likewise. None (JSON null) when the capacity is 0: no multiple
of the disturbance is resisted, however small.
"""

from __future__ import annotations

import math

import numpy as np

from executor.capacity import resistible_magnitude
from executor.force_problem import ForceProblem, constraint_matrices


def _load(problem: ForceProblem, direction: np.ndarray) -> float | None:
    if not np.any(direction):
        return 0.0
    s = resistible_magnitude(problem, constraint_matrices(problem, 0.0), direction)
    return 0.0 if math.isinf(s) else (None if s <= 1e-9 else 1.0 / s)


def disturbance_loads(
    problem: ForceProblem, normal_forces: np.ndarray, rotation: np.ndarray, disturbances
) -> list[dict]:
    """Per disturbance: its wrench and the fractions of the squeeze and limit capacities it uses.

    ``problem`` is the scenario's force problem (object frame), ``normal_forces``
    the QP's f_n,i, ``rotation`` R_WO (disturbances are in the world frame).
    """
    squeeze = problem.replace(f_min=normal_forces, f_max=normal_forces)
    out = []
    for d in disturbances:
        force, torque = rotation.T @ np.asarray(d.force), rotation.T @ np.asarray(d.torque)
        wrench = np.concatenate([force, torque])
        out.append(
            {
                "force": list(d.force),
                "torque": list(d.torque),
                "start": d.start,
                "duration": d.duration,
                "load_squeeze": _load(squeeze, wrench),
                "load_limit": _load(problem, wrench),
            }
        )
    return out
