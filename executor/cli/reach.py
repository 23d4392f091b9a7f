"""``fcgrasp reach PLAN.json``: the first planned grasp the hand can reach, with its configuration.

Reads the output of ``fcgrasp plan --json``, places the object in the world
(``--object-pose``, default: resting on the plan's support face, lowest point
on the table z = 0), tries the grasps in rank order (each as planned, then with fingers 1
and 2 swapped) and reports the first reachable one: wrist pose, joint values,
per-finger error and pad angle. Exit 0 when one is reachable, 1 when none is
(each attempt's reason is listed) or the plan has none, 2 on bad input.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from executor.cli.output import format_table, print_json
from executor.plans.object_pose import check_pose_values


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "reach", help="find a reachable planned grasp for the hand", description=__doc__
    )
    parser.add_argument("plan", type=Path, help="JSON output of fcgrasp plan")
    parser.add_argument(
        "--object-pose",
        nargs=6,
        type=float,
        metavar=("X", "Y", "Z", "ROLL", "PITCH", "YAW"),
        default=None,
        help="object pose in the world (m, rad); default: on the plan's support face at z = 0",
    )
    parser.add_argument("--json", action="store_true", help="print JSON (schema 1)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from executor.hand.model import default_hand
    from executor.plans.reader import read_plan
    from executor.reaching.reach import reach_at, scene_for
    from executor.reaching.report import document

    pose = args.object_pose
    if pose is not None:
        pose = list(check_pose_values(pose, "--object-pose"))
    plan = read_plan(args.plan)
    hand = default_hand()
    placed, scene = scene_for(plan, pose)
    chosen, tried = reach_at(hand, plan, placed, scene)
    doc = document(hand, chosen, tried, placed, plan.reason)
    if args.json:
        print_json(doc)
    elif not plan.grasps:  # as check and forces say it, without an empty table
        print(f"no grasp: {doc['reason']}")
    else:
        rows = [
            [
                r.grasp_index,
                "yes" if r.fingers_swapped else "no",
                "yes" if r.reachable else "no",
                r.iterations,
                f"{r.seconds * 1e3:.1f}",
                r.reason or "",
            ]
            for r in tried
        ]
        print(format_table(["grasp", "swapped", "reachable", "iterations", "ms", "reason"], rows))
        if chosen is not None:
            print(
                f"\ngrasp {chosen.grasp_index}: wrist xyz {doc['wrist_pose']['xyz']} "
                f"quat_xyzw {doc['wrist_pose']['quat_xyzw']}"
            )
            print(
                format_table(
                    ["joint", "rad", "deg"],
                    [[k, v, math.degrees(v)] for k, v in doc["joints"].items()],
                )
            )
            print(
                format_table(
                    ["finger", "error_mm", "pad_angle_deg"],
                    [[f["finger"], f["error_mm"], f["pad_angle_deg"]] for f in doc["fingers"]],
                )
            )
        else:
            print(f"\nunreachable: {doc['reason']}")
    return 0 if chosen is not None else 1
