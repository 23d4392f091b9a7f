"""Wall time of a run, of each stage and simulated phase: ``python benchmarks/bench_run.py``.

Runs each scenario given (default: the box) into a temporary directory and
prints one table: stage times (plan, reach, forces, simulate), the simulated
phases' wall times, steps, and the simulated/wall ratio of the simulation.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", nargs="*", type=Path, default=[ROOT / "scenarios/box.toml"])
    args = parser.parse_args()

    from executor.cli.output import format_table
    from executor.run import run_scenario
    from executor.scenario import load_scenario

    rows = []
    for path in args.scenarios:
        scenario = load_scenario(path)
        with tempfile.TemporaryDirectory() as out:
            started = time.perf_counter()
            outcome = run_scenario(scenario, out)
            total = time.perf_counter() - started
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


if __name__ == "__main__":
    main()
