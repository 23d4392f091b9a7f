"""Grasp inverse kinematics: wrist pose and finger joints that put the fingertips on the contacts.

Each fingertip sphere must touch its contact P_i from outside, so its centre goes
to c_i = P_i - r n_i (n_i the inward normal). The solver is pink's differential
IK on the Pinocchio model, a QP per step (daqp, executor/reaching/ik_qp.py):

    minimise  sum_i |J_i dq + (p_i - c_i)|^2              fingertip positions
              + w_pad^2 |J_d dq + (d - n)|^2               pads face the contacts
              + w_post^2 |dq_fingers - (q_fig1a - q)|^2    posture (Fig. 1a)
    s.t.      joint limits, step bound, pad cone (PadLimit), table and object
              clearance of palm and phalanges (ClearanceLimit),

iterated with unit time step (Gauss-Newton steps) until the fingertips stop
moving. Several starts, chosen deterministically around the grasp (the Fig. 1a
hand fitted to the targets, then turned about its approach and tilt axes), run
in a fixed order; the first start that ends feasible and converged is kept,
otherwise the best one: feasible first, then the smallest residual.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import pink
import pinocchio as pin
from pink.limits import ConfigurationLimit
from pink.tasks import PostureTask

from executor.hand.collision import Collision, Scene, find_collisions
from executor.hand.kinematics import fingertips, fingertips_from_data
from executor.hand.model import Hand
from executor.reaching.ik_qp import StepQP, StepQPError
from executor.reaching.ik_terms import ClearanceLimit, PadLimit, PadTask, StepLimit, TipTask


@dataclass(frozen=True)
class IKOptions:
    """Weights, tolerances and limits of the grasp IK (SI units, radians)."""

    position_tolerance: float = 0.0005
    """A fingertip centre within this of its target counts as on the contact."""
    pad_limit: float = np.radians(60.0)
    """Largest angle between the pad direction and the contact normal."""
    pad_margin: float = np.radians(2.0)
    """The QP keeps the pads this much inside :attr:`pad_limit`."""
    shaping: tuple[float, float, float] = (1e-2, 3e-3, 1e-5)
    """Phase 1 (pad cost, posture cost, damping): pads and posture shape the solution."""
    polishing: tuple[float, float, float] = (3e-4, 1e-4, 1e-7)
    """Phase 2: the same terms much weaker, so that the fingertips land on their targets."""
    clearance_margin: float = 2e-4
    """The QP keeps palm and phalanges this much (m) beyond the collision check's clearances."""
    max_iterations: int = 40
    converged_step: float = 2e-6
    """A phase ends when no fingertip moves more than this (m) in a step."""
    target_residual: float = 1e-5
    """Polishing stops once every fingertip is this close (m) to its target."""
    joint_step: float = 0.3
    wrist_step: tuple[float, float] = (0.03, 0.3)
    """Trust region of one step: finger joints (rad), wrist translation (m) and rotation (rad)."""
    starts: int = 5
    exhaustive: bool = False
    """Run every start even when one is already feasible and converged."""


@dataclass(frozen=True)
class Targets:
    """World-frame fingertip-centre targets c_i and inward normals n_i, rows = fingers 1, 2, 3."""

    centres: np.ndarray
    normals: np.ndarray

    @classmethod
    def from_contacts(cls, points: np.ndarray, normals: np.ndarray, radius: float) -> Targets:
        points = np.asarray(points, dtype=float).reshape(3, 3)
        normals = np.asarray(normals, dtype=float).reshape(3, 3)
        normals = normals / np.linalg.norm(normals, axis=1, keepdims=True)
        return cls(points - radius * normals, normals)


@dataclass(frozen=True)
class Attempt:
    """The end of one start: configuration, fingertip errors, pad angles, collisions."""

    start: int
    q: np.ndarray
    iterations: int
    errors: np.ndarray
    pad_angles: np.ndarray
    collisions: tuple[Collision, ...]
    converged: bool
    qp_failures: int

    @property
    def residual(self) -> float:
        """The largest fingertip position error (m)."""
        return float(self.errors.max())

    def feasible(self, options: IKOptions) -> bool:
        """On the contacts, pads inside their cones, nothing colliding."""
        return (
            self.residual <= options.position_tolerance
            and bool(np.all(self.pad_angles <= options.pad_limit + 1e-9))
            and not self.collisions
        )


@dataclass(frozen=True)
class IKResult:
    """The chosen attempt, every attempt in start order, and the wall time."""

    best: Attempt
    attempts: tuple[Attempt, ...]
    seconds: float
    options: IKOptions = field(repr=False)

    @property
    def iterations(self) -> int:
        return sum(attempt.iterations for attempt in self.attempts)


def fit_wrist(hand: Hand, targets: Targets, weight: float = 0.03) -> pin.SE3:
    """The wrist pose that best lays the Fig. 1a fingertips and pads on the targets.

    Weighted Kabsch: minimise sum |R (t_i - t_mean) - (c_i - c_mean)|^2 +
    weight^2 sum |R d_i - n_i|^2 over rotations R; the translation then puts the
    fingertip centroid on the targets' centroid.
    """
    rest = fingertips(hand, hand.configuration(pin.SE3.Identity()))
    local = rest.centres - rest.centres.mean(axis=0)
    world = targets.centres - targets.centres.mean(axis=0)
    covariance = local.T @ world + weight**2 * rest.pads.T @ targets.normals
    u, _, vt = np.linalg.svd(covariance)
    sign = np.sign(np.linalg.det(vt.T @ u.T)) or 1.0
    rotation = vt.T @ np.diag([1.0, 1.0, sign]) @ u.T
    translation = targets.centres.mean(axis=0) - rotation @ rest.centres.mean(axis=0)
    return pin.SE3(rotation, translation)


def start_poses(hand: Hand, targets: Targets, count: int) -> list[pin.SE3]:
    """Deterministic wrist starts: the fitted pose, then turned about its own axes.

    Turns of +-25 deg about the palm normal (approach axis) and the palm's y
    axis (tilting towards the thumb or the fingers), and +-20 deg about the
    thumb-to-fingers axis, all about the targets' centroid.
    """
    base = fit_wrist(hand, targets)
    centre = targets.centres.mean(axis=0)
    turns = [(2, 25.0), (2, -25.0), (1, 25.0), (1, -25.0), (0, 20.0), (0, -20.0)]
    poses = [base]
    for axis, degrees in turns[: max(0, count - 1)]:
        turn = pin.exp3(base.rotation[:, axis] * np.radians(degrees))
        poses.append(pin.SE3(turn @ base.rotation, centre + turn @ (base.translation - centre)))
    return poses


def _assess(
    hand: Hand,
    start: int,
    configuration: pink.Configuration,
    targets: Targets,
    scene: Scene | None,
    iterations: int,
    converged: bool,
    failures: int,
) -> Attempt:
    tips = fingertips_from_data(hand, configuration.data)
    errors = np.linalg.norm(tips.centres - targets.centres, axis=1)
    cosines = np.clip(np.einsum("ij,ij->i", tips.pads, targets.normals), -1.0, 1.0)
    collisions = tuple(find_collisions(hand, configuration.data, scene))
    return Attempt(
        start,
        configuration.q.copy(),
        iterations,
        errors,
        np.arccos(cosines),
        collisions,
        converged,
        failures,
    )


def solve_from(
    hand: Hand,
    targets: Targets,
    q_start: np.ndarray,
    scene: Scene | None,
    options: IKOptions,
    start: int = 0,
) -> Attempt:
    """Iterate pink's differential IK from one start configuration."""
    model = hand.model
    configuration = pink.Configuration(model, model.createData(), q_start)
    tips = TipTask(hand, targets.centres)
    posture = PostureTask(cost=options.shaping[1])
    posture.set_target(hand.configuration(pin.SE3.Identity()))
    pads = PadTask(hand.tip_frame_ids, targets.normals, options.shaping[0])
    steps = np.concatenate(
        [np.repeat(options.wrist_step, 3), np.full(model.nv - 6, options.joint_step)]
    )
    limits = [
        ConfigurationLimit(model, config_limit_gain=0.5),
        StepLimit(steps),
        PadLimit(hand.tip_frame_ids, targets.normals, options.pad_limit - options.pad_margin),
    ]
    clearance = ClearanceLimit(hand, scene, slack=options.clearance_margin)
    tasks = [tips, pads, posture]
    solvers: dict[bool, StepQP] = {}
    previous = fingertips_from_data(hand, configuration.data).centres
    converged, failures, iteration, polishing = False, 0, 0, False
    damping = options.shaping[2]
    for iteration in range(1, options.max_iterations + 1):  # noqa: B007
        try:
            step = _step(configuration, tasks, damping, [*limits, clearance], solvers, True)
        except StepQPError:
            # Clearance rows can contradict each other; step without them.
            failures += 1
            try:
                step = _step(configuration, tasks, damping, limits, solvers, False)
            except StepQPError:
                break  # neither QP solved: this start ends here, not converged
        configuration.integrate_inplace(step, 1.0)
        current = fingertips_from_data(hand, configuration.data).centres
        moved = float(np.linalg.norm(current - previous, axis=1).max())
        residual = float(np.linalg.norm(current - targets.centres, axis=1).max())
        previous = current
        if polishing and (residual < options.target_residual or moved < options.converged_step):
            converged = True
            break
        if not polishing and moved < options.converged_step * 100:
            polishing = True
            pads.cost, posture.cost, damping = options.polishing
    return _assess(hand, start, configuration, targets, scene, iteration, converged, failures)


def _step(
    configuration: pink.Configuration,
    tasks: list,
    damping: float,
    limits: list,
    solvers: dict[bool, StepQP],
    key: bool,
) -> np.ndarray:
    """One Gauss-Newton step dq (unit time step) of pink's IK problem."""
    problem = pink.build_ik(configuration, tasks, 1.0, damping, limits)
    if key not in solvers:
        solvers[key] = StepQP(configuration.model.nv, len(problem.h))
    return solvers[key].solve(problem.P, problem.q, problem.G, problem.h)


def solve_grasp_ik(
    hand: Hand, targets: Targets, scene: Scene | None = None, options: IKOptions | None = None
) -> IKResult:
    """Multi-start grasp IK; the first feasible converged start wins, else the best one."""
    options = IKOptions() if options is None else options
    began = time.perf_counter()
    attempts = []
    for index, wrist in enumerate(start_poses(hand, targets, options.starts)):
        attempt = solve_from(hand, targets, hand.configuration(wrist), scene, options, index)
        attempts.append(attempt)
        if attempt.feasible(options) and attempt.converged and not options.exhaustive:
            break
    best = min(attempts, key=lambda a: (not a.feasible(options), a.residual, a.start))
    return IKResult(best, tuple(attempts), time.perf_counter() - began, options)
