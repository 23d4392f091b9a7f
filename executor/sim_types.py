"""What a simulation takes and gives back: its settings, the grasp to execute, the result.

Plain data for :func:`executor.simulation.simulate`: the time step, phase
durations, gains and disturbances of the run (:class:`SimSettings`,
:class:`Disturbance`), the object and the hand's grasp
(:class:`GraspToExecute`), and the verdict with what happened on the way
(:class:`SimResult`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # annotations only: plain data that loads no simulator, IK or mesh code
    import trimesh

    from executor.approach import Approach
    from executor.sim_object import MassProperties


@dataclass(frozen=True)
class Disturbance:
    """A force (N) and torque (N m) on the centre of mass, world frame, from ``start`` (s)."""

    force: tuple[float, float, float] = (0.0, 0.0, 0.0)
    torque: tuple[float, float, float] = (0.0, 0.0, 0.0)
    start: float = 0.0
    duration: float = 0.0


@dataclass(frozen=True)
class SimSettings:
    """Time step (s), solver iterations, phase durations (s) and gains of the execution."""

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


@dataclass(frozen=True, eq=False)
class GraspToExecute:
    """The object (object-frame mesh, mass properties, μ, world pose) and the hand's grasp.

    ``q`` is the IK configuration (Pinocchio order); ``forces`` (3, 3) the QP's
    forces of fingers 1, 2, 3 on the object and ``points`` (3, 3) the contacts,
    both in the object frame.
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


@dataclass
class SimResult:
    """Held or not, and what happened on the way (SI units, degrees where named _deg)."""

    held: bool
    reason: str | None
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
