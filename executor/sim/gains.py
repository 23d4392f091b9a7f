"""The fingers' impedance about the IK configuration: joint stiffness and damping matrices.

The squeeze holds the object with fixed joint torques Jᵀf plus this PD term. A squeeze is
not neutral: when the object turns a little in the hand, the fingers' forces (fixed in
the world) turn with the contacts and push it further; the spring of the PD term must
beat that push. The first gains, K_p = M_jj ω² per joint, gave each fingertip the
stiffness of its own mass at ω (about 0.019 kg ω² = 190 N/m across the finger, through
the abduction joints): the regular tetrahedron at 0.1 kg, squeezed with 18 N a finger,
turned in the hand about the palm's normal, growing ×2.7 every 0.2 s, and fell 0.8 s
into the hold (docs/execution.md, "Fingertip stiffness").

So the stiffness is set in the fingertips' own space (Cartesian, isotropic):
K = diag(M_jj ω²) + Σ_i J_iᵀ k_i J_i with k_i = max(K_TIP_MIN, f_i / SQUEEZE_LENGTH),
f_i finger i's planned force (N), J_i its fingertip Jacobian at q*. The damping is
critical in every mode of (K, M): D = M V diag(2 ζ √λ) Vᵀ M with K V = M V Λ,
Vᵀ M V = 1 (for a diagonal M and no fingertip term it is the first 2 ζ M_jj ω).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from scipy.linalg import eigh

from executor.hand.kinematics import fingertip_jacobians
from executor.hand.model import Hand

K_TIP_MIN = 500.0
"""N/m: the least fingertip stiffness in every direction."""
SQUEEZE_LENGTH = 0.01
"""m: a fingertip pressing with f N is given at least f / SQUEEZE_LENGTH N/m (the
fingertip radius: the squeeze's push grows by about f per radius the object turns)."""


def finger_gains(
    hand: Hand,
    q: np.ndarray,
    forces: np.ndarray,
    bandwidth: float,
    damping_ratio: float,
) -> tuple[np.ndarray, np.ndarray]:
    """(K, D), (9, 9) each, of the finger joints about ``q`` (Pinocchio order).

    ``forces`` (3, 3): the planned fingertip forces (any frame: only their size counts).
    """
    data = hand.model.createData()
    mass = pin.crba(hand.model, data, np.asarray(q, dtype=float))[6:, 6:]
    mass = np.triu(mass) + np.triu(mass, 1).T  # crba may fill the upper triangle only
    stiffness = np.diag(np.diag(mass) * bandwidth**2)
    jacobians = fingertip_jacobians(hand, q)[:, :, 6:]
    sizes = np.linalg.norm(np.asarray(forces, dtype=float).reshape(3, 3), axis=1)
    for jacobian, size in zip(jacobians, sizes, strict=True):
        stiffness += max(K_TIP_MIN, size / SQUEEZE_LENGTH) * jacobian.T @ jacobian
    return stiffness, critical_damping(stiffness, mass, damping_ratio)


def critical_damping(stiffness: np.ndarray, mass: np.ndarray, ratio: float) -> np.ndarray:
    """D = M V diag(2 ζ √λ) Vᵀ M: damping ratio ζ in every mode of (K, M)."""
    values, vectors = eigh(stiffness, mass)
    modal = mass @ vectors
    return modal @ np.diag(2.0 * ratio * np.sqrt(np.clip(values, 0.0, None))) @ modal.T
