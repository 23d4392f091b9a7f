"""Execute a grasp in PyBullet (DIRECT): place, close, squeeze, lift, hold; held or dropped.

Phases (docs/execution.md):

1. **settle** – the object rests on the table plane z = 0 with the hand at the
   IK wrist pose, fingers open (each fingertip walked up to ``open_distance``
   out along its contact's outward normal, collision-free: executor/reaching/approach.py).
2. **close** – position control (PyBullet's motors, effort-limited) back along
   that path to ``approach_gap`` short of the contacts.
3. **squeeze** – torque control: τ = J(q)ᵀ f(t) + g(q) + K_p (q* − q) − K_d q̇,
   f ramped from 0 to the QP's fingertip forces, g Pinocchio's gravity torques
   of the fingers at the palm's current pose, q* the IK configuration; every
   torque clipped to the URDF effort limit.
4. **lift** – the palm's constraint rises ``lift_height`` (smooth cosine profile).
5. **hold** – the palm stays still ``hold_time``; disturbances (force/torque
   on the object's centre of mass, world frame) start at times counted from
   the start of this phase.

A run whose grasp at the end of the squeeze is not the planned one stops there
(:func:`executor.sim.verdict.decided_at_squeeze`): that verdict is final, so lift
and hold are not simulated (result.json then has no lift and hold phases, and the
fingers' hold force and slip are null).

Held or dropped: :mod:`executor.sim.verdict`; the settings, the grasp and the
result: :mod:`executor.sim.types`.
"""

from __future__ import annotations

import math
import os
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

from executor.forces.torques import hand_torques
from executor.hand.collision import Scene
from executor.hand.model import Hand
from executor.native_output import redirected_output
from executor.reaching.approach import Approach, retract
from executor.sim.gains import finger_gains
from executor.sim.hand_body import HandBody, load_hand_body
from executor.sim.log import StepLog, render_picture, start_state_logs, stop_state_logs
from executor.sim.object_body import (
    create_object_body,
    pose_from_pybullet,
    pose_to_pybullet,
    push,
)
from executor.sim.types import (
    GraspToExecute,
    RunRecord,
    SimResult,
    SimSettings,
    disturbance_steps,
    steps_of,
)
from executor.sim.verdict import (
    Peaks,
    decided_at_squeeze,
    relative,
    tips_in_object,
    verdict,
)

PHASES = ("settle", "close", "squeeze", "lift", "hold")
CONTACTS_EVERY = 10
"""Steps between two looks at the hand's contacts (``touched``), besides the logged steps."""


def approach_for(hand: Hand, grasp: GraspToExecute, settings: SimSettings) -> Approach:
    """The fingers' collision-free way in to the grasp (executor/reaching/approach.py)."""
    rotation, translation = grasp.pose[:3, :3], grasp.pose[:3, 3]
    scene = Scene.from_mesh(grasp.mesh.vertices @ rotation.T + translation, grasp.mesh.faces)
    return retract(
        hand, grasp.q, grasp.normals @ rotation.T, settings.open_distance,
        settings.approach_gap, scene,
    )  # fmt: skip


class _Run:
    """One simulation: the PyBullet client, the bodies and the per-step bookkeeping."""

    def __init__(self, hand: Hand, grasp: GraspToExecute, settings: SimSettings, out_dir, cache):
        self.disturbance_steps = disturbance_steps(settings)  # InputError before PyBullet starts
        with redirected_output(Path(os.devnull)):  # its "pybullet build time" line
            import pybullet as p

        self.p, self.hand, self.grasp, self.settings = p, hand, grasp, settings
        self.client = p.connect(p.DIRECT)
        c = self.client
        p.setGravity(0, 0, -9.81, physicsClientId=c)
        p.setPhysicsEngineParameter(
            fixedTimeStep=settings.time_step,
            numSolverIterations=settings.solver_iterations,
            numSubSteps=0,
            deterministicOverlappingPairs=1,
            physicsClientId=c,
        )
        plane = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=c)
        self.table = p.createMultiBody(0, plane, physicsClientId=c)
        p.changeDynamics(self.table, -1, lateralFriction=grasp.mu, physicsClientId=c)
        self.object, self.collision_shape = create_object_body(
            c, grasp.mesh, grasp.properties, grasp.mu, grasp.pose, cache, grasp.convex_parts
        )
        self.body_to_object = grasp.properties.body_from_object()
        wrist = hand.wrist_pose(grasp.q)
        self.wrist0 = wrist.homogeneous
        self.approach = grasp.approach
        if self.approach is None:
            self.approach = approach_for(hand, grasp, settings)
        self.q_open = self.approach.q_open
        self.hand_body: HandBody = load_hand_body(c, hand, self.wrist0, self.q_open[7:])
        forces_world = grasp.forces @ grasp.pose[:3, :3].T
        points_world = grasp.points @ grasp.pose[:3, :3].T + grasp.pose[:3, 3]
        self.planned_world = forces_world
        self.tau_ff = hand_torques(hand, grasp.q, forces_world, points_world).torques
        self.limits = np.array([hand.effort_limits()[n] for n in hand.joint_names])
        self.negative_limits = -self.limits
        self.data = hand.model.createData()
        self.kp, self.kd = finger_gains(
            hand, grasp.q, grasp.forces, settings.bandwidth, settings.damping_ratio
        )
        self.q_fingers = grasp.q[7:].copy()
        self.q_pin = np.empty(hand.model.nq)  # the controller's Pinocchio configuration
        self.step_count, self.time = 0, 0.0
        self.log = StepLog(None if out_dir is None else Path(out_dir) / "log.jsonl",
                           settings.log_every)  # fmt: skip
        self.log_ids = []
        if out_dir is not None and settings.state_logs:
            self.log_ids = start_state_logs(c, Path(out_dir), [self.hand_body.body, self.object])
        self.touched: dict[str, dict] = {}
        self.phase = "settle"
        self.last_torques = np.zeros(9)

    # -- state ------------------------------------------------------------------
    def record(self) -> RunRecord:
        """What the verdict reads of this run (:func:`executor.sim.verdict.verdict`)."""
        return RunRecord(
            self.grasp, self.hand.tip_radius, self.planned_world, self.touched, self.approach,
            self.collision_shape,
        )  # fmt: skip

    def object_pose(self) -> np.ndarray:
        position, orientation = self.p.getBasePositionAndOrientation(
            self.object, physicsClientId=self.client
        )
        return pose_from_pybullet(position, orientation) @ self.body_to_object

    def in_hand(self) -> np.ndarray:
        """The object's pose in the palm frame (4x4)."""
        return np.linalg.inv(self.hand_body.wrist()) @ self.object_pose()

    def finger_contacts(self) -> np.ndarray:
        """(3, 3) world force of each fingertip on the object; records every touching link."""
        tips = self.hand_body.tip_links
        forces = [[0.0, 0.0, 0.0] for _ in tips]
        for contact in self.p.getContactPoints(
            bodyA=self.object, bodyB=self.hand_body.body, physicsClientId=self.client
        ):
            link, normal = contact[4], contact[9]
            if normal > 0.0:  # a point within Bullet's contact threshold may carry nothing
                touched = self.touched.setdefault(
                    self.hand_body.links[link], {"first_phase": self.phase, "max_normal_force": 0.0}
                )
                touched["max_normal_force"] = max(touched["max_normal_force"], normal)
            if link in tips:  # f n + (f1 d1 + f2 d2), each axis in floats (a few contacts)
                n, (f1, d1, f2, d2) = contact[7], contact[10:14]
                total = forces[tips.index(link)]
                for axis in range(3):
                    total[axis] += normal * n[axis] + (f1 * d1[axis] + f2 * d2[axis])
        return np.array(forces)

    # -- control ----------------------------------------------------------------
    def position_control(self, targets: np.ndarray) -> None:
        self.p.setJointMotorControlArray(
            self.hand_body.body, self.hand_body.joints, self.p.POSITION_CONTROL,
            targetPositions=targets.tolist(), forces=self.limits.tolist(),
            positionGains=[0.3] * 9, physicsClientId=self.client,
        )  # fmt: skip

    def torque_control(self, scale: float) -> None:
        positions, velocities = self.hand_body.state()
        q_pin = self.hand_body.pinocchio_q(positions, self.q_pin)
        tau = pin.computeGeneralizedGravity(self.hand.model, self.data, q_pin)[6:]
        feedforward = self.tau_ff if scale == 1.0 else scale * self.tau_ff  # 1.0 x: the same
        # .dot: the same BLAS product as @, without the matmul dispatch (a microsecond each)
        tau += feedforward + self.kp.dot(self.q_fingers - positions) - self.kd.dot(velocities)
        # np.clip's result, without its dispatch (a tenth of this method's time)
        tau = np.minimum(np.maximum(tau, self.negative_limits), self.limits)
        self.last_torques = tau
        self.p.setJointMotorControlArray(
            self.hand_body.body, self.hand_body.joints, self.p.TORQUE_CONTROL,
            forces=tau.tolist(), physicsClientId=self.client,
        )  # fmt: skip

    def release_motors(self) -> None:
        """Disable PyBullet's default velocity motors so torque control acts alone."""
        self.p.setJointMotorControlArray(
            self.hand_body.body, self.hand_body.joints, self.p.VELOCITY_CONTROL,
            forces=[0.0] * 9, physicsClientId=self.client,
        )  # fmt: skip

    def apply_disturbances(self, k: int) -> None:
        """The disturbances active at step k of the hold (re-applied every step)."""
        steps = self.disturbance_steps
        for (first, count), d in zip(steps, self.settings.disturbances, strict=True):
            if first <= k < first + count:
                push(self.client, self.object, d.force, d.torque)

    def step(self, phase: str) -> np.ndarray | None:
        """One simulation step; the fingertip forces when the contacts were looked at."""
        self.phase = phase
        self.p.stepSimulation(physicsClientId=self.client)
        self.step_count += 1
        self.time += self.settings.time_step
        logged = self.log.due(self.step_count)
        forces = None
        if logged or self.step_count % CONTACTS_EVERY == 0:
            forces = self.finger_contacts()  # and the touched links, with or without a log
        if logged:
            positions, _ = self.hand_body.state()
            pose = self.object_pose()
            self.log.write({
                "t": self.time, "phase": phase, "object_xyz": pose[:3, 3],
                "object_R": pose[:3, :3], "joints": positions, "torques": self.last_torques,
                "finger_forces": forces,
            })  # fmt: skip
        return forces

    def close(self) -> None:
        self.log.close()
        stop_state_logs(self.client, self.log_ids)
        self.p.disconnect(self.client)


def simulate(
    hand: Hand,
    grasp: GraspToExecute,
    settings: SimSettings | None = None,
    out_dir: str | Path | None = None,
    cache_dir: str | Path | None = None,
) -> SimResult:
    """Run the five phases (three when the squeeze already decides: the module docstring);
    write log.jsonl, grasp.png and (``settings.state_logs``) PyBullet's logs into ``out_dir``."""
    settings = SimSettings() if settings is None else settings
    cache = Path(cache_dir) if cache_dir is not None else Path.home() / ".cache" / "fcgrasp"
    started = time.perf_counter()
    run = _Run(hand, grasp, settings, out_dir, cache)
    dt = settings.time_step
    phases, walls = {}, {}
    try:
        n = {name: max(1, steps_of(getattr(settings, f"{name}_time"), dt)) for name in PHASES}
        samples: dict[str, np.ndarray] = {}
        peaks = Peaks(run.disturbance_steps, n["hold"])
        run.position_control(run.q_open[7:])
        for phase in PHASES:
            wall = time.perf_counter()
            world0, wrist0 = run.object_pose(), run.hand_body.wrist()
            if phase == "squeeze":
                run.release_motors()
            # The lift moves the palm straight up: its base pose at the start, converted once.
            base, orientation = pose_to_pybullet(run.hand_body.base_pose_of(run.wrist0))
            forces_sum, force_samples = np.zeros((3, 3)), 0
            for k in range(n[phase]):
                s = (k + 1) / n[phase]
                if phase == "close":
                    run.position_control(run.approach.closing(s)[7:])
                elif phase == "squeeze":
                    run.torque_control(min(1.0, 2.0 * s))
                elif phase in ("lift", "hold"):
                    run.torque_control(1.0)
                if phase == "lift":
                    rise = settings.lift_height * 0.5 * (1.0 - math.cos(math.pi * s))
                    run.hand_body.move_base([base[0], base[1], base[2] + rise], orientation)
                if phase == "hold":
                    run.apply_disturbances(k)
                forces = run.step(phase)
                if forces is not None and phase in ("squeeze", "hold") and k >= n[phase] // 2:
                    forces_sum, force_samples = forces_sum + forces, force_samples + 1
                if phase in ("lift", "hold") and peaks.due(phase, k):
                    peaks.record(phase, k, run.in_hand(), samples["squeeze_in_hand"])
            world1, wrist1 = run.object_pose(), run.hand_body.wrist()
            in_hand0, in_hand1 = np.linalg.inv(wrist0) @ world0, np.linalg.inv(wrist1) @ world1
            moved, turned = relative(world0, world1)
            slid, slid_angle = relative(in_hand0, in_hand1)
            phases[phase] = {
                "duration": n[phase] * dt,
                "object_displacement": moved,
                "object_rotation_deg": math.degrees(turned),
                "relative_to_hand": slid,
                "relative_to_hand_deg": math.degrees(slid_angle),
                "object_xyz_end": world1[:3, 3],
            }
            if phase in ("lift", "hold"):
                peaks.record(phase, n[phase], in_hand1, samples["squeeze_in_hand"])
                phases[phase].update(peaks.of(phase))
            if phase in ("squeeze", "hold"):
                samples[phase] = forces_sum / max(1, force_samples)
            samples[f"{phase}_in_hand"], samples[f"{phase}_pose"] = in_hand1, world1
            samples[f"{phase}_tips"] = tips_in_object(hand, run.hand_body.pinocchio_q(), world1)
            walls[phase] = time.perf_counter() - wall
            if phase == "squeeze" and decided_at_squeeze(run.record(), samples):
                break  # not the planned grasp: lift and hold cannot change the verdict
        if out_dir is not None:
            render_picture(run.client, Path(out_dir) / "grasp.png", run.object_pose()[:3, 3])
        result = verdict(run.record(), samples, peaks)
    finally:
        run.close()
    result.phases, result.phase_wall_times = phases, walls
    result.disturbances = peaks.disturbances(settings.disturbances)
    if "hold" not in phases:  # stopped after the squeeze: no disturbance ever acted
        for entry in result.disturbances:
            entry.update(max_relative_to_hand=None, max_relative_to_hand_deg=None)
    result.steps, result.simulated_time = run.step_count, run.time
    result.wall_time = time.perf_counter() - started
    result.settings = {
        "time_step": dt, "solver_iterations": settings.solver_iterations,
        "lift_height": settings.lift_height, "hold_time": settings.hold_time,
        "control": "position (close), torque J^T f + g + PD (squeeze, lift, hold)",
        "bandwidth": settings.bandwidth, "damping_ratio": settings.damping_ratio,
    }  # fmt: skip
    return result
