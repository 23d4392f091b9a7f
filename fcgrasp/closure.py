"""Independent force-closure test: grasp wrench space and the Ferrari–Canny ε.

Hard-finger point contacts with Coulomb friction. Each friction cone is
linearised into m edges ``f = n + μ (cos θ t1 + sin θ t2)`` (normal component
1) around a tangent t1 taken from the grasp itself (:func:`contact_frames`), so
that ε does not depend on the frame the contacts are written in. Each edge gives
the wrench ``[f; (p - c) × f / ρ]`` about the centre of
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

from fcgrasp.errors import InputError
from fcgrasp.limits import check_cone_edges, check_mu, normal_lengths, real_number

DEFAULT_CONE_EDGES = 8
INTERIOR_TOLERANCE = 1e-9
"""The origin must be at least this far inside every facet (in wrench units)."""
HULL_CHECK = 1e-10
"""How far outside a facet a wrench may lie (relative) for the unmerged hull to be kept."""
FRAME_TOLERANCE = 1e-6
"""A tangent counts when it exceeds this fraction of the grasp's size (:func:`contact_frames`)."""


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


def contact_frames(
    points: np.ndarray, normals: np.ndarray, center_of_mass: np.ndarray
) -> np.ndarray:
    """The (k, 3, 3) contact frames R_i = [t1 | t2 | n] (columns), made of the grasp's geometry.

    n_i is the unit inward normal. t1 is the unit part across n_i of q − p_i for the
    first q of p_{i+1}, p_{i+2}, ... (cyclic order), then the centre of mass c, whose
    part exceeds ``FRAME_TOLERANCE`` × L, L = max_j |p_j − c|; when none does (all of
    them within 1e-6 L of p_i's normal line), t1 = n × e, e the world axis least
    aligned with n (the first of x, y, z on ties). t2 = n × t1. A force (f_t1, f_t2,
    f_n) in the frame is R_i @ it in the object frame.

    Why: a rotation, reflection or translation of the points, normals and c turns
    every t1 with them and a uniform scaling keeps it, so the cone edges move with the
    grasp and ε does not depend on the frame the mesh is written in. The next contact
    comes first as it lies off the normal line in most grasps; an opposite-parallel
    pair has its partner on it, hence the fallbacks. 1e-6 is far above rounding (a
    pair on one line by construction is off it by ~1e-16 of its coordinates, 1e-12
    after a plan file's 12 digits) and small enough that only a degenerate grasp
    reaches the world axis: there ε <= 2e-6 √(1 + μ²) L/ρ (docs/polyhedron.md). The
    frames depend on the contacts' order, not on a cyclic renumbering of them.
    """
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    normals = np.asarray(normals, dtype=float).reshape(-1, 3)
    normals = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    center = np.asarray(center_of_mass, dtype=float).reshape(3)
    k = len(points)
    following = (np.arange(k)[:, None] + np.arange(1, k)[None, :]) % k
    targets = np.concatenate([points[following], np.broadcast_to(center, (k, 1, 3))], axis=1)
    offsets = targets - points[:, None, :]
    along = np.einsum("kcj,kj->kc", offsets, normals)
    across = offsets - along[:, :, None] * normals[:, None, :]
    size = float(np.linalg.norm(points - center, axis=1).max())
    usable = np.linalg.norm(across, axis=2) > FRAME_TOLERANCE * size
    t1 = across[np.arange(k), np.argmax(usable, axis=1)]
    seeds = np.eye(3)[np.argmin(np.abs(normals), axis=1)]
    t1 = np.where(usable.any(axis=1)[:, None], t1, _cross(normals, seeds))
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    t2 = _cross(normals, t1)
    return np.stack([t1, t2, normals], axis=2)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross products along the last axis: np.cross's arithmetic without its set-up cost."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def contact_wrenches(
    points: np.ndarray,
    normals: np.ndarray,
    mu: float,
    center_of_mass: np.ndarray,
    torque_scale: float,
    cone_edges: int = DEFAULT_CONE_EDGES,
) -> np.ndarray:
    """The (k·m, 6) primitive wrenches of k contacts with inward normals.

    Edge j of contact i is ``n + μ (cos θ_j t1 + sin θ_j t2)``, θ_j = 2πj/m, in the
    frame [t1 | t2 | n] of :func:`contact_frames`.
    """
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    frames = contact_frames(points, normals, center_of_mass)
    t1, t2, normals = frames[:, :, 0], frames[:, :, 1], frames[:, :, 2]
    angles = 2.0 * np.pi * np.arange(cone_edges) / cone_edges
    forces = (
        normals[:, None, :]
        + mu * np.cos(angles)[None, :, None] * t1[:, None, :]
        + mu * np.sin(angles)[None, :, None] * t2[:, None, :]
    )
    arms = (points - center_of_mass)[:, None, :]
    torques = _cross(arms, forces) / torque_scale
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
    from scipy.spatial import QhullError  # lazily: scipy.spatial takes a second to import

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
    from scipy.spatial import ConvexHull, QhullError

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
