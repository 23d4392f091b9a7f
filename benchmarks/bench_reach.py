"""Reach on scaled shipped objects, with and without the pre-IK fingertip rule:
``python benchmarks/bench_reach.py``.

Each case plans a shipped mesh at a scale (``fcgrasp plan --scale S --mu MU
--top 5``, in memory) and runs reach on it, the object resting on its support
face or moved along and turned about the vertical ("@x,y,yaw"), twice in the
same process: first as before (:func:`executor.hand.collision.forced_collisions`
replaced by one that finds nothing, so every candidate that passes the span and
palm checks goes to the IK), then as shipped. A row gives the verdict, the
candidates tried (grasps x finger orders), how many of them ran the IK and its
iterations, and the process time of each; "same answer" says whether the
verdict, the chosen grasp, its finger order and its configuration (bit for bit)
agree. Process time is what to read on a loaded machine.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from unittest import mock

import numpy as np
import pinocchio as pin

ROOT = Path(__file__).resolve().parents[1]
OBJECTS = ROOT / "scenarios" / "objects"

CASES = [
    ("cube.stl", 0.3, None),
    ("cube.stl", 0.3, (0.3, -0.2, 1.0)),
    ("box.obj", 0.3, None),
    ("paper_example.obj", 0.5, None),
    ("l_extrusion.obj", 0.3, None),
    ("wedge.off", 0.5, None),
    ("cube.stl", 1.0, None),
    ("box.obj", 1.5, (-0.45, 0.6, -2.5)),
    ("cube.stl", 2.0, None),
]
"""(mesh, scale, None or an (x, y, yaw) move of its resting pose on the table)."""
MU = {"paper_example.obj": 0.36}
"""The scenarios' friction coefficients (0.5 otherwise)."""


def _case(mesh: str, scale: float, move):
    """The plan of a scaled mesh and the object pose values for reach (None: resting)."""
    from executor.plans.reader import from_planner
    from executor.reaching.reach import scene_for
    from fcgrasp.loading import load_polyhedron
    from fcgrasp.planner import plan

    polyhedron = load_polyhedron(OBJECTS / mesh, scale=scale)
    planned = from_planner(plan(polyhedron, MU.get(mesh, 0.5), top_k=5), scale)
    if move is None:
        return planned, None
    rest, _ = scene_for(planned, None)
    x, y, yaw = move
    pose = pin.SE3(pin.rpy.rpyToMatrix(0.0, 0.0, yaw), np.array([x, y, 0.0])) * rest
    return planned, [*pose.translation, *pin.rpy.matrixToRpy(pose.rotation)]


def _reach(hand, planned, values) -> tuple:
    from executor.reaching.reach import reach

    began = time.process_time()
    chosen, tried = reach(hand, planned, values)
    return chosen, tried, time.process_time() - began


def _answer(chosen) -> tuple:
    if chosen is None:
        return (None,)
    return chosen.grasp_index, chosen.fingers_swapped, chosen.q.tobytes()


def run() -> list[list]:
    from executor.hand.model import default_hand

    hand = default_hand()
    rows = []
    for mesh, scale, move in CASES:
        planned, values = _case(mesh, scale, move)
        with mock.patch("executor.reaching.reach.forced_collisions", lambda *args: []):
            before = _reach(hand, planned, values)
        after = _reach(hand, planned, values)
        name = f"{Path(mesh).stem} x{scale:g}" + ("" if move is None else "@{},{},{}".format(*move))
        iks = [sum(r.iterations > 0 for r in result[1]) for result in (before, after)]
        iterations = [sum(r.iterations for r in result[1]) for result in (before, after)]
        rows.append(
            [
                name,
                "reachable" if after[0] is not None else "unreachable",
                len(after[1]),
                f"{iks[0]} -> {iks[1]}",
                f"{iterations[0]} -> {iterations[1]}",
                f"{before[2]:.2f}",
                f"{after[2]:.2f}",
                f"{before[2] / max(after[2], 1e-9):.1f}x",
                "yes" if _answer(before[0]) == _answer(after[0]) else "NO",
            ]
        )
    return rows


def main() -> None:
    from executor.cli.output import format_table

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.parse_args()
    header = [
        "case",
        "verdict",
        "candidates",
        "IK runs",
        "IK iterations",
        "before CPU s",
        "now CPU s",
        "speed-up",
        "same answer",
    ]
    print(format_table(header, run()))


if __name__ == "__main__":
    main()
