"""The hand as a PyBullet body: loaded from the URDF, its base held by a fixed constraint.

PyBullet's base frame is the palm link's *inertial* frame (0, 0, −0.01) in the
palm frame, not the palm frame that Pinocchio and the IK use (the centre of the
grasping face), so the wrist pose is converted both ways here. The base hangs
from a ``JOINT_FIXED`` constraint to the world, moved with ``changeConstraint``
(a mocap-style arm with a force limit). Every link gets friction 1: Bullet
multiplies the two bodies' coefficients, so the contact's friction is the
object's μ.

The URDF's cylinders are loaded as Bullet cylinders
(``URDF_USE_IMPLICIT_CYLINDER``): by default PyBullet turns them into convex
meshes, which its 1 mm collision margin inflates, so every phalanx collided
1 mm outside the cylinder the reach stage checked (the box, sphere and
implicit cylinder keep their margin inside their dimensions).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from executor.hand.model import Hand
from executor.sim.object_body import pose_from_pybullet, pose_to_pybullet

ARM_FORCE = 500.0
"""N, the force limit of the constraint that holds the palm (a strong arm)."""


@dataclass
class HandBody:
    """A loaded hand: body id, joint indices in :attr:`Hand.joint_names` order, link names."""

    client: int
    body: int
    joints: list[int]
    links: dict[int, str]
    tip_links: list[int]
    palm_from_base: np.ndarray
    constraint: int
    _palm_from_base: pin.SE3 = field(init=False, repr=False)
    _base_from_palm: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        # Both read at every simulation step: converted and inverted once.
        self._palm_from_base = pin.SE3(self.palm_from_base[:3, :3], self.palm_from_base[:3, 3])
        self._base_from_palm = np.linalg.inv(self.palm_from_base)

    def base_pose_of(self, wrist: np.ndarray) -> np.ndarray:
        """World pose of the PyBullet base for a palm-frame (wrist) pose."""
        return wrist @ self._base_from_palm

    def move_to(self, wrist: np.ndarray) -> None:
        """Move the holding constraint so that the palm frame goes to ``wrist``."""
        self.move_base(*pose_to_pybullet(self.base_pose_of(wrist)))

    def move_base(self, position: list[float], orientation: list[float]) -> None:
        """Move the holding constraint so that the base goes to PyBullet's (position, xyzw)."""
        import pybullet as p

        p.changeConstraint(
            self.constraint,
            jointChildPivot=position,
            jointChildFrameOrientation=orientation,
            maxForce=ARM_FORCE,
            physicsClientId=self.client,
        )

    def wrist(self) -> np.ndarray:
        """The palm frame's current world pose (4x4)."""
        import pybullet as p

        position, orientation = p.getBasePositionAndOrientation(
            self.body, physicsClientId=self.client
        )
        return pose_from_pybullet(position, orientation) @ self.palm_from_base

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """Finger joint positions and velocities (rad, rad/s)."""
        import pybullet as p

        states = p.getJointStates(self.body, self.joints, physicsClientId=self.client)
        return np.array([s[0] for s in states]), np.array([s[1] for s in states])

    def pinocchio_q(
        self, positions: np.ndarray | None = None, out: np.ndarray | None = None
    ) -> np.ndarray:
        """The Pinocchio configuration (free flyer at the palm frame + finger joints).

        ``positions``: the finger joints when the caller has just read them; ``out``: a
        16-vector to write it into (the controller's, reused every step) instead of a new one.
        """
        import pybullet as p

        position, orientation = p.getBasePositionAndOrientation(
            self.body, physicsClientId=self.client
        )
        base = pin.XYZQUATToSE3(np.array(position + orientation))  # PyBullet's xyzw, as Pinocchio's
        if positions is None:
            positions, _ = self.state()
        q = np.empty(7 + len(positions)) if out is None else out
        q[:7] = pin.SE3ToXYZQUAT(base * self._palm_from_base)
        q[7:] = positions
        return q


def load_hand_body(client: int, hand: Hand, wrist: np.ndarray, joints: np.ndarray) -> HandBody:
    """Load the hand with its palm frame at ``wrist`` (4x4) and the finger joints at ``joints``."""
    import pybullet as p

    body = p.loadURDF(
        str(hand.urdf_path),
        flags=p.URDF_USE_INERTIA_FROM_FILE | p.URDF_USE_IMPLICIT_CYLINDER,
        physicsClientId=client,
    )
    info = p.getDynamicsInfo(body, -1, physicsClientId=client)
    base_in_palm = pose_from_pybullet(info[3], info[4])
    palm_from_base = np.linalg.inv(base_in_palm)
    by_name, links, tips = {}, {-1: "palm"}, []
    for index in range(p.getNumJoints(body, physicsClientId=client)):
        joint = p.getJointInfo(body, index, physicsClientId=client)
        by_name[joint[1].decode()] = index
        links[index] = joint[12].decode()
    for digit in ("f1", "f2", "th"):
        tips.append(next(i for i, name in links.items() if name == f"{digit}_tip"))
    indices = [by_name[name] for name in hand.joint_names]
    for link in links:
        p.changeDynamics(body, link, lateralFriction=1.0, physicsClientId=client)
    base = wrist @ np.linalg.inv(palm_from_base)
    position, orientation = pose_to_pybullet(base)
    p.resetBasePositionAndOrientation(body, position, orientation, physicsClientId=client)
    for index, value in zip(indices, joints, strict=True):
        p.resetJointState(body, index, float(value), physicsClientId=client)
    constraint = p.createConstraint(
        body, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [0, 0, 0], position,
        childFrameOrientation=orientation, physicsClientId=client,
    )  # fmt: skip
    p.changeConstraint(constraint, maxForce=ARM_FORCE, physicsClientId=client)
    return HandBody(client, body, indices, links, tips, palm_from_base, constraint)
