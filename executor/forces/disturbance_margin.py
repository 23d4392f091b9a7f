"""How large a scenario's disturbances are against what the planned grasp can resist.

For a disturbance wrench w_d = [F; τ] (world frame, at the centre of mass),
two capacities from the force LP of :mod:`executor.forces.capacity` (the true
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

A finger whose QP normal force is solver dust (below
:data:`executor.forces.solution.SOLVER_DUST`, with ``f_min`` 0) does not press: held at
its force it can push nothing, so the squeeze problem leaves it out (its
normal force may be a rounding −2e-17 N, which no limit accepts).

``load_squeeze`` = 1 / s_squeeze is the fraction of the squeeze capacity the
disturbance uses (< 1: the planned forces hold it by their margins alone);
``load_limit`` likewise. None (JSON null) when the capacity is 0: no multiple
of the disturbance is resisted, however small.

A disturbance with ``load_squeeze`` null or >= 1 is more than the planned
squeeze resists by friction alone: the run warns of it
(:func:`warn_unresisted`, :class:`DisturbanceWarning`) before the simulation,
which may then report the object dropped. It may also hold: the squeeze capacity
is a lower bound, since the normal forces do change in the simulation as the
contacts and the PD's stiffness let them (docs/scenarios.md).
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from executor.forces.capacity import resistible_magnitude
from executor.forces.problem import ForceProblem, constraint_matrices
from executor.forces.solution import SOLVER_DUST
from fcgrasp.errors import FcgraspWarning


class DisturbanceWarning(FcgraspWarning):
    """A disturbance beyond what the planned squeeze resists by friction alone."""


def _load(problem: ForceProblem | None, direction: np.ndarray) -> float | None:
    if not np.any(direction):
        return 0.0
    if problem is None:  # no finger presses: nothing resists any multiple of the disturbance
        return None
    s = resistible_magnitude(problem, constraint_matrices(problem, 0.0), direction)
    return 0.0 if math.isinf(s) else (None if s <= 1e-9 else 1.0 / s)


def disturbance_loads(
    problem: ForceProblem, normal_forces: np.ndarray, rotation: np.ndarray, disturbances
) -> list[dict]:
    """Per disturbance: its wrench and the fractions of the squeeze and limit capacities it uses.

    ``problem`` is the scenario's force problem (object frame), ``normal_forces``
    the QP's f_n,i, ``rotation`` R_WO (disturbances are in the world frame).
    """
    squeeze = squeeze_problem(problem, np.asarray(normal_forces, dtype=float))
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


def squeeze_problem(problem: ForceProblem, normal_forces: np.ndarray) -> ForceProblem | None:
    """``problem`` with each pressing finger's normal force held at its QP value.

    Fingers that do not press (f_n < SOLVER_DUST) are left out; None when none presses.
    """
    pressing = np.flatnonzero(normal_forces >= SOLVER_DUST)
    if not pressing.size:
        return None
    held = normal_forces[pressing]
    return problem.replace(
        points=problem.points[pressing],
        normals=problem.normals[pressing],
        fingers=tuple(problem.fingers[i] for i in pressing),
        f_min=held,
        f_max=held,
    )


def warn_unresisted(loads: list[dict], scenario: str) -> None:
    """A :class:`DisturbanceWarning` for each of :func:`disturbance_loads` that the planned
    squeeze cannot resist (``load_squeeze`` null or >= 1), naming its scenario key and by how
    much; the limit capacity says whether fingers pressing harder, within f_max, could."""
    for k, load in enumerate(loads):
        squeeze, limit = load["load_squeeze"], load["load_limit"]
        if squeeze is not None and squeeze < 1:
            continue
        if squeeze is None:
            beyond = "is beyond the planned squeeze, which resists none of it by friction alone"
        else:
            beyond = f"is {squeeze:.3g} times what the planned squeeze resists by friction alone"
        could = "would" if limit is not None and limit < 1 else "would not"
        warnings.warn(
            f"scenario {scenario!r}: execution.disturbances[{k}] (force {_vector(load['force'])} "
            f"N, torque {_vector(load['torque'])} N m) {beyond} (load_squeeze {_shown(squeeze)}; "
            f"fingers pressing up to f_max {could} resist it: load_limit {_shown(limit)}), and "
            "the controller keeps the planned forces: the object may move in the hand",
            DisturbanceWarning,
            stacklevel=2,
        )


class MarginWarning(FcgraspWarning):
    """Forces that keep less friction margin than asked: the grasp holds only if friction
    is as large as modelled, and any disturbance or error in the forces makes it slip."""


def warn_no_margin(solution, scenario: str) -> None:
    """A :class:`MarginWarning` when the force QP met its friction margin only at 0
    (``margin_used`` below ``margin_target``, docs/forces.md): before the simulation,
    which may then drop the object."""
    used, target = solution.margin_used, solution.margin_target
    if used is None or used >= target:
        return
    warnings.warn(
        f"scenario {scenario!r}: no fingertip forces within f_max keep the friction margin "
        f"{target:g} of mu = {solution.problem.mu:g}; the planned forces keep {used:g}, on "
        "the edge of slipping: the object may slip in the hand",
        MarginWarning,
        stacklevel=2,
    )


def _shown(value: float | None) -> str:
    """A load as result.json writes it: null for None (a capacity of 0), else 3 digits."""
    return "null" if value is None else f"{value:.3g}"


def _vector(values) -> str:
    return "[" + ", ".join(f"{v:g}" for v in values) + "]"
