"""Which planned grasp a run executes: the first that is reachable and has forces and torques.

The candidates are :func:`executor.reaching.reach.candidates`: each grasp as planned,
then with fingers 1 and 2 swapped, then the next grasp. For each, in that order:

1. contacts too low for the fingertip to clear the table at the run's pose are
   skipped (the planner keeps contacts that high itself, measured along the run's
   up; this catches a plan made for another pose, docs/execution.md);
2. the force QP (cheap, and independent of the hand's joints): infeasible forces skip
   the candidate, so a grasp the hand cannot hold never costs an IK solve;
3. reach and approach (:func:`reach_one`);
4. the joint torques τ = Jᵀf within the effort limits.

The first candidate through all four is executed; every one skipped before it is
recorded with its stage and reason (result.json ``skipped``). A force solver that
fails on a feasible problem (exit 3) stops the choice: that is an internal failure,
not an answer about the grasp.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np


@dataclass
class Choice:
    """The chosen candidate (``report`` None when there is none) and what was tried.

    ``tried``: every reach report, for reach.json (a reached grasp whose torques exceed
    the limits is marked unreachable with that reason). ``skipped``: each candidate
    passed over, ``{"grasp", "fingers_swapped", "stage", "reason"}``. ``solution``: the
    chosen one's forces, else the first infeasible solution (for forces.json).
    ``stop``: (stage, reason, exit code) when nothing is executed.
    """

    report: object | None = None
    grasp: object | None = None
    approach: object | None = None
    problem: object | None = None
    solution: object | None = None
    torques: object | None = None
    tried: list = field(default_factory=list)
    skipped: list[dict] = field(default_factory=list)
    stop: tuple[str, str, int] | None = None


def low_contact(grasp, pose: np.ndarray, lowest: float, tip_radius: float) -> str | None:
    """Why a grasp's contact is out of a fingertip's reach at world pose T_WO ``pose``
    (its fingertip sphere would meet the table: the contact is lower than
    :func:`fcgrasp.contactable.tip_clear_height` above the object's lowest point
    ``lowest``), or None."""
    from fcgrasp.contactable import tip_clear_height

    heights = np.asarray(grasp.points) @ pose[2, :3] + pose[2, 3] - lowest
    outward_up = -np.asarray(grasp.normals) @ pose[2, :3]
    for k, (height, dot) in enumerate(zip(heights, outward_up, strict=True)):
        needed = tip_clear_height(tip_radius, float(dot))
        if height < needed - 1e-9:
            return (
                f"contact {k + 1} is {height * 1e3:.3g} mm above the table at the run's pose, "
                f"lower than its fingertip (radius {tip_radius * 1e3:.3g} mm) needs to clear "
                f"the table ({needed * 1e3:.3g} mm)"
            )
    return None


def label(entry: dict) -> str:
    """ "grasp 2" or "grasp 2 swapped"."""
    return f"grasp {entry['grasp']}{' swapped' if entry['fingers_swapped'] else ''}"


def choose(
    hand,
    plan,
    pose_values,
    settings,
    make_problem,
    tip_radius: float,
    lowest: float,
    loads: np.ndarray | None = None,
) -> Choice:
    """The first candidate of ``plan`` (a reader Plan) that passes the four checks.

    ``make_problem(grasp)`` is the candidate's ForceProblem; ``tip_radius`` (m) the
    hand's fingertip radius; ``lowest`` the object's lowest world z at the run's pose.
    ``loads`` ((J, 6), object frame): the expected loads the squeeze is chosen for
    (:func:`executor.forces.expected_loads.squeeze_for_loads`) where the forces and the
    torque limits allow; else the least squeeze.
    """  # fmt: skip
    from executor.forces.expected_loads import squeeze_for_loads
    from executor.forces.solve import solve_forces
    from executor.forces.torques import grasp_torques
    from executor.reaching.reach import candidates, scene_for

    pose, scene = scene_for(plan, pose_values)
    transform = pose.homogeneous
    choice = Choice()
    for grasp in candidates(plan):
        entry = {"grasp": grasp.index, "fingers_swapped": grasp.fingers_swapped}
        low = low_contact(grasp, transform, lowest, tip_radius)
        if low is not None:
            choice.skipped.append({**entry, "stage": "plan", "reason": low})
            continue
        problem = make_problem(grasp)
        solution = solve_forces(problem)
        if not solution.ok:
            reason = f"forces {solution.status}: {solution.reason}"
            if choice.solution is None:
                choice.solution = solution
            if solution.exit_code != 1:  # the solvers failed on a feasible problem
                choice.stop = ("forces", reason, solution.exit_code)
                return choice
            choice.skipped.append({**entry, "stage": "forces", "reason": reason})
            continue
        report, approach = reach_one(hand, grasp, pose, scene, settings)
        if not report.reachable:
            choice.tried.append(report)
            choice.skipped.append({**entry, "stage": "reach", "reason": report.reason})
            continue
        loaded = None if loads is None else squeeze_for_loads(
            problem, loads, solution.margin_used
        )  # fmt: skip
        if loaded is not None:
            torques = grasp_torques(hand, report.q, loaded, pose)
            if torques.within_limits:
                solution = loaded
        torques = grasp_torques(hand, report.q, solution, pose)
        if not torques.within_limits:
            reason = f"infeasible: joint {torques.worst_joint} needs more than its effort limit"
            choice.tried.append(replace(report, reachable=False, reason=reason))
            choice.skipped.append({**entry, "stage": "torques", "reason": reason})
            continue
        choice.tried.append(report)
        choice.report, choice.grasp, choice.approach = report, grasp, approach
        choice.problem, choice.solution, choice.torques = problem, solution, torques
        return choice
    choice.stop = stop_reason(choice.skipped)
    return choice


def stop_reason(skipped: list[dict]) -> tuple[str, str, int]:
    """(stage, reason, exit code 1) when every candidate was skipped.

    Only reach (and low contacts) said no: "unreachable: ..." with every candidate's
    reason, as before. Otherwise the first forces or torques reason, with how many other
    candidates were skipped (all of them in result.json).
    """
    if all(entry["stage"] in ("plan", "reach") for entry in skipped):
        reasons = "; ".join(f"{label(entry)}: {entry['reason']}" for entry in skipped)
        return "reach", f"unreachable: {reasons}", 1
    first = next(entry for entry in skipped if entry["stage"] in ("forces", "torques"))
    others = len(skipped) - 1
    tail = (
        f" ({label(first)}; {others} other grasp order{'s' if others != 1 else ''} skipped "
        "too, result.json 'skipped')"
        if others
        else ""
    )
    return "forces", f"{first['reason']}{tail}", 1


def reach_one(hand, grasp, pose, scene, settings=None):
    """The reach report of one candidate and, with ``settings`` (SimSettings), its approach.

    A reachable grasp must also be approachable: every finger can open at least
    ``settings.approach_gap`` out of its contact along a collision-free path
    (executor/reaching/approach.py); one that cannot is reported unreachable with that
    reason. Returns (report, approach or None).
    """
    from executor.reaching.approach import retract
    from executor.reaching.reach import assess

    report = assess(hand, grasp, pose, scene)
    approach = None
    if report.reachable and settings is not None:
        approach = retract(
            hand, report.q, grasp.normals @ pose.rotation.T, settings.open_distance,
            settings.approach_gap, scene,
        )  # fmt: skip
        if not approach.ok:
            report = replace(report, reachable=False, reason=approach.reason)
    return report, approach
