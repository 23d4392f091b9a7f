"""What a simulation takes and gives back: its settings, the grasp to execute, the result.

Plain data for :func:`executor.sim.run_loop.simulate`: the time step, phase
durations, gains and disturbances of the run (:class:`SimSettings`,
:class:`Disturbance`), the object and the hand's grasp
(:class:`GraspToExecute`), what the verdict reads of the run
(:class:`RunRecord`), the verdict with what happened on the way
(:class:`SimResult`), and the hold steps each disturbance acts in
(:func:`disturbance_steps`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from fcgrasp.errors import InputError

if TYPE_CHECKING:  # annotations only: plain data that loads no simulator, IK or mesh code
    import trimesh

    from executor.reaching.approach import Approach
    from executor.sim.object_body import MassProperties


@dataclass(frozen=True)
class Disturbance:
    """A force (N) and torque (N m) on the centre of mass, world frame, from ``start`` (s)
    for ``duration`` (s), which must be at least one time step (:func:`disturbance_steps`;
    the default 0 is refused)."""

    force: tuple[float, float, float] = (0.0, 0.0, 0.0)
    torque: tuple[float, float, float] = (0.0, 0.0, 0.0)
    start: float = 0.0
    duration: float = 0.0


@dataclass(frozen=True)
class SimSettings:
    """Time step (s), solver iterations, phase durations (s), gains and logs of the execution."""

    time_step: float = 1.0 / 2000.0
    solver_iterations: int = 100
    lift_height: float = 0.10
    hold_time: float = 2.0
    disturbances: tuple[Disturbance, ...] = ()
    settle_time: float = 0.2
    close_time: float = 0.4
    squeeze_time: float = 0.3
    lift_time: float = 1.0
    open_distance: float = 0.02
    approach_gap: float = 0.002
    bandwidth: float = 100.0
    damping_ratio: float = 1.0
    log_every: int = 10
    state_logs: bool = False
    """Also write PyBullet's own binary state logs (pybullet_robot.bin, pybullet_contacts.bin:
    every step, for PyBullet's log readers); off by default: without them the simulation
    takes 15 % less CPU time, and they are 4 MB a run (docs/execution.md, "Logs")."""


@dataclass(frozen=True, eq=False)
class GraspToExecute:
    """The object (object-frame mesh, mass properties, μ, world pose) and the hand's grasp.

    ``q`` is the IK configuration (Pinocchio order); ``forces`` (3, 3) the QP's
    forces of fingers 1, 2, 3 on the object and ``points`` (3, 3) the contacts,
    both in the object frame. ``convex_parts`` are the vertices (object frame) of the
    convex pieces the mesh was joined from, when it was
    (:attr:`fcgrasp.polyhedron.Polyhedron.convex_parts`): the collision shape.
    """

    mesh: trimesh.Trimesh
    properties: MassProperties
    mu: float
    pose: np.ndarray
    q: np.ndarray
    forces: np.ndarray
    points: np.ndarray
    normals: np.ndarray
    approach: Approach | None = None
    convex_parts: tuple[np.ndarray, ...] = ()


@dataclass(frozen=True, eq=False)
class RunRecord:
    """What the verdict (:mod:`executor.sim.verdict`) reads of a finished simulation.

    The grasp executed, the fingertip radius (m), the planned fingertip forces (3, 3) in
    the world frame, the hand links that touched the object (name -> first phase and
    largest normal force), the approach taken and the object's collision shape.
    """

    grasp: GraspToExecute
    tip_radius: float
    planned_world: np.ndarray
    touched: dict[str, dict]
    approach: Approach
    collision_shape: str


@dataclass
class SimResult:
    """Held or not, and what happened on the way (SI units, degrees where named _deg)."""

    held: bool
    reason: str | None
    placement: dict = field(default_factory=dict)
    phases: dict[str, dict] = field(default_factory=dict)
    touched_links: list[str] = field(default_factory=list)
    touched: dict[str, dict] = field(default_factory=dict)
    fingers: list[dict] = field(default_factory=list)
    approach: dict = field(default_factory=dict)
    disturbances: list[dict] = field(default_factory=list)
    collision_shape: str = "convex hull"
    steps: int = 0
    simulated_time: float = 0.0
    wall_time: float = 0.0
    phase_wall_times: dict[str, float] = field(default_factory=dict)
    settings: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return {
            "held": self.held,
            "reason": self.reason,
            "placement": self.placement,
            "phases": self.phases,
            "touched_links": self.touched_links,
            "touched": self.touched,
            "fingers": self.fingers,
            "approach": self.approach,
            "disturbances": self.disturbances,
            "collision_shape": self.collision_shape,
            "steps": self.steps,
            "simulated_time": self.simulated_time,
            "wall_time": self.wall_time,
            "phase_wall_times": self.phase_wall_times,
            "settings": self.settings,
        }


def steps_of(seconds: float, dt: float) -> int:
    """Whole time steps in ``seconds``: the nearest integer, halves rounded up (not to even).

    Within 1e-9 of a step a half counts as one (0.50025 / 0.0005 is 1000.4999999999999 in
    floating point), so that times which add up in seconds add up in steps.
    """
    return math.floor(seconds / dt + 0.5 + 1e-9)


def disturbance_steps(settings: SimSettings) -> list[tuple[int, int]]:
    """(first hold step, steps) of each disturbance: hold steps ``steps_of(start)`` up to
    ``steps_of(start + duration)`` (exclusive), cut at the hold's end.

    PyBullet clears external forces after every step, so a disturbance acts for
    a whole number of steps, each one pushing with the full force for dt: it
    cannot act for less than one. A window shorter than a step would be rounded
    to no step at all (the run then reports a disturbance that never acted) or
    stretched to one (more impulse than asked), so it is refused, as is one that
    starts after the hold's last step: :class:`InputError`. With ``duration`` at
    least one time step and ``start + duration <= hold_time`` (the scenario's
    rules) every disturbance gets at least one step inside the hold.
    """
    dt = settings.time_step
    hold = max(1, steps_of(settings.hold_time, dt))
    windows = []
    for k, d in enumerate(settings.disturbances):
        first = steps_of(d.start, dt)
        end = min(steps_of(d.start + d.duration, dt), hold)
        if d.start < 0 or end - first < 1:
            raise InputError(
                f"disturbance {k} (start {d.start:g} s, duration {d.duration:g} s): acts for no "
                f"whole time step ({dt:g} s) inside the hold (0 to {settings.hold_time:g} s)"
            )
        windows.append((first, end - first))
    return windows
