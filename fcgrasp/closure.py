"""Independent force-closure test: grasp wrench space and the Ferrari–Canny ε.

Hard-finger point contacts with Coulomb friction. Each friction cone is
linearised into m edges ``f = n + μ (cos θ t1 + sin θ t2)`` (normal component
1), each edge gives the wrench ``[f; (p - c) × f / ρ]`` about the centre of
mass c, with ρ the largest distance from c to a vertex so that forces and
torques share a unit (as GraspIt! does). The grasp wrench space is the convex
hull of all edge wrenches (Qhull through scipy): the L1 space of Ferrari and
Canny (1992), bounded by a unit sum of normal forces. The grasp is
force-closure iff the origin lies strictly inside it, and ε is the distance
from the origin to the nearest facet. A degenerate hull (the wrenches span
less than six dimensions) is not force-closure.

This module deliberately shares no code with the planner's heuristic: it is
the check the heuristic's grasps must pass.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from fcgrasp.errors import InputError
from fcgrasp.limits import check_cone_edges, check_mu, normal_lengths, real_number

DEFAULT_CONE_EDGES = 8
INTERIOR_TOLERANCE = 1e-9
"""The origin must be at least this far inside every facet (in wrench units)."""
HULL_CHECK = 1e-10
"""How far outside a facet a wrench may lie (relative) for the unmerged hull to be kept."""


@dataclass(frozen=True)
class ClosureResult:
    """The verdict of :func:`check_force_closure`."""

    force_closure: bool
    epsilon: float
    cone_edges: int
    torque_scale: float
    tolerance: float = INTERIOR_TOLERANCE

    def as_dict(self) -> dict:
        """The JSON fields: ε, the flag and the test's parameters."""
        return {
            "epsilon": self.epsilon,
            "force_closure": self.force_closure,
            "closure": {
                "cone_edges": self.cone_edges,
                "torque_scale": self.torque_scale,
                "tolerance": self.tolerance,
            },
        }


def contact_wrenches(
    points: np.ndarray,
    normals: np.ndarray,
    mu: float,
    center_of_mass: np.ndarray,
    torque_scale: float,
    cone_edges: int = DEFAULT_CONE_EDGES,
) -> np.ndarray:
    """The (k·m, 6) primitive wrenches of k contacts with inward normals."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    normals = np.asarray(normals, dtype=float).reshape(-1, 3)
    normals = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    seeds = np.eye(3)[np.argmin(np.abs(normals), axis=1)]
    t1 = np.cross(normals, seeds)
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    t2 = np.cross(normals, t1)
    angles = 2.0 * np.pi * np.arange(cone_edges) / cone_edges
    forces = (
        normals[:, None, :]
        + mu * np.cos(angles)[None, :, None] * t1[:, None, :]
        + mu * np.sin(angles)[None, :, None] * t2[:, None, :]
    )
    arms = np.broadcast_to((points - center_of_mass)[:, None, :], forces.shape)
    torques = np.cross(arms, forces) / torque_scale
    return np.concatenate([forces, torques], axis=2).reshape(-1, 6)


def check_force_closure(
    points: np.ndarray,
    normals: np.ndarray,
    mu: float,
    center_of_mass: np.ndarray,
    torque_scale: float,
    cone_edges: int = DEFAULT_CONE_EDGES,
) -> ClosureResult:
    """Decide force closure of point contacts and compute ε (L1 grasp wrench space)."""
    points, normals, center_of_mass = (
        _array(value, what)
        for value, what in ((points, "contact points"), (normals, "contact normals"),
                            (center_of_mass, "the centre of mass"))
    )  # fmt: skip
    mu = check_mu(mu, zero_ok=True)
    torque_scale = real_number(torque_scale, "the torque scale")
    _validate(points, normals, center_of_mass, torque_scale, cone_edges)
    wrenches = contact_wrenches(points, normals, mu, center_of_mass, torque_scale, cone_edges)
    verdict = {"cone_edges": cone_edges, "torque_scale": float(torque_scale)}
    if mu == 0 or np.linalg.matrix_rank(wrenches, tol=1e-10) < 6:
        return ClosureResult(force_closure=False, epsilon=0.0, **verdict)
    try:
        equations = hull_equations(wrenches)
    except QhullError:
        return ClosureResult(force_closure=False, epsilon=0.0, **verdict)
    # Facet equations are [unit normal, offset] with normal·x + offset <= 0 inside.
    distances = -equations[:, -1]
    epsilon = float(distances.min())
    closed = epsilon > INTERIOR_TOLERANCE
    return ClosureResult(force_closure=closed, epsilon=max(epsilon, 0.0), **verdict)


def hull_equations(points: np.ndarray) -> np.ndarray:
    """The facet equations of the convex hull, fast when Qhull's output can be trusted.

    Qhull's default in 6-D merges facets to handle precision problems ('Qx'),
    which takes about 4 ms on 24 wrenches; without pre-merging ('Q0') it
    takes about 1 ms but may leave precision errors. The fast hull is kept
    when every point lies inside every facet (within ``HULL_CHECK``): a closed
    triangulated surface (Qhull's output always is) that is locally convex is
    the convex hull, so its nearest facet gives ε. Otherwise, or when Qhull
    fails, the default (merged) hull decides.
    """
    try:
        equations = ConvexHull(points, qhull_options="Q0").equations
        scale = float(np.abs(points).max())
        if (points @ equations[:, :-1].T + equations[:, -1]).max() <= HULL_CHECK * scale:
            return equations
    except QhullError:
        pass
    return ConvexHull(points).equations


def _array(value, what: str) -> np.ndarray:
    """``value`` as a float array, or :class:`InputError` (strings, ragged lists, None)."""
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{what} must be numbers, got {value!r}") from None


def _validate(points, normals, center_of_mass, torque_scale, cone_edges) -> None:
    """Raise :class:`InputError` for inputs the test cannot take."""
    if points.ndim != 2 or points.shape[1] != 3 or len(points) == 0:
        raise InputError("contact points must be a non-empty list of [x, y, z]")
    if normals.shape != points.shape:
        raise InputError("each contact needs one normal [nx, ny, nz]")
    if center_of_mass.shape != (3,):
        raise InputError("the centre of mass must be [x, y, z]")
    values = np.concatenate([points.ravel(), normals.ravel(), center_of_mass])
    if not np.isfinite(values).all():
        raise InputError("contact points, normals and centre of mass must be finite")
    normal_lengths(normals)
    if not (np.isfinite(torque_scale) and torque_scale > 0):
        raise InputError(f"the torque scale must be positive, got {torque_scale}")
    check_cone_edges(cone_edges)
