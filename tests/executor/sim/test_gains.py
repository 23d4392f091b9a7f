"""The fingers' impedance: every fingertip at least as stiff as the squeeze asks, in every
direction, and critically damped in every mode (executor/sim/gains.py)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from executor.hand.kinematics import fingertip_jacobians
from executor.hand.model import default_hand
from executor.sim.gains import K_TIP_MIN, SQUEEZE_LENGTH, critical_damping, finger_gains

GRASP = {  # issue 19's tetrahedron at 0.1 kg: the IK configuration of its first grasp
    "f1_abd": 0.971, "f1_prox": -0.135, "f1_dist": -0.068, "f2_abd": -0.959,
    "f2_prox": -0.128, "f2_dist": -0.083, "th_abd": 0.001, "th_prox": 0.488, "th_dist": -0.510,
}  # fmt: skip


@pytest.fixture(scope="module")
def hand_q():
    hand = default_hand()
    q = pin.neutral(hand.model)
    for name, value in GRASP.items():
        q[hand.model.joints[hand.model.getJointId(name)].idx_q] = value
    return hand, q


def tip_stiffness(hand, q, stiffness: np.ndarray) -> list[np.ndarray]:
    """Each fingertip's Cartesian stiffness J⁻ᵀ K_finger J⁻¹ (N/m)."""
    jacobians = fingertip_jacobians(hand, q)[:, :, 6:]
    out = []
    for i, jacobian in enumerate(jacobians):
        block = slice(3 * i, 3 * i + 3)
        inverse = np.linalg.inv(jacobian[:, block])
        out.append(inverse.T @ stiffness[block, block] @ inverse)
    return out


@pytest.mark.parametrize("newtons", [0.0, 9.0, 18.1])
def test_every_fingertip_is_as_stiff_as_its_squeeze_asks_in_every_direction(hand_q, newtons):
    # With K_p = M_jj w^2 alone the fingertips were 116 N/m across the finger: the
    # tetrahedron squeezed with 18.1 N turned in the hand and fell.
    hand, q = hand_q
    forces = np.full((3, 3), newtons / np.sqrt(3.0))
    stiffness, _ = finger_gains(hand, q, forces, 100.0, 1.0)
    wanted = max(K_TIP_MIN, newtons / SQUEEZE_LENGTH)
    for tip in tip_stiffness(hand, q, stiffness):
        assert np.linalg.eigvalsh(0.5 * (tip + tip.T)).min() >= wanted * (1 - 1e-9)
    old = np.diag(np.diag(stiffness))  # off the fingertip term the gains are no weaker
    assert np.all(np.diag(stiffness) >= np.diag(old) - 1e-12)


def test_the_damping_is_critical_in_every_mode(hand_q):
    from scipy.linalg import eigh

    hand, q = hand_q
    mass = pin.crba(hand.model, hand.model.createData(), q)[6:, 6:]
    mass = np.triu(mass) + np.triu(mass, 1).T
    stiffness, damping = finger_gains(hand, q, np.full((3, 3), 5.0), 100.0, 0.7)
    values, vectors = eigh(stiffness, mass)
    modal = vectors.T @ damping @ vectors
    assert np.allclose(modal, np.diag(2 * 0.7 * np.sqrt(values)), rtol=1e-8, atol=1e-9)
    assert np.allclose(damping, damping.T)


def test_without_a_fingertip_term_a_diagonal_mass_gets_the_first_gains():
    mass = np.diag([5.8e-6, 2.7e-4, 3e-5])
    damping = critical_damping(mass * 100.0**2, mass, 1.0)
    assert np.allclose(damping, np.diag(2 * 100.0 * np.diag(mass)))
