"""Held or dropped: the object's motion in the hand during lift and hold, and the verdict.

Held: all through lift and hold (disturbances included), the object's pose in
the palm frame stays within :data:`HELD_DISTANCE` (1 cm) and :data:`HELD_ANGLE`
(10 deg) of its pose at the end of the squeeze, sampled every
:data:`PEAK_EVERY` steps, at each phase's end and, in the hold, at the first
and last step of every disturbance and of its window (:class:`Peaks`, also per
disturbance). :func:`verdict` turns those peaks, the fingertips' slip and the
measured forces into the :class:`~executor.sim.types.SimResult` of a run.

Before that, the grasp held must be the planned one (:func:`placement`): up to the
end of the squeeze the object moved at most :data:`PLACED_DISTANCE` (2 mm) and
:data:`PLACED_ANGLE` (2 deg) from its scenario pose in the world, and every
fingertip centre is within :data:`CONTACT_TOLERANCE` (3 mm) of its planned place
(contact − r n, object frame). Otherwise the verdict is "not the planned grasp".
"""

from __future__ import annotations

import math

import numpy as np

from executor.hand.kinematics import fingertips
from executor.hand.model import Hand
from executor.sim.types import RunRecord, SimResult

HELD_DISTANCE = 0.01
HELD_ANGLE = math.radians(10.0)
PEAK_EVERY = 10
"""Steps between two samples of the object's pose in the hand during lift and hold (peaks)."""
PLACED_DISTANCE = 0.002
PLACED_ANGLE = math.radians(2.0)
"""How far (m, rad) the object may move in the world before the lift (settle, close, squeeze)."""
CONTACT_TOLERANCE = 0.003
"""m: how far a fingertip centre may be from its planned place at the end of the squeeze."""
ON_TABLE = 0.002
"""m: an object whose lowest point ends within this of z = 0 ended on the table."""


def relative(
    a: np.ndarray, b: np.ndarray, a_inverse: np.ndarray | None = None
) -> tuple[float, float]:
    """Distance (m) and angle (rad) between two 4x4 poses; ``a_inverse``: inv(a) when the
    caller has it (the same numbers, without inverting again)."""
    delta = (np.linalg.inv(a) if a_inverse is None else a_inverse) @ b
    # the trace and the clip to [-1, 1] in floats: np.trace and np.clip of one number cost
    # more than the rest of this function (a NaN stays NaN, as with np.clip)
    cosine = (delta[0, 0] + delta[1, 1] + delta[2, 2] - 1.0) / 2.0
    cosine = -1.0 if cosine < -1.0 else 1.0 if cosine > 1.0 else cosine
    return float(np.linalg.norm(a[:3, 3] - b[:3, 3])), float(math.acos(cosine))


class Peaks:
    """Largest motion of the object in the hand (from its pose at the end of squeeze).

    Per phase (lift, hold), and per disturbance over its window: from its first
    hold step until the next disturbance starts (or the hold ends).

    ``windows`` are the disturbances' (first hold step, steps) pairs. Besides every
    :data:`PEAK_EVERY` steps, :meth:`due` samples the first and last step of
    each disturbance and of each window, so a window shorter than PEAK_EVERY
    steps (a disturbance in the hold's last steps, or one followed closely by
    the next) is sampled too; before, such a window had no sample and its
    peak was reported as 0, and a window starting at the hold's end raised.
    """

    def __init__(self, windows: list[tuple[int, int]], hold_steps: int) -> None:
        starts = {first for first, _ in windows} | {hold_steps}
        self.windows = [
            (first, min((s for s in starts if s > first), default=max(first, hold_steps)))
            for first, _ in windows
        ]
        self.edges: set[int] = set()
        for (first, count), (_, end) in zip(windows, self.windows, strict=True):
            self.edges |= {first, first + count - 1, end - 1} if end > first else set()
        self.phases = {"lift": [0.0, 0.0], "hold": [0.0, 0.0]}
        self.each = [[0.0, 0.0] for _ in windows]
        self._reference: np.ndarray | None = None  # the last reference and its inverse
        self._inverse: np.ndarray | None = None

    def due(self, phase: str, k: int) -> bool:
        """True when step k (0-based) of ``phase`` is to be sampled."""
        return (k + 1) % PEAK_EVERY == 0 or (phase == "hold" and k in self.edges)

    def record(self, phase: str, k: int, in_hand: np.ndarray, reference: np.ndarray) -> None:
        """Step k of ``phase``: the object's pose in the hand against its squeeze-end pose."""
        if reference is not self._reference:  # one reference for a whole run: inverted once
            self._reference, self._inverse = reference, np.linalg.inv(reference)
        distance, angle = relative(reference, in_hand, self._inverse)
        peaks = [self.phases[phase]]
        if phase == "hold":
            peaks += [self.each[i] for i, (a, b) in enumerate(self.windows) if a <= k < b]
        for peak in peaks:
            peak[0], peak[1] = max(peak[0], distance), max(peak[1], angle)

    @property
    def largest(self) -> tuple[float, float]:
        """(m, rad): the largest motion in the hand over lift and hold."""
        return tuple(max(peak[i] for peak in self.phases.values()) for i in (0, 1))

    def of(self, phase: str) -> dict:
        return {
            "max_relative_to_hand": self.phases[phase][0],
            "max_relative_to_hand_deg": math.degrees(self.phases[phase][1]),
        }

    def disturbances(self, disturbances) -> list[dict]:
        return [
            {
                "force": list(d.force),
                "torque": list(d.torque),
                "start": d.start,
                "duration": d.duration,
                "max_relative_to_hand": peak[0],
                "max_relative_to_hand_deg": math.degrees(peak[1]),
            }
            for d, peak in zip(disturbances, self.each, strict=True)
        ]


def tips_in_object(hand: Hand, q: np.ndarray, object_pose: np.ndarray) -> np.ndarray:
    centres = fingertips(hand, q).centres
    inverse = np.linalg.inv(object_pose)
    return centres @ inverse[:3, :3].T + inverse[:3, 3]


def placement(grasp, squeeze_pose: np.ndarray, tips: np.ndarray, tip_radius: float) -> dict:
    """How far the grasp at the end of the squeeze is from the planned one.

    ``moved_before_lift`` (m, deg): the object's squeeze-end world pose against
    the scenario's pose; ``tip_offsets`` (m): each fingertip centre (object frame)
    from its planned place, contact − r n.
    """
    moved, turned = relative(grasp.pose, squeeze_pose)
    planned = grasp.points - tip_radius * grasp.normals
    return {
        "moved_before_lift": moved,
        "moved_before_lift_deg": math.degrees(turned),
        "tip_offsets": np.linalg.norm(tips - planned, axis=1).tolist(),
    }


def placement_reason(placed: dict) -> str | None:
    """None when the grasp at the end of the squeeze is the planned one, else why not."""
    moved, turned = placed["moved_before_lift"], placed["moved_before_lift_deg"]
    if moved > PLACED_DISTANCE or turned > math.degrees(PLACED_ANGLE):
        return (
            f"not the planned grasp: the object moved {moved * 1e3:.1f} mm and {turned:.1f} deg "
            f"before the lift (settle, close, squeeze; limits {PLACED_DISTANCE * 1e3:g} mm, "
            f"{math.degrees(PLACED_ANGLE):g} deg)"
        )
    offsets = placed["tip_offsets"]
    far = [f"{i + 1} {d * 1e3:.1f} mm" for i, d in enumerate(offsets) if d > CONTACT_TOLERANCE]
    if far:
        return (
            f"not the planned grasp: fingertip {', '.join(far)} from its planned contact at "
            f"the end of the squeeze (limit {CONTACT_TOLERANCE * 1e3:g} mm)"
        )
    return None


def where_it_ended(run: RunRecord, end_pose: np.ndarray, rest_pose: np.ndarray) -> str:
    """On the table (its lowest point within :data:`ON_TABLE` of z = 0) and how far its
    centre of mass is from where it rested, or still off the table, in the hand."""
    lowest = float(np.min(run.grasp.mesh.vertices @ end_pose[2, :3] + end_pose[2, 3]))
    centre = run.grasp.properties.center_of_mass
    away = np.linalg.norm(end_pose[:3, :3] @ centre - rest_pose[:3, :3] @ centre
                          + end_pose[:3, 3] - rest_pose[:3, 3])  # fmt: skip
    if lowest < ON_TABLE:
        return f"it fell: it ended on the table, {away * 1e3:.1f} mm from where it rested"
    return f"it moved in the hand: it ended off the table, lowest point {lowest * 1e3:.1f} mm up"


def decided_at_squeeze(run: RunRecord, samples: dict) -> bool:
    """Whether the verdict is known at the end of the squeeze: the grasp is not the planned
    one (:func:`placement_reason`), which the lift and the hold cannot change. The run
    then stops there (23 of 26 drops of a random_urdfs sample did so before their URDF's
    convex pieces became their collision shape, docs/performance.md)."""
    placed = placement(run.grasp, samples["squeeze_pose"], samples["squeeze_tips"],
                       run.tip_radius)  # fmt: skip
    return placement_reason(placed) is not None


def verdict(run: RunRecord, samples: dict, peaks: Peaks) -> SimResult:
    """Held: the grasp at the end of the squeeze is the planned one (:func:`placement_reason`)
    and the object stayed within the limits of its squeeze-end pose in the hand all
    through lift and hold (sampled as :meth:`Peaks.due` says and at each phase's end)."""
    distance, angle = peaks.largest
    placed = placement(run.grasp, samples["squeeze_pose"], samples["squeeze_tips"],
                       run.tip_radius)  # fmt: skip
    reason = placement_reason(placed)
    if reason is None and not (distance < HELD_DISTANCE and angle < HELD_ANGLE):
        ended = where_it_ended(run, samples["hold_pose"], samples["settle_pose"])
        reason = (
            f"dropped: the object moved up to {distance * 1e3:.1f} mm and "
            f"{math.degrees(angle):.1f} deg relative to the hand during lift and hold (limits "
            f"{HELD_DISTANCE * 1e3:g} mm, {math.degrees(HELD_ANGLE):g} deg); {ended}"
        )
    held = reason is None
    lifted = "hold_tips" in samples  # else the run stopped after the squeeze
    slip = None
    if lifted:
        slip = np.linalg.norm(samples["hold_tips"] - samples["squeeze_tips"], axis=1)
    rotation = run.grasp.pose[:3, :3]
    fingers = [
        {
            "finger": i + 1,
            "planned_force": run.planned_world[i],
            "measured_force_squeeze": samples["squeeze"][i],
            "measured_force_hold": samples["hold"][i] if lifted else None,
            "planned_normal": float(run.planned_world[i] @ (rotation @ run.grasp.normals[i])),
            "slip": float(slip[i]) if lifted else None,
        }
        for i in range(3)
    ]
    return SimResult(
        held=held,
        reason=reason,
        placement=placed,
        touched_links=sorted(run.touched),
        touched=dict(sorted(run.touched.items())),
        fingers=fingers,
        approach=run.approach.as_dict(),
        collision_shape=run.collision_shape,
    )
