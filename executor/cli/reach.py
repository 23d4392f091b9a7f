"""``fcgrasp reach PLAN.json``: the first planned grasp the hand can reach, with its configuration.

Reads the output of ``fcgrasp plan --json``, places the object in the world
(``--object-pose``, default: on the table z = 0), tries the grasps in rank order
and reports the first reachable one: wrist pose, joint values, per-finger
error and pad angle. Exit 0 when one is reachable, 1 when none is (each
grasp's reason is listed), 2 on bad input.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from executor.cli.common import read_json
from executor.cli.output import format_table, print_json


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
        help="object pose in the world (m, rad); default: lowest point on the table z = 0",
    )
    parser.add_argument("--json", action="store_true", help="print JSON (schema 1)")
    parser.set_defaults(run=run)


def _summary(report) -> dict:
    if report.errors is None:
        return {"iterations": 0, "seconds": report.seconds}
    return {
        "max_error_mm": float(report.errors.max() * 1e3),
        "pad_angles_deg": [math.degrees(a) for a in report.pad_angles],
        "joint_margins_deg": {k: math.degrees(v) for k, v in report.joint_margins.items()},
        "collisions": [c.as_dict() for c in report.collisions],
        "iterations": report.iterations,
        "seconds": report.seconds,
        "start": report.start,
    }


def document(hand, chosen, tried) -> dict:
    """The reach JSON document (schema 1, world frame, metres) of docs/hand.md."""
    out = {
        "reachable": chosen is not None,
        "grasp_index": None,
        "reason": None,
        "wrist_pose": None,
        "joints": {},
        "fingers": [],
        "collisions": [],
        "tried": [
            {
                "grasp_index": r.grasp_index,
                "reachable": r.reachable,
                "reason": r.reason,
                "report": _summary(r),
            }
            for r in tried
        ],
    }
    if chosen is None:
        out["reason"] = (
            "no grasp in the plan" if not tried else f"none of the {len(tried)} grasps is reachable"
        )
        return out
    wrist = hand.wrist_pose(chosen.q)
    xyzquat = [float(v) for v in hand.configuration(wrist)[:7]]
    out.update(
        grasp_index=chosen.grasp_index,
        wrist_pose={"xyz": xyzquat[:3], "quat_xyzw": xyzquat[3:]},
        joints=hand.joint_values(chosen.q),
        fingers=[
            {
                "finger": i + 1,
                "target": chosen.targets.centres[i],
                "tip": chosen.tips[i],
                "error_mm": float(chosen.errors[i] * 1e3),
                "pad_angle_deg": math.degrees(chosen.pad_angles[i]),
            }
            for i in range(3)
        ],
        collisions=[c.as_dict() for c in chosen.collisions],
        report=_summary(chosen),
    )
    return out


def run(args: argparse.Namespace) -> int:
    from executor.hand import default_hand
    from executor.reach import parse_plan, reach_plan

    plan = parse_plan(read_json(args.plan), base=args.plan.parent)
    hand = default_hand()
    chosen, tried = reach_plan(hand, plan, args.object_pose)
    if args.json:
        print_json(document(hand, chosen, tried))
    else:
        rows = [
            [
                r.grasp_index,
                "yes" if r.reachable else "no",
                r.iterations,
                f"{r.seconds * 1e3:.1f}",
                r.reason or "",
            ]
            for r in tried
        ]
        print(format_table(["grasp", "reachable", "iterations", "ms", "reason"], rows))
        if chosen is not None:
            doc = document(hand, chosen, tried)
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
    return 0 if chosen is not None else 1
