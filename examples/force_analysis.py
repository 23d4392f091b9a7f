"""Force-distribution analysis of a planned grasp: fingertip forces and capacity.

    python examples/force_analysis.py [PICTURE.png]   (default: a file in a temporary directory)

Sweeps the object's mass and a disturbance force's direction, solves the force QP for
each, and draws the largest fingertip normal force against the mass, one curve per
direction, next to the grasp's capacity (the largest force it resists) per direction.
"""

import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no window
import matplotlib.pyplot as plt
import numpy as np

from executor import force_problem, from_planner, grasp_capacity, solve_forces
from fcgrasp import load_polyhedron, plan

ROOT = Path(__file__).resolve().parents[1]
out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp()) / "forces.png"

polyhedron = load_polyhedron(ROOT / "scenarios" / "objects" / "cube.stl")
planned = from_planner(plan(polyhedron, 0.5, top_k=1), scale=1.0)

masses = np.linspace(0.05, 0.5, 6)  # kg
directions = {"+x": [1, 0, 0], "-y": [0, -1, 0], "+z": [0, 0, 1]}
push = 0.3  # N, the disturbance force along each direction

figure, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
for label, direction in directions.items():
    wrench = [*(push * np.array(direction, dtype=float)), 0.0, 0.0, 0.0]
    largest = []
    for mass in masses:
        # The plan's grasp 0 with its mu and centre of mass; gravity along the support face.
        problem = force_problem(planned, mass=float(mass), external_wrench=wrench, f_max=20.0)
        solution = solve_forces(problem)
        largest.append(max(f.f_normal for f in solution.fingers) if solution.ok else np.nan)
    left.plot(masses, largest, marker="o", label=f"push {push} N along {label}")
    print(f"{label}: largest normal force up to {np.nanmax(largest):.2f} N ({masses[-1]:.2f} kg)")

# Capacity: along each of 32 directions, the largest extra force the grasp resists.
capacity = grasp_capacity(force_problem(planned, mass=0.1), directions=32)
angles = np.arctan2(capacity.directions[:, 1], capacity.directions[:, 0])
right.scatter(np.degrees(angles), capacity.force, c=capacity.directions[:, 2], cmap="coolwarm")
print(f"capacity over 32 directions: min force {capacity.min_force:.3g} N")

left.set(xlabel="mass [kg]", ylabel="largest normal force [N]", title="fingertip forces")
left.legend()
right.set(xlabel="direction azimuth [deg]", ylabel="force capacity [N]", title="capacity (0.1 kg)")
figure.tight_layout()
figure.savefig(out)
print(f"picture: {out}")
