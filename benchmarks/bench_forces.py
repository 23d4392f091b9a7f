"""Median solve time of the fingertip-force QP: OSQP with set-up reuse, OSQP and daqp via qpsolvers.

The cube grasp of tests/executor/test_forces.py (antipodal pair + thumb,
0.2 kg, mu 0.5) under 300 seeded random external wrenches: the situation of
an executor that re-solves the same contacts as the load changes. For each
way in it prints the median and 90th percentile of

- "call": the whole public call (bounds, solver, result objects), and
- "solver": the part spent in the solver (ForceSolution.solve_time;
  OSQP.update + solve for the reused set-up, set-up + solve otherwise).

Run: ``python benchmarks/bench_forces.py [--loads N]``. Target: < 1 ms per
solve with OSQP.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from executor.cli.output import format_table
from executor.forces.problem import ForceProblem
from executor.forces.solve import OsqpForceSolver, solve_forces

A = 0.05
POINTS = np.array([[-A, 0.0, 0.0], [A, 0.0, 0.0], [0.0, -A, 0.0]])
NORMALS = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


def problems(count: int) -> list[ForceProblem]:
    """The cube grasp under ``count`` random (seeded) external wrenches."""
    rng = np.random.default_rng(0)
    base = ForceProblem(POINTS, NORMALS, 0.5, np.zeros(3), 0.2, f_max=40.0)
    return [
        base.replace(
            external_wrench=np.concatenate([rng.normal(size=3), rng.normal(scale=0.02, size=3)])
        )
        for _ in range(count)
    ]


def measure(solve, cases: list[ForceProblem]) -> tuple[np.ndarray, np.ndarray, int]:
    """Wall time of each call, solver time of each, and how many were optimal."""
    solve(cases[0])  # first call pays one-off imports and library initialisation
    calls, solver_times, optimal = [], [], 0
    for problem in cases:
        start = time.perf_counter()
        solution = solve(problem)
        calls.append(time.perf_counter() - start)
        solver_times.append(solution.solve_time)
        optimal += solution.ok
    return np.array(calls), np.array(solver_times), optimal


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--loads", type=int, default=300, help="number of random loads")
    args = parser.parse_args()
    cases = problems(args.loads)
    reused = OsqpForceSolver()
    ways = [
        ("OSQP, set-up reused (OsqpForceSolver)", reused.solve),
        ("OSQP via qpsolvers (solve_forces)", lambda p: solve_forces(p, "osqp")),
        ("daqp via qpsolvers (solve_forces)", lambda p: solve_forces(p, "daqp")),
    ]
    rows = []
    for name, solve in ways:
        calls, solver_times, optimal = measure(solve, cases)
        rows.append(
            [
                name,
                f"{np.median(calls) * 1e3:.3f}",
                f"{np.percentile(calls, 90) * 1e3:.3f}",
                f"{np.median(solver_times) * 1e3:.3f}",
                f"{optimal}/{len(cases)}",
            ]
        )
    headers = ["solver", "call median [ms]", "call p90 [ms]", "solver median [ms]", "optimal"]
    print(f"fingertip-force QP, cube grasp, {len(cases)} random loads")
    print(format_table(headers, rows))
    print(f"OSQP set-ups with reuse: {reused.setups} for {len(cases) + 1} solves")


if __name__ == "__main__":
    main()
