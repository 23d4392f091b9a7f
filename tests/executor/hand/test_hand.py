"""The hand model: URDF contents, Pinocchio forward kinematics against PyBullet."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from executor.hand.kinematics import fingertip_jacobians, fingertips, joint_torques
from executor.hand.model import TIP_FRAMES, default_hand


@pytest.fixture(scope="module")
def hand():
    return default_hand()


def _random_configuration(hand, rng: np.random.Generator) -> np.ndarray:
    wrist = pin.SE3(pin.exp3(rng.normal(size=3)), rng.uniform(-0.2, 0.2, size=3))
    return hand.configuration(wrist, rng.uniform(hand.lower, hand.upper))


def test_model_has_three_digits_of_three_joints_and_real_inertias(hand):
    assert hand.nv == 15 and len(hand.joint_names) == 9
    assert hand.tip_radius == pytest.approx(0.010)
    masses = [inertia.mass for inertia in hand.model.inertias[1:]]
    assert all(mass > 0.005 for mass in masses)
    for inertia in hand.model.inertias[1:]:
        eigen = np.linalg.eigvalsh(inertia.inertia)
        assert eigen.min() > 0
        # Triangle inequality of a physical inertia tensor.
        assert eigen.max() <= eigen.sum() - eigen.max() + 1e-15
    assert 0.3 < sum(masses) < 1.5
    assert set(hand.effort_limits().values()) == {1.0, 2.0, 1.4}
    assert np.all(hand.lower < hand.poses["fig1a"]) and np.all(hand.poses["fig1a"] < hand.upper)


def test_fig1a_pose_has_thumb_pads_facing_finger_pads(hand):
    tips = fingertips(hand, hand.configuration(pin.SE3.Identity()))
    f1, f2, th = tips.centres
    assert f1[0] > 0 and f2[0] > 0 and th[0] < 0 and f1[1] > 0 > f2[1]
    assert 0.06 < f1[0] - th[0] < 0.09
    # Thumb pad points at the fingers (+x), finger pads at the thumb (-x).
    assert tips.pads[2][0] > 0.9 and tips.pads[0][0] < -0.9 and tips.pads[1][0] < -0.9


def test_fingertip_positions_agree_with_pybullet(hand):
    import pybullet as p

    rng = np.random.default_rng(7)
    client = p.connect(p.DIRECT)
    try:
        body = p.loadURDF(str(hand.urdf_path), physicsClientId=client)
        index = {
            p.getJointInfo(body, i, physicsClientId=client)[12].decode(): i
            for i in range(p.getNumJoints(body, physicsClientId=client))
        }
        joint_index = {
            p.getJointInfo(body, i, physicsClientId=client)[1].decode(): i
            for i in range(p.getNumJoints(body, physicsClientId=client))
        }
        # PyBullet places the base by its inertial frame, not its link frame.
        inertial = p.getDynamicsInfo(body, -1, physicsClientId=client)
        base_inertial = pin.XYZQUATToSE3(np.array([*inertial[3], *inertial[4]]))
        for _ in range(20):
            q = _random_configuration(hand, rng)
            base = hand.wrist_pose(q) * base_inertial
            xyzquat = pin.SE3ToXYZQUAT(base)
            p.resetBasePositionAndOrientation(
                body, xyzquat[:3].tolist(), xyzquat[3:].tolist(), physicsClientId=client
            )
            for name, value in hand.joint_values(q).items():
                p.resetJointState(body, joint_index[name], value, physicsClientId=client)
            bullet = np.array(
                [
                    p.getLinkState(
                        body, index[frame], computeForwardKinematics=1, physicsClientId=client
                    )[4]
                    for frame in TIP_FRAMES
                ]
            )
            np.testing.assert_allclose(fingertips(hand, q).centres, bullet, atol=1e-6, rtol=0)
    finally:
        p.disconnect(client)


def test_fingertip_jacobians_match_finite_differences(hand):
    rng = np.random.default_rng(3)
    q = _random_configuration(hand, rng)
    jacobians = fingertip_jacobians(hand, q)
    step = 1e-7
    for k in range(hand.nv):
        dv = np.zeros(hand.nv)
        dv[k] = step
        moved = fingertips(hand, pin.integrate(hand.model, q, dv)).centres
        np.testing.assert_allclose(
            (moved - fingertips(hand, q).centres) / step, jacobians[:, :, k], atol=1e-5
        )


def test_joint_torques_are_jacobian_transpose_forces(hand):
    q = hand.configuration(pin.SE3.Identity())
    forces = np.zeros((3, 3))
    forces[2] = [1.0, 0.0, 0.0]  # thumb pushes towards the fingers
    tau = joint_torques(hand, q, forces)
    # Pushing along +x with the thumb loads its flexion joints, nothing else.
    assert tau["th_prox"] > 0.05 and tau["th_dist"] > 0.01
    assert all(abs(tau[name]) < 1e-12 for name in tau if not name.startswith("th"))
