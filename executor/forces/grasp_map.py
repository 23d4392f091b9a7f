"""The linear algebra of point contacts: contact frames, grasp map, friction pyramids, load.

Hard-finger point contacts: finger i touches the object at p_i with the unit
inward normal n_i and pushes on it with a force f_i (newtons, object frame).
The forces are stacked as f = [f_1; f_2; ...] (3k values). All wrenches are
[force; torque] about the object's centre of mass c, in N and N·m.

This module is the force QP's own copy of the grasp model (grasp map, pyramid
faces, margins), with one exception: the contact frames are
:func:`fcgrasp.closure.contact_frames`, the closure test's, so that the
pyramid's edges are the closure test's cone edges for every m and both turn
with the grasp (a test compares them).
"""

from __future__ import annotations

import numpy as np

from fcgrasp.closure import contact_frames as contact_frames

STANDARD_GRAVITY = (0.0, 0.0, -9.81)
"""m/s², along −z of the object frame (DESIGN.md: a mesh stands as given)."""


def grasp_map(points: np.ndarray, center: np.ndarray) -> np.ndarray:
    """The (6, 3k) grasp map G: G f is the wrench of the contact forces about ``center``.

    Column block i is [I; [p_i − c]×], so G f = [Σ f_i; Σ (p_i − c) × f_i].
    """
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    arms = points - np.asarray(center, dtype=float)
    blocks = []
    for r in arms:
        cross = np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])
        blocks.append(np.vstack([np.eye(3), cross]))
    return np.hstack(blocks)


def pyramid_faces(mu: float, sides: int) -> np.ndarray:
    """The (sides, 3) rows a_j with a_j · (f_t1, f_t2, f_n) <= 0 for the inscribed pyramid.

    The pyramid's edges lie on the cone |f_t| = μ f_n at the angles 2πj/m
    (the edges fcgrasp.closure uses), so its faces lie inside the cone: face j
    has the in-plane outward direction φ_j = (2j + 1)π/m and the constraint
    cos φ_j f_t1 + sin φ_j f_t2 <= μ cos(π/m) f_n. A force in the pyramid
    is in the true cone; the pyramid loses at most a factor cos(π/m) of μ.
    """
    phi = (2.0 * np.arange(sides) + 1.0) * np.pi / sides
    apothem = mu * np.cos(np.pi / sides)
    return np.column_stack([np.cos(phi), np.sin(phi), np.full(sides, -apothem)])


def pyramid_rows(frames: np.ndarray, mu: float, sides: int) -> np.ndarray:
    """The (k·sides, 3k) matrix C with C f <= 0 iff every f_i is in its inscribed pyramid."""
    faces = pyramid_faces(mu, sides)
    k = len(frames)
    rows = np.zeros((k * sides, 3 * k))
    for i, frame in enumerate(frames):
        # a · (R^T f) = (R a) · f: the face rows expressed in the object frame.
        rows[i * sides : (i + 1) * sides, 3 * i : 3 * i + 3] = faces @ frame.T
    return rows


def normal_rows(frames: np.ndarray) -> np.ndarray:
    """The (k, 3k) matrix whose row i picks the normal component n_i · f_i."""
    k = len(frames)
    rows = np.zeros((k, 3 * k))
    for i, frame in enumerate(frames):
        rows[i, 3 * i : 3 * i + 3] = frame[:, 2]
    return rows


def load_wrench(mass: float, gravity: np.ndarray, external_wrench: np.ndarray) -> np.ndarray:
    """The (6,) wrench on the object other than the fingers': weight plus external wrench.

    The weight m g acts at the centre of mass, so it adds no torque about it;
    the external wrench is given about the centre of mass. Equilibrium of the
    held object is G f + w = 0.
    """
    weight = float(mass) * np.asarray(gravity, dtype=float)
    return np.concatenate([weight, np.zeros(3)]) + np.asarray(external_wrench, dtype=float)


def friction_margins(
    forces: np.ndarray, frames: np.ndarray, mu: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per contact: normal part f_n, tangential magnitude |f_t| and margin μ f_n − |f_t|.

    The margin is measured against the true (round) Coulomb cone, in newtons;
    a force is inside its cone iff the margin is >= 0.
    """
    forces = np.asarray(forces, dtype=float).reshape(-1, 3)
    local = np.einsum("kji,kj->ki", frames, forces)
    f_normal = local[:, 2]
    f_tangential = np.linalg.norm(local[:, :2], axis=1)
    return f_normal, f_tangential, mu * f_normal - f_tangential
