"""The data of a fingertip-force problem, validated once, and its constraint matrices.

A :class:`ForceProblem` is what the force QP (:mod:`executor.forces.solve`) and the
force-distribution analysis (:mod:`executor.forces.capacity`) both take: contacts,
friction, the object's mass and centre of mass, gravity, an external wrench
and the fingers' normal-force limits. SI units, object frame, inward normals.
"""

from __future__ import annotations

import dataclasses
import numbers
from dataclasses import dataclass, field

import numpy as np

from executor.forces.grasp_map import (
    STANDARD_GRAVITY,
    contact_frames,
    grasp_map,
    load_wrench,
    normal_rows,
    pyramid_rows,
)
from fcgrasp.errors import InputError
from fcgrasp.limits import check_cone_edges, check_mu, normal_lengths, real_number

DEFAULT_CONE_SIDES = 8
DEFAULT_MARGIN = 0.2
"""Fraction of μ kept in reserve: forces are planned in the cone of (1 − margin) μ."""
DEFAULT_F_MIN = 0.5
"""N: every finger keeps pressing at least this much, so no contact opens."""
DEFAULT_F_MAX = 20.0
"""N: a fingertip's largest normal force (the CLI's --f-max)."""
MAX_LOAD = 1e6
"""N (and N·m): the largest load component. Solutions are checked to an absolute 1e-6 N
(executor.forces.solve.FEASIBILITY_TOLERANCE), which double precision cannot resolve much beyond
this; at 1e10 N OSQP failed, at 1e20 N the LPs called the load unbalanceable, at 1e300 N
OSQP raised."""
MARGIN_FLOOR = 1e-6
"""With margin 0 the pyramid still shrinks by this fraction, so solver tolerances
cannot push a force out of the true cone."""


@dataclass(frozen=True, eq=False)
class ForceProblem:
    """Contacts, friction, load and limits of one fingertip-force problem.

    ``points`` and ``normals`` are (k, 3), one row per finger in the order of
    ``fingers``; ``f_min``/``f_max`` are per finger (a scalar is broadcast).
    ``external_wrench`` is [F; τ] about the centre of mass, on top of the weight.
    """

    points: np.ndarray
    normals: np.ndarray
    mu: float
    center_of_mass: np.ndarray
    mass: float
    gravity: np.ndarray = field(default_factory=lambda: np.array(STANDARD_GRAVITY))
    external_wrench: np.ndarray = field(default_factory=lambda: np.zeros(6))
    f_min: np.ndarray | float = DEFAULT_F_MIN
    f_max: np.ndarray | float = DEFAULT_F_MAX
    cone_sides: int = DEFAULT_CONE_SIDES
    margin: float = DEFAULT_MARGIN
    fingers: tuple[int, ...] = (1, 2, 3)

    def __post_init__(self) -> None:
        points = finite_array(self.points, "contact points").reshape(-1, 3)
        k = len(points)
        if k == 0:
            raise InputError("a force problem needs at least one contact")
        values = {"points": points, "normals": finite_array(self.normals, "contact normals")}
        if values["normals"].shape != (k, 3):
            raise InputError("each contact needs one normal [nx, ny, nz]")
        normal_lengths(values["normals"])
        values["normals"] = values["normals"] / np.linalg.norm(
            values["normals"], axis=1, keepdims=True
        )
        values.update(_settings(self, k))
        for name, value in values.items():
            if isinstance(value, np.ndarray):
                value.setflags(write=False)
            object.__setattr__(self, name, value)

    @property
    def count(self) -> int:
        """The number of contacts k."""
        return len(self.points)

    def load(self) -> np.ndarray:
        """The (6,) wrench w the fingers must balance (G f + w = 0)."""
        return load_wrench(self.mass, self.gravity, self.external_wrench)

    def replace(self, **changes) -> ForceProblem:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def same_structure(self, other: ForceProblem) -> bool:
        """True when only the load and force limits differ (the QP matrices are equal)."""
        return (
            self.mu == other.mu
            and self.cone_sides == other.cone_sides
            and self.margin == other.margin
            and np.array_equal(self.points, other.points)
            and np.array_equal(self.normals, other.normals)
            and np.array_equal(self.center_of_mass, other.center_of_mass)
        )


@dataclass(frozen=True, eq=False)
class ConstraintMatrices:
    """The linear model of a problem: frames, grasp map, pyramid rows and normal rows.

    ``pyramid`` is built for the friction coefficient ``mu_planned``; C f <= 0.
    """

    frames: np.ndarray
    grasp: np.ndarray
    pyramid: np.ndarray
    normal: np.ndarray
    mu_planned: float


def constraint_matrices(problem: ForceProblem, margin: float | None = None) -> ConstraintMatrices:
    """The matrices of ``problem`` with the pyramid of (1 − margin) μ (default: its margin)."""
    margin = problem.margin if margin is None else margin
    mu_planned = problem.mu * (1.0 - max(margin, MARGIN_FLOOR))
    frames = contact_frames(problem.points, problem.normals, problem.center_of_mass)
    return ConstraintMatrices(
        frames=frames,
        grasp=grasp_map(problem.points, problem.center_of_mass),
        pyramid=pyramid_rows(frames, mu_planned, problem.cone_sides),
        normal=normal_rows(frames),
        mu_planned=mu_planned,
    )


def finite_array(value, what: str, finite: bool = True) -> np.ndarray:
    """``value`` as a float array, or InputError naming ``what`` (NaN always, inf if finite)."""
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{what} must be numbers, got {value!r}") from None
    if np.isnan(array).any() or (finite and not np.isfinite(array).all()):
        raise InputError(f"{what} must be finite numbers")
    return array


def check_settings(count: int = 3, **settings) -> None:
    """Raise :class:`InputError` for settings a problem of ``count`` contacts would refuse.

    ``settings`` are :class:`ForceProblem` fields other than the contacts (mu, mass,
    center_of_mass, ...): bad input is told even when there are no contacts to solve for,
    as for a plan without a grasp. No check of a setting looks at the contacts, so the
    problem is built with placeholder ones.
    """
    ForceProblem(np.zeros((count, 3)), np.tile([0.0, 0.0, 1.0], (count, 1)), **settings)


def _settings(source, k: int) -> dict:
    """The validated non-contact fields of ``source`` (a problem) for k contacts."""
    values = {
        "center_of_mass": finite_array(source.center_of_mass, "the centre of mass"),
        "gravity": finite_array(source.gravity, "gravity"),
        "external_wrench": finite_array(source.external_wrench, "the external wrench"),
        "mu": real_number(source.mu, "mu"),
        "mass": real_number(source.mass, "the mass"),
        "margin": real_number(source.margin, "the friction margin"),
    }
    for name, shape in (("center_of_mass", (3,)), ("gravity", (3,)), ("external_wrench", (6,))):
        if values[name].shape != shape:
            raise InputError(f"{name.replace('_', ' ')} must have {shape[0]} values")
    fingers = tuple(source.fingers)
    if not all(isinstance(f, numbers.Integral) and not isinstance(f, bool) for f in fingers):
        raise InputError(f"finger numbers must be integers, got {fingers!r}")
    if len(fingers) != k:
        raise InputError(f"{k} contacts but {len(fingers)} finger numbers")
    values["fingers"] = tuple(int(f) for f in fingers)
    check_mu(values["mu"])
    if not (np.isfinite(values["mass"]) and values["mass"] >= 0):
        raise InputError(f"the mass must be a non-negative number of kg, got {values['mass']}")
    check_cone_edges(source.cone_sides, "the friction pyramid's sides")
    values["cone_sides"] = int(source.cone_sides)
    load = float(
        np.abs(load_wrench(values["mass"], values["gravity"], values["external_wrench"])).max()
    )
    if not load <= MAX_LOAD:
        raise InputError(
            f"the load (weight and external wrench) reaches {load:.10g} N or N*m; "
            f"the force QP takes at most {MAX_LOAD:g}"
        )
    if not (np.isfinite(values["margin"]) and 0.0 <= values["margin"] < 1.0):
        raise InputError(f"the friction margin must be in [0, 1), got {values['margin']}")
    values.update(_limits(source.f_min, source.f_max, values["fingers"]))
    return values


def _limits(f_min, f_max, fingers: tuple[int, ...]) -> dict:
    """f_min and f_max per finger, or :class:`InputError`."""
    k = len(fingers)
    if np.size(f_min) not in (1, k) or np.size(f_max) not in (1, k):
        raise InputError(f"f_min and f_max must be one number or one per finger ({k})")
    f_min = np.broadcast_to(finite_array(f_min, "f_min"), (k,)).copy()
    f_max = np.broadcast_to(finite_array(f_max, "f_max", finite=False), (k,)).copy()
    if (f_min < 0).any():
        raise InputError(f"f_min must be >= 0 N, got {_newtons(f_min)}")
    if (f_max <= 0).any():
        raise InputError(f"f_max must be positive, got {_newtons(f_max)}")
    over = np.flatnonzero(f_min > f_max)
    if over.size and _uniform(f_min) and _uniform(f_max):
        raise InputError(f"f_min {f_min[0]:g} N exceeds f_max {f_max[0]:g} N")
    if over.size:
        pairs = ", ".join(
            f"finger {fingers[i]}: f_min {f_min[i]:g} N > f_max {f_max[i]:g} N" for i in over
        )
        raise InputError(f"f_min exceeds f_max ({pairs})")
    return {"f_min": f_min, "f_max": f_max}


def _uniform(values: np.ndarray) -> bool:
    """All equal (np.ptp is NaN for [inf, inf] and [-inf, -inf])."""
    return bool(np.all(values == values[0]))


def _newtons(values: np.ndarray) -> str:
    """Per-finger forces as one number when all are equal ("20 N"), else a list."""
    if _uniform(values):
        return f"{values[0]:g} N"
    return "[" + ", ".join(f"{v:g}" for v in values) + "] N"
