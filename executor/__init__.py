"""fcgrasp's executor: hand model, reachability (IK), force QP, simulation and the CLI.

One sub-package per stage, each taking the one before's output:
:mod:`executor.plans` (the plan reader) → :mod:`executor.hand` →
:mod:`executor.reaching` → :mod:`executor.forces` → :mod:`executor.sim` →
:mod:`executor.scenario`; :mod:`executor.cli` parses arguments and prints.
Depends on the planner package :mod:`fcgrasp`; the reverse never holds.

    hand = load_hand()
    chosen, tried = reach(hand, read_plan("plan.json"))

The public names (docs/api.md) are imported when first used: ``import executor``
loads neither Pinocchio nor PyBullet.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from fcgrasp.lazy import lazy_exports

if TYPE_CHECKING:
    from executor.forces.capacity import CapacityResult, grasp_capacity
    from executor.forces.capacity_plot import plot_capacity
    from executor.forces.from_plan import force_problem
    from executor.forces.problem import ForceProblem
    from executor.forces.solution import ForceSolution
    from executor.forces.solve import solve_forces
    from executor.forces.torques import grasp_torques
    from executor.hand.model import Hand, default_hand, load_hand
    from executor.plans.reader import Plan, PlannedGrasp, from_planner, parse_plan, read_plan
    from executor.reaching.reach import Report, reach, scene_for
    from executor.scenario.batch import run_batch
    from executor.scenario.file import Scenario, load_scenario
    from executor.scenario.run import RunOutcome, run_scenario
    from executor.sim.run_loop import simulate
    from executor.sim.types import GraspToExecute, SimResult, SimSettings

_LAZY = {
    "read_plan": "executor.plans.reader",
    "parse_plan": "executor.plans.reader",
    "from_planner": "executor.plans.reader",
    "Plan": "executor.plans.reader",
    "PlannedGrasp": "executor.plans.reader",
    "Hand": "executor.hand.model",
    "load_hand": "executor.hand.model",
    "default_hand": "executor.hand.model",
    "reach": "executor.reaching.reach",
    "scene_for": "executor.reaching.reach",
    "Report": "executor.reaching.reach",
    "ForceProblem": "executor.forces.problem",
    "force_problem": "executor.forces.from_plan",
    "solve_forces": "executor.forces.solve",
    "ForceSolution": "executor.forces.solution",
    "grasp_capacity": "executor.forces.capacity",
    "CapacityResult": "executor.forces.capacity",
    "plot_capacity": "executor.forces.capacity_plot",
    "grasp_torques": "executor.forces.torques",
    "simulate": "executor.sim.run_loop",
    "GraspToExecute": "executor.sim.types",
    "SimSettings": "executor.sim.types",
    "SimResult": "executor.sim.types",
    "Scenario": "executor.scenario.file",
    "load_scenario": "executor.scenario.file",
    "run_scenario": "executor.scenario.run",
    "RunOutcome": "executor.scenario.run",
    "run_batch": "executor.scenario.batch",
}

__all__ = [
    "CapacityResult",
    "ForceProblem",
    "ForceSolution",
    "GraspToExecute",
    "Hand",
    "Plan",
    "PlannedGrasp",
    "Report",
    "RunOutcome",
    "Scenario",
    "SimResult",
    "SimSettings",
    "default_hand",
    "force_problem",
    "from_planner",
    "grasp_capacity",
    "grasp_torques",
    "load_hand",
    "load_scenario",
    "parse_plan",
    "plot_capacity",
    "reach",
    "read_plan",
    "run_batch",
    "run_scenario",
    "scene_for",
    "simulate",
    "solve_forces",
]


__getattr__, __dir__ = lazy_exports(__name__, _LAZY)
