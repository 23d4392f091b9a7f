"""Check the reachability of a plan's grasps with the object at several poses.

    python examples/reach_poses.py [POSES]      (default: 3 poses of the shipped cube)

Each pose turns the cube about the vertical and moves it on the table; the hand's wrist is
free, so the answer changes only when a grasp needs the palm under the table.
"""

import math
import sys
from pathlib import Path

from executor import from_planner, load_hand, reach
from fcgrasp import load_polyhedron, plan

ROOT = Path(__file__).resolve().parents[1]
count = int(sys.argv[1]) if len(sys.argv) > 1 else 3

# Plan the cube (the run does the same), then view the plan as the executor takes it:
# mesh checked once, grasps in rank order.
polyhedron = load_polyhedron(ROOT / "scenarios" / "objects" / "cube.stl")
planned = from_planner(plan(polyhedron, 0.5, top_k=2), scale=1.0)
hand = load_hand()  # the shipped three-finger hand (Pinocchio model of its URDF)

lowest = float(polyhedron.vertices[:, 2].min())
for k in range(count):
    yaw = k * math.pi / 4
    # X Y Z ROLL PITCH YAW (m, rad): the cube standing on the table z = 0.
    pose = [0.05 * k, 0.0, -lowest, 0.0, 0.0, yaw]
    chosen, tried = reach(hand, planned, pose)
    if chosen is None:
        print(f"yaw {math.degrees(yaw):3.0f} deg: unreachable ({tried[-1].reason})")
        continue
    swapped = " (fingers 1 and 2 swapped)" if chosen.fingers_swapped else ""
    print(
        f"yaw {math.degrees(yaw):3.0f} deg: grasp {chosen.grasp_index}{swapped} reachable, "
        f"worst fingertip error {chosen.errors.max() * 1e3:.2f} mm, "
        f"{len(tried)} candidate(s) tried"
    )
