"""Forward kinematics of the hand: fingertip positions, pad directions, Jacobians.

Everything is in the world frame. The Jacobians are what the force stage needs
for joint torques, tau = sum_i J_i^T f_i (:func:`joint_torques`), with f_i the
force the fingertip i applies to the object.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from executor.hand.model import PAD_AXIS, Hand

WORLD_ALIGNED = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class Fingertips:
    """Fingertip-sphere centres (3, 3) and pad directions (3, 3), rows = fingers 1, 2, 3."""

    centres: np.ndarray
    pads: np.ndarray


def update(hand: Hand, q: np.ndarray, data: pin.Data | None = None) -> pin.Data:
    """Run forward kinematics and frame placements at q; returns the data used."""
    data = hand.model.createData() if data is None else data
    pin.forwardKinematics(hand.model, data, np.asarray(q, dtype=float))
    pin.updateFramePlacements(hand.model, data)
    return data


def fingertips_from_data(hand: Hand, data: pin.Data) -> Fingertips:
    """Fingertip centres and pad directions of data already updated by :func:`update`."""
    placements = [data.oMf[i] for i in hand.tip_frame_ids]
    centres = np.array([placement.translation for placement in placements])
    pads = np.array([placement.rotation @ PAD_AXIS for placement in placements])
    return Fingertips(centres, pads)


def fingertips(hand: Hand, q: np.ndarray, data: pin.Data | None = None) -> Fingertips:
    """Forward kinematics: fingertip centres and pad directions at q."""
    return fingertips_from_data(hand, update(hand, q, data))


def fingertip_jacobians(hand: Hand, q: np.ndarray, data: pin.Data | None = None) -> np.ndarray:
    """The (3, 3, nv) world-frame translational Jacobians of the fingertip centres.

    ``J[i] @ v`` is the velocity of fingertip i for a tangent velocity v (the first
    six entries are the free flyer's, expressed in the palm frame as Pinocchio does).
    """
    data = hand.model.createData() if data is None else data
    pin.computeJointJacobians(hand.model, data, np.asarray(q, dtype=float))
    pin.updateFramePlacements(hand.model, data)
    return np.array(
        [pin.getFrameJacobian(hand.model, data, i, WORLD_ALIGNED)[:3] for i in hand.tip_frame_ids]
    )


def joint_torques(hand: Hand, q: np.ndarray, forces: np.ndarray) -> dict[str, float]:
    """Finger joint torques (N m) that balance fingertip forces: tau = sum_i J_i^T f_i.

    ``forces`` is (3, 3), rows = the world-frame force that fingertip 1, 2, 3
    applies to the object (the object pushes back with -f_i). Only the finger
    joints are returned; the wrist's share is the arm's business.
    """
    forces = np.asarray(forces, dtype=float).reshape(3, 3)
    jacobians = fingertip_jacobians(hand, q)
    tau = np.einsum("ikv,ik->v", jacobians, forces)
    return dict(zip(hand.joint_names, tau[6:].tolist(), strict=True))


def point_jacobian(hand: Hand, data: pin.Data, frame_id: int, point: np.ndarray) -> np.ndarray:
    """(3, nv) world Jacobian of a world point rigidly attached to a frame.

    Needs ``pin.computeJointJacobians`` and frame placements already in ``data``.
    """
    jacobian = pin.getFrameJacobian(hand.model, data, frame_id, WORLD_ALIGNED)
    offset = np.asarray(point, dtype=float) - data.oMf[frame_id].translation
    return jacobian[:3] - pin.skew(offset) @ jacobian[3:]
