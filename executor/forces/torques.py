"""Joint torques of fingertip forces, τ = Σ_i J_i(q)ᵀ f_i, checked against effort limits.

The core (:func:`joint_torques`) needs only translational Jacobians (3 × nv,
one per finger, of the contact point, in the frame the forces are given in)
and the joints' effort limits, so it works with any model. f_i is the force
fingertip i applies to the object; τ is then the static joint torque that
produces it (the object pushes back with −f_i). The hand's own weight is not
included: gravity compensation is the controller's business.

:func:`contact_jacobians` builds those Jacobians with Pinocchio for contact
points away from a frame's origin (a fingertip sphere touches the object on
its surface, not at its centre); :func:`hand_torques` wires both to the hand
of :mod:`executor.hand.model`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from fcgrasp.errors import InputError


@dataclass(frozen=True, eq=False)
class TorqueCheck:
    """Joint torques (N·m) and how much of each joint's effort limit they use."""

    joint_names: tuple[str, ...]
    torques: np.ndarray
    effort_limits: np.ndarray

    @property
    def utilisation(self) -> np.ndarray:
        """|τ_j| / limit_j per joint (0 for a joint without a finite limit)."""
        limits = self.effort_limits
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.abs(self.torques) / limits
        ratio = np.where(np.isfinite(limits), ratio, 0.0)
        return np.where(np.isnan(ratio), 0.0, ratio)  # 0 N·m against a 0 N·m limit

    @property
    def within_limits(self) -> bool:
        """True when every joint's |τ| is at most its effort limit."""
        return bool(np.all(np.abs(self.torques) <= self.effort_limits + 1e-12))

    @property
    def worst_joint(self) -> str:
        """The joint closest to (or furthest over) its effort limit."""
        return self.joint_names[int(np.argmax(self.utilisation))]

    def as_dict(self) -> dict:
        """JSON fields: per joint τ, limit and utilisation; the verdict."""
        finite = np.isfinite(self.effort_limits)
        return {
            "within_limits": self.within_limits,
            "worst_joint": self.worst_joint,
            "joints": [
                {
                    "joint": name,
                    "torque": float(tau),
                    "effort_limit": float(limit) if ok else None,
                    "utilisation": float(use) if np.isfinite(use) else None,
                }
                for name, tau, limit, ok, use in zip(
                    self.joint_names,
                    self.torques,
                    self.effort_limits,
                    finite,
                    self.utilisation,
                    strict=True,
                )
            ],
        }


def joint_torques(
    jacobians: Sequence[np.ndarray] | np.ndarray,
    forces: np.ndarray,
    effort_limits: Sequence[float] | np.ndarray,
    joint_names: Sequence[str] | None = None,
) -> TorqueCheck:
    """τ = Σ_i J_iᵀ f_i for (k, 3, nv) Jacobians and (k, 3) forces, against (nv,) limits.

    The Jacobians and forces must be in the same frame (usually the world).
    A limit of inf means "no limit"; a negative or NaN limit is bad input.
    """
    jacobians = np.asarray(jacobians, dtype=float)
    forces = np.asarray(forces, dtype=float)
    if jacobians.ndim != 3 or jacobians.shape[1] != 3:
        raise InputError(f"expected (k, 3, nv) fingertip Jacobians, got shape {jacobians.shape}")
    k, _, nv = jacobians.shape
    if forces.shape != (k, 3):
        raise InputError(f"expected ({k}, 3) fingertip forces, got shape {forces.shape}")
    limits = np.asarray(effort_limits, dtype=float).reshape(-1)
    if limits.shape != (nv,) or np.isnan(limits).any() or (limits < 0).any():
        raise InputError(f"expected {nv} non-negative effort limits, got {limits.tolist()}")
    names = tuple(joint_names) if joint_names is not None else tuple(f"q{j}" for j in range(nv))
    if len(names) != nv:
        raise InputError(f"{len(names)} joint names for {nv} joints")
    torques = np.einsum("ikv,ik->v", jacobians, forces)
    return TorqueCheck(names, torques, limits)


def contact_jacobians(model, data, q: np.ndarray, frame_ids: Sequence[int], points: np.ndarray):
    """(k, 3, nv) world-frame Jacobians of world points rigidly attached to frames (Pinocchio).

    For a point p on the body of frame F (origin o_F): v_p = v_F + ω × (p − o_F),
    so J_p = J_lin − [p − o_F]× J_ang with both parts of F's LOCAL_WORLD_ALIGNED
    Jacobian.
    """
    import pinocchio as pin

    points = np.asarray(points, dtype=float).reshape(-1, 3)
    if len(points) != len(frame_ids):
        raise InputError(f"{len(points)} contact points for {len(frame_ids)} frames")
    pin.computeJointJacobians(model, data, np.asarray(q, dtype=float))
    pin.updateFramePlacements(model, data)
    result = []
    for frame_id, point in zip(frame_ids, points, strict=True):
        jacobian = pin.getFrameJacobian(
            model, data, frame_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )
        r = point - data.oMf[frame_id].translation
        skew = np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])
        result.append(jacobian[:3] - skew @ jacobian[3:])
    return np.array(result)


def hand_torques(
    hand, q: np.ndarray, forces: np.ndarray, contact_points: np.ndarray | None = None
) -> TorqueCheck:
    """Finger-joint torques of the hand of :mod:`executor.hand.model` at q, against its URDF limits.

    ``forces`` (3, 3) are world-frame forces of fingers 1, 2, 3 on the object,
    applied at ``contact_points`` (world; default: the fingertip frames'
    origins). The free flyer's columns (the wrist, the arm's business) are left out.
    """
    model = hand.model
    data = model.createData()
    if contact_points is None:
        import pinocchio as pin

        pin.framesForwardKinematics(model, data, np.asarray(q, dtype=float))
        contact_points = np.array([data.oMf[i].translation for i in hand.tip_frame_ids])
    jacobians = contact_jacobians(model, data, q, hand.tip_frame_ids, contact_points)
    limits = hand.effort_limits()
    names = tuple(hand.joint_names)
    first = model.nv - len(names)
    return joint_torques(jacobians[:, :, first:], forces, [limits[n] for n in names], names)


def grasp_torques(hand, q: np.ndarray, solution, pose) -> TorqueCheck:
    """Finger-joint torques of a force solution (object frame) for the object at ``pose``.

    ``pose`` is the object's world pose (anything with ``rotation`` and
    ``translation``, e.g. a ``pinocchio.SE3``); the solution's forces and
    contact points are moved into the world, where the hand's Jacobians live.
    """
    if not solution.ok:
        raise InputError(f"no forces to turn into torques: {solution.reason}")
    rotation = np.asarray(pose.rotation, dtype=float)
    points = solution.problem.points @ rotation.T + np.asarray(pose.translation, dtype=float)
    return hand_torques(hand, q, rotate_forces(rotation, solution.forces), points)


def rotate_forces(rotation: np.ndarray, forces: np.ndarray) -> np.ndarray:
    """Forces given in the object frame, expressed in the world: rows R f_i."""
    return np.asarray(forces, dtype=float).reshape(-1, 3) @ np.asarray(rotation, dtype=float).T
