"""IK time per grasp and success rate over the shipped objects: ``python benchmarks/bench_ik.py``.

The grasps are the hand-made plans of ``tests/executor/reaching/test_reach_plans.py``
(one to two per shipped object), each tried with the object turned about the
vertical by several yaw angles (and moved on the table), so that the wrist
has to find a new pose each time. Three IK settings are compared in the same
run: one start only, the default (up to 5 starts, stop at the first feasible
converged one) and all 5 starts always ("exhaustive"). Time is the wall time
of ``solve_grasp_ik`` (collision checks included), per grasp; the CPU column
(process time of the whole assessment) is what to read on a loaded machine.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "executor" / "reaching"))

from test_reach_plans import GRASPS, OBJECTS, plan_document  # noqa: E402

from executor.cli.output import format_table  # noqa: E402
from executor.hand.model import default_hand  # noqa: E402
from executor.plans.reader import parse_plan  # noqa: E402
from executor.reaching.ik import IKOptions  # noqa: E402
from executor.reaching.reach import assess, scene_for  # noqa: E402

SETTINGS = {
    "1 start": IKOptions(starts=1),
    "default (<=5, first feasible)": IKOptions(),
    "5 starts, exhaustive": IKOptions(exhaustive=True),
}


def run(yaws: int) -> list[list]:
    hand = default_hand()
    cases = []
    for name, grasps in GRASPS.items():
        plan = parse_plan(plan_document(OBJECTS / name, grasps))
        for k in range(yaws):
            yaw = 2 * np.pi * k / yaws
            pose_values = [0.05 * np.cos(yaw), 0.05 * np.sin(yaw), 0.0, 0.0, 0.0, yaw]
            pose, scene = scene_for(plan, pose_values)
            cases.extend((name, grasp, pose, scene) for grasp in plan.grasps)
    assess(hand, cases[0][1], cases[0][2], cases[0][3])  # warm-up (imports, caches)
    rows = []
    for label, options in SETTINGS.items():
        times, cpu, ok, per_object = [], [], 0, {}
        for name, grasp, pose, scene in cases:
            began = time.process_time()
            report = assess(hand, grasp, pose, scene, options)
            cpu.append((time.process_time() - began) * 1e3)
            times.append(report.seconds * 1e3)
            ok += report.reachable
            per_object.setdefault(name, []).append(report.reachable)
        worst = min(per_object, key=lambda n: np.mean(per_object[n]))
        rows.append(
            [
                label,
                len(cases),
                f"{100 * ok / len(cases):.0f}%",
                f"{np.median(times):.1f}",
                f"{np.median(cpu):.1f}",
                f"{np.mean(times):.1f}",
                f"{np.max(times):.1f}",
                f"{worst} {100 * np.mean(per_object[worst]):.0f}%",
            ]
        )
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--yaws", type=int, default=8, help="object yaw angles per grasp")
    args = parser.parse_args()
    rows = run(args.yaws)
    print(
        format_table(
            [
                "IK setting",
                "grasps",
                "reachable",
                "median ms",
                "median CPU ms",
                "mean ms",
                "max ms",
                "worst object",
            ],
            rows,
        )
    )


if __name__ == "__main__":
    main()
