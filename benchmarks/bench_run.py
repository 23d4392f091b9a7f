"""Wall time of a run, of each stage and simulated phase: ``python benchmarks/bench_run.py``.

Runs each scenario given (default: the box) ``--repeat`` times into a temporary
directory and prints one table row per run: stage times (plan, reach, forces,
simulate), the simulated phases' wall times, steps, and the simulated/wall
ratio of the simulation; then per scenario the median total against the
target (a whole run under 5 s), and the machine's load average (other work on
the machine inflates every number).
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TARGET = 5.0
"""s, the issue's target for a whole run."""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", nargs="*", type=Path, default=[ROOT / "scenarios/box.toml"])
    parser.add_argument("--repeat", type=int, default=1, help="runs per scenario (default 1)")
    args = parser.parse_args()

    from executor.cli.output import format_table
    from executor.scenario.file import load_scenario
    from executor.scenario.run import run_scenario

    rows, totals = [], {}
    load_before = os.getloadavg()[0]
    for path in [p for p in args.scenarios for _ in range(max(1, args.repeat))]:
        scenario = load_scenario(path)
        with tempfile.TemporaryDirectory() as out:
            started = time.perf_counter()
            outcome = run_scenario(scenario, out)
            total = time.perf_counter() - started
        totals.setdefault(scenario.name, []).append(total)
        result, timing = outcome.result, outcome.result["timing"]
        phases = result.get("phase_wall_times", {})
        simulated = result.get("simulated_time", 0.0)
        rows.append([
            scenario.name, "held" if outcome.held else "not held", total,
            *(timing.get(k, 0.0) for k in ("plan", "reach", "forces", "simulate")),
            *(phases.get(k, 0.0) for k in ("settle", "close", "squeeze", "lift", "hold")),
            result.get("steps", 0), simulated / timing["simulate"] if "simulate" in timing else 0,
        ])  # fmt: skip
    headers = ["scenario", "result", "total s", "plan s", "reach s", "forces s", "simulate s"]
    headers += ["settle s", "close s", "squeeze s", "lift s", "hold s", "steps", "sim/wall"]
    print(format_table(headers, rows))
    for name, values in totals.items():
        median = statistics.median(values)
        verdict = "under" if median < TARGET else "over"
        runs = f"{len(values)} run(s)"
        print(f"{name}: median total {median:.3f} s over {runs}, {verdict} {TARGET:g} s")
    print(f"load average (1 min): {load_before:.2f} before, {os.getloadavg()[0]:.2f} after")


if __name__ == "__main__":
    main()
