"""``fcgrasp run SCENARIO.toml --out DIR``: plan, reach, balance and execute a grasp in PyBullet.

Writes DIR/plan.json, reach.json, forces.json, result.json, log.jsonl, grasp.png
and (``execution.state_logs``) PyBullet's state logs. Exit 0 when the object is held, 1 when it
is dropped or a stage answers no (no grasp, unreachable, no forces), with the
reason; a line "note: ..." each for what the run did differently from the plain
stages (the object rested on other faces than ``fcgrasp plan`` takes, grasps skipped
before the one executed); 2 on a bad scenario (one line naming the key); 3 when the force QP's
solvers fail on a problem that has forces (an internal failure).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "run", help="execute a scenario in PyBullet (plan -> reach -> forces -> simulate)",
        description=__doc__,
    )  # fmt: skip
    parser.add_argument("scenario", type=Path, help="scenario file (TOML, docs/scenarios.md)")
    parser.add_argument("--out", type=Path, required=True, metavar="DIR", help="output directory")
    parser.set_defaults(run=run)


def summary_line(name: str, outcome) -> str:
    """One line: held/dropped, the reason, the run's numbers."""
    result = outcome.result
    if outcome.held:
        from executor.sim.verdict import HELD_ANGLE, HELD_DISTANCE

        phases = result["phases"]
        hold = phases["hold"]
        rise = hold["object_xyz_end"][2] - result["object_pose"][2][3]  # from its resting pose
        # The peak against the held limits, so that a grasp near them (8.3 of 10 deg) shows.
        moved = max(phases[p]["max_relative_to_hand"] for p in ("lift", "hold"))
        turned = max(phases[p]["max_relative_to_hand_deg"] for p in ("lift", "hold"))
        return (
            f"{name}: held (grasp {result['grasp']['index']}, object moved up to "
            f"{moved * 1e3:.2f} mm and {turned:.1f} deg in the hand during lift and hold, "
            f"limits {HELD_DISTANCE * 1e3:g} mm, {math.degrees(HELD_ANGLE):g} deg; "
            f"{rise * 1e3:.0f} mm above where it rested at the end; run "
            f"{result['timing']['total']:.2f} s)"
        )
    return f"{name}: {outcome.reason}"


def run(args: argparse.Namespace) -> int:
    from executor.scenario.file import load_scenario
    from executor.scenario.run import run_scenario

    scenario = load_scenario(args.scenario)
    outcome = run_scenario(scenario, args.out)
    print(summary_line(scenario.name, outcome))
    for note in outcome.result.get("notes", []):
        print(f"note: {note}")
    print(f"files in {args.out}")
    return outcome.code
