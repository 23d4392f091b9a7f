"""The hand's own pink terms: fingertip position, pad alignment, pad cone, step, clearance.

pink supplies the posture task and joint limits; these five add what a grasp
needs. The fingertip task is not pink's FrameTask: with no orientation cost,
that task's error is still the linear part of log6(T_tip^-1 T_target), which
depends on the tip frame's rotation relative to the target's (world-fixed)
axes, so the IK's steps, and hence its answers, changed when the object was
turned about the vertical (an object yawed by 0.25 rad went from reachable to
"contact off the pad"). Notation: d_i is the pad direction of fingertip i (world), n_i the
inward contact normal it should face, w its angular velocity, J_w the angular
part of the fingertip frame's world-aligned Jacobian, so that dd_i/dt = w x d_i.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin
from pink import Configuration
from pink.limits import Limit
from pink.tasks import Task

from executor.hand.collision import (
    OBJECT_MARGIN,
    TABLE_MARGIN,
    Scene,
    object_distances,
    object_rules,
    palm_object,
    placements,
    shape_kind,
)
from executor.hand.kinematics import WORLD_ALIGNED, point_jacobian
from executor.hand.model import PAD_AXIS, Hand

MAX_CORRECTION = 0.005
"""At most this much (m, or cosine) of a violated inequality is corrected in one step."""
INACTIVE = 1.0
"""Bound of an inactive row (a zero row): the limits keep a fixed shape for the QP workspace."""


def _pads_and_angular_jacobians(
    configuration: Configuration, frame_ids: Sequence[int]
) -> tuple[np.ndarray, list[np.ndarray]]:
    model, data = configuration.model, configuration.data
    pads = np.array([data.oMf[i].rotation @ PAD_AXIS for i in frame_ids])
    jacobians = [pin.getFrameJacobian(model, data, i, WORLD_ALIGNED)[3:] for i in frame_ids]
    return pads, jacobians


class TipTask(Task):
    """Fingertip centres on their targets: e = [p_i - c_i], J = [J_p,i] (world-aligned).

    Every term is a world vector or a rotation-invariant norm, so turning the
    targets turns the steps with them. Levenberg-Marquardt damping as pink's
    FrameTask: ``lm_damping`` |e|^2 on the whole step.
    """

    def __init__(
        self, hand: Hand, centres: np.ndarray, cost: float = 1.0, lm_damping: float = 1e-3
    ) -> None:
        super().__init__(cost=cost, lm_damping=lm_damping)
        self.hand = hand
        self.centres = np.asarray(centres, dtype=float).reshape(-1, 3)

    def __repr__(self) -> str:
        return f"TipTask(cost={self.cost}, lm_damping={self.lm_damping})"

    def compute_error(self, configuration: Configuration) -> np.ndarray:
        data = configuration.data
        tips = np.array([data.oMf[i].translation for i in self.hand.tip_frame_ids])
        return (tips - self.centres).reshape(-1)

    def compute_jacobian(self, configuration: Configuration) -> np.ndarray:
        model, data = configuration.model, configuration.data
        return np.vstack(
            [
                pin.getFrameJacobian(model, data, i, WORLD_ALIGNED)[:3]
                for i in self.hand.tip_frame_ids
            ]
        )


class PadTask(Task):
    """Soft alignment of each pad with its contact normal: e = [d_i - n_i], J = [-[d_i]x J_w]."""

    def __init__(self, frame_ids: Sequence[int], normals: np.ndarray, cost: float) -> None:
        super().__init__(cost=cost)
        self.frame_ids = tuple(frame_ids)
        self.normals = np.asarray(normals, dtype=float).reshape(-1, 3)

    def __repr__(self) -> str:
        return f"PadTask(frames={self.frame_ids}, cost={self.cost})"

    def compute_error(self, configuration: Configuration) -> np.ndarray:
        pads, _ = _pads_and_angular_jacobians(configuration, self.frame_ids)
        return (pads - self.normals).reshape(-1)

    def compute_jacobian(self, configuration: Configuration) -> np.ndarray:
        pads, jacobians = _pads_and_angular_jacobians(configuration, self.frame_ids)
        return np.vstack([-pin.skew(d) @ j for d, j in zip(pads, jacobians, strict=True)])


class PadLimit(Limit):
    """Keep each pad within ``limit`` of its normal: d(d.n)/dt = (d x n) . w >= cos(limit) - d.n.

    A fingertip outside its cone gets an inactive (zero) row (the :class:`PadTask`
    brings it in); once inside, the row keeps it there.
    """

    def __init__(self, frame_ids: Sequence[int], normals: np.ndarray, limit: float) -> None:
        self.frame_ids = tuple(frame_ids)
        self.normals = np.asarray(normals, dtype=float).reshape(-1, 3)
        self.cos_limit = float(np.cos(limit))

    def compute_qp_inequalities(self, configuration: Configuration, dt: float):
        pads, jacobians = _pads_and_angular_jacobians(configuration, self.frame_ids)
        rows = np.zeros((len(self.frame_ids), configuration.model.nv))
        bounds = np.full(len(self.frame_ids), INACTIVE)
        for k, (d, n, j) in enumerate(zip(pads, self.normals, jacobians, strict=True)):
            slack = float(d @ n) - self.cos_limit
            if slack >= 0:
                rows[k] = -np.cross(d, n) @ j
                bounds[k] = slack
        return rows, bounds


class StepLimit(Limit):
    """A trust region: |dq_k| <= bound_k, so that each linearisation stays valid."""

    def __init__(self, bounds: np.ndarray) -> None:
        self.bounds = np.asarray(bounds, dtype=float)
        n = len(self.bounds)
        self.G = np.vstack([np.eye(n), -np.eye(n)])
        self.h = np.concatenate([self.bounds, self.bounds])

    def compute_qp_inequalities(self, configuration: Configuration, dt: float):
        return self.G, self.h


class ClearanceLimit(Limit):
    """Table and object clearance of the palm and phalanges, linearised each step.

    Table: points p_k (palm corners, joint origins, fingertip centres) of radius
    r_k stay above z = c_k, with c_k = r_k + TABLE_MARGIN (just r_k for the
    fingertips, which may touch the table): -J_z dq <= z - c_k. Object: a shape
    within ``activation`` of the object may not approach it below the margin
    along the witness direction u: -u^T J_p dq <= d - margin (a velocity damper); a shape
    whose bounding sphere is beyond ``activation`` of the object's bounding box gets its
    inactive row without a distance query.
    A violated row asks for at most :data:`MAX_CORRECTION` in one step. Every
    clearance is raised by ``slack``: with the check's own margins the IK ended
    with phalanges on the check's boundary, 0.997 or 1.0001 mm from the object
    as the solver's rounding fell.
    """

    def __init__(
        self, hand: Hand, scene: Scene | None, activation: float = 0.01, slack: float = 0.0
    ) -> None:
        self.hand = hand
        self.scene = scene
        self.activation = activation
        self.slack = slack
        self.table_points = _table_points(hand)
        objects = hand.collision_model.geometryObjects
        self.avoiding = [k for k in range(len(objects)) if shape_kind(hand, k) != "tip"]
        self.radii = object_rules(hand)[0][self.avoiding]

    def compute_qp_inequalities(self, configuration: Configuration, dt: float):
        data = configuration.data
        rows, bounds = [], []
        for frame_id, offset, clearance in self.table_points:
            point = data.oMf[frame_id].act(offset)
            rows.append(-point_jacobian(self.hand, data, frame_id, point)[2])
            bounds.append(point[2] - clearance - self.slack)
        if self.scene is not None:
            objects = self.hand.collision_model.geometryObjects
            poses = placements(self.hand, data)
            centres = np.array([poses[k].translation for k in self.avoiding])
            # A shape surely farther than the activation distance gets the inactive row
            # coal's distance would give it.
            far = self.scene.surely_farther(centres, self.radii, self.activation)
            near = [k for k, out in zip(self.avoiding, far, strict=True) if not out]
            distances = iter(object_distances(self.hand, data, self.scene, near, poses))
            for out in far:
                item = None if out else next(distances)
                direction = None if item is None else item.on_hand - item.on_object
                norm = 0.0 if direction is None else np.linalg.norm(direction)
                if item is None or item.distance > self.activation or norm < 1e-9:
                    rows.append(np.zeros(configuration.model.nv))
                    bounds.append(INACTIVE)
                    continue
                direction /= norm if item.distance > 0 else -norm
                frame_id = objects[item.geometry].parentFrame
                jacobian = point_jacobian(self.hand, data, frame_id, item.on_hand)
                rows.append(-direction @ jacobian)
                bounds.append(item.distance - OBJECT_MARGIN - self.slack)
        return np.array(rows), np.maximum(np.array(bounds), -MAX_CORRECTION)


def _table_points(hand: Hand) -> list[tuple[int, np.ndarray, float]]:
    """(frame id, offset in the frame, clearance) of the points kept above the table."""
    model = hand.model
    points = []
    palm = palm_object(hand)
    half = palm.geometry.halfSide
    for sx in (-1, 1):
        for sy in (-1, 1):
            for sz in (-1, 1):
                corner = palm.placement.act(half * np.array([sx, sy, sz]))
                points.append((palm.parentFrame, corner, TABLE_MARGIN))
    radius_at: dict[str, float] = {}
    for obj in hand.collision_model.geometryObjects:
        radius_at[obj.name.rsplit("_", 1)[0]] = (
            float(obj.geometry.radius) if hasattr(obj.geometry, "radius") else 0.0
        )
    for digit in ("f1", "f2", "th"):
        base, proximal, distal = (radius_at[f"{digit}_{s}"] for s in ("base", "proximal", "distal"))
        for joint, radius in (("abd", base), ("prox", base), ("dist", max(proximal, distal))):
            points.append(
                (model.getFrameId(f"{digit}_{joint}"), np.zeros(3), radius + TABLE_MARGIN)
            )
        points.append((model.getFrameId(f"{digit}_tip"), np.zeros(3), hand.tip_radius))
    return points
