"""How the fingertips come in to their contacts: the retraction path, checked for collisions.

The hand reaches its wrist pose with the fingers open and closes them onto the
contacts (docs/execution.md). The open configuration is found by walking each
fingertip *out* of its contact, from the IK configuration q*, in small steps
along the contact's outward direction −n_i:

- one step per finger is a bounded least-squares problem on that finger's
  three joints: min |J_i Δq − δ u_i|² + λ²|Δq|² with q + Δq inside the joint
  limits (u_i = −n_i, δ = :data:`STEP`). When a joint is at its limit the step
  is the best motion the other joints can make, and it is taken only while it
  still moves the fingertip away from the contact plane;
- a finger stops when it has retracted the asked distance (along n_i), when
  it stalls (a step gains less than a fifth of δ along −n_i: its joints are at
  their limits), or when its step would collide (:func:`find_collisions`, the
  reach stage's clearance rules: phalanges 1 mm clear of the object and the
  table, no overlap between digits).

Every configuration of the path is collision-free by construction, and the
close phase follows the same path backwards (from the open configuration to
the *near* one, ``gap`` short of the contacts), so what was checked is what
runs. A grasp is **approachable** when every finger retracts at least ``gap``;
otherwise the reach stage rejects it and the next ranked grasp is tried.

Why: walking straight to the goal q* − "distance along −n_i" with damped least
squares and clipping at the limits (the first version) is fine while no joint
limit binds, but on the tetrahedron the thumb's distal joint was 4° from its
limit: the clipped iteration ran off to the proximal joint's other limit,
83 mm from the contact, and closing from there along a straight joint-space
line swept the thumb's distal phalanx through the object (docs/execution.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import lsq_linear

from executor.hand.collision import Scene, find_collisions, millimetres
from executor.hand.kinematics import fingertip_jacobians, fingertips, update
from executor.hand.model import DIGITS, Hand

STEP = 0.0005
"""m, the retraction step of a fingertip along −n_i."""
DAMPING = 1e-2
"""m/rad, the damping λ of a step (keeps joint steps small near singularities)."""
STALL = 0.2
"""A finger stalls when a step gains less than this fraction of :data:`STEP` along −n_i."""


@dataclass(frozen=True, eq=False)
class Approach:
    """The retraction path q* = path[0], …, path[-1] = open, and how far each finger got.

    ``retraction`` (3,) is each fingertip's distance from its IK position along
    −n_i at the open configuration (m); ``near`` the index of the first path
    configuration where every finger is ``gap`` out (or as far as it got).
    """

    path: np.ndarray
    retraction: np.ndarray
    near: int
    stopped: tuple[str, str, str]
    gap: float

    @property
    def ok(self) -> bool:
        """True when every finger retracted at least the gap."""
        return bool(np.all(self.retraction >= self.gap - 1e-6))

    @property
    def q_open(self) -> np.ndarray:
        return self.path[-1]

    @property
    def q_near(self) -> np.ndarray:
        return self.path[self.near]

    @property
    def reason(self) -> str | None:
        """Why the grasp cannot be approached (None when it can)."""
        if self.ok:
            return None
        short = [
            f"finger {i + 1} retracts only {millimetres(r, self.gap, 1)} mm ({self.stopped[i]})"
            for i, r in enumerate(self.retraction)
            if r < self.gap - 1e-6
        ]
        return f"no clear approach: {', '.join(short)} < {self.gap * 1e3:g} mm"

    def closing(self, s: float) -> np.ndarray:
        """The close phase at s in [0, 1]: from the open configuration back to the near one."""
        segment = self.path[self.near :][::-1]
        if len(segment) == 1:
            return segment[0].copy()
        x = min(max(s, 0.0), 1.0) * (len(segment) - 1)
        k = min(int(x), len(segment) - 2)
        return segment[k] + (x - k) * (segment[k + 1] - segment[k])

    def as_dict(self) -> dict:
        return {
            "ok": self.ok,
            "reason": self.reason,
            "retraction_mm": (self.retraction * 1e3).tolist(),
            "stopped": list(self.stopped),
            "path_length": len(self.path),
        }


def _finger_step(jacobian: np.ndarray, target: np.ndarray, q, lower, upper) -> np.ndarray:
    """Bounded damped least squares: the finger's joint step towards a fingertip step."""
    a = np.vstack([jacobian, DAMPING * np.eye(3)])
    b = np.concatenate([target, np.zeros(3)])
    return lsq_linear(a, b, bounds=(lower - q, upper - q), method="bvls").x


def retract(
    hand: Hand,
    q: np.ndarray,
    normals: np.ndarray,
    distance: float,
    gap: float,
    scene: Scene | None,
) -> Approach:
    """Walk every fingertip out of its contact (world normals n_i, inward) up to ``distance``."""
    q = np.array(q, dtype=float)
    normals = np.asarray(normals, dtype=float)
    start = fingertips(hand, q).centres
    lower, upper = hand.lower, hand.upper
    active = [True, True, True]
    stopped = ["retracted", "retracted", "retracted"]
    path = [q.copy()]
    retraction = np.zeros(3)
    near = None
    for _ in range(int(np.ceil(distance / (STALL * STEP))) + 1):  # each step gains >= STALL
        if near is None and np.all((retraction >= gap - 1e-6) | ~np.array(active)):
            near = len(path) - 1
        if not any(active):
            break
        jacobians = fingertip_jacobians(hand, q)[:, :, 6:]
        trial = q.copy()
        for i in range(3):
            if not active[i]:
                continue
            cols = slice(3 * i, 3 * i + 3)
            step = min(STEP, distance - retraction[i])
            dq = _finger_step(
                jacobians[i][:, cols], -step * normals[i], q[7:][cols], lower[cols], upper[cols]
            )
            trial[7 + 3 * i : 10 + 3 * i] = np.clip(q[7:][cols] + dq, lower[cols], upper[cols])
        tips = fingertips(hand, trial).centres
        gained = -np.einsum("ij,ij->i", tips - start, normals) - retraction
        for i in range(3):
            if active[i] and gained[i] < STALL * min(STEP, distance - retraction[i]):
                active[i], stopped[i] = False, "joint limits"
        blocked = _colliding_digits(hand, trial, scene)
        for i in range(3):
            if active[i] and i in blocked:
                active[i], stopped[i] = False, "collision"
        for i in range(3):
            cols = slice(7 + 3 * i, 10 + 3 * i)
            if not active[i]:
                trial[cols] = q[cols]
        if not np.array_equal(trial, q):
            q = trial
            path.append(q.copy())
            retraction = -np.einsum("ij,ij->i", fingertips(hand, q).centres - start, normals)
        for i in range(3):
            if active[i] and retraction[i] >= distance - 1e-9:
                active[i] = False
    if near is None:
        near = len(path) - 1
    return Approach(np.array(path), retraction, near, tuple(stopped), gap)


def _colliding_digits(hand: Hand, q: np.ndarray, scene: Scene | None) -> set[int]:
    """Indices of the digits with a shape that violates a clearance rule at q."""
    found = set()
    for collision in find_collisions(hand, update(hand, q), scene):
        for i, digit in enumerate(DIGITS):
            if collision.body.startswith(digit + "_") or collision.other.startswith(digit + "_"):
                found.add(i)
    return found
