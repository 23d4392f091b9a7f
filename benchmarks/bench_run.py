"""Wall time of a run, of each stage and simulated phase: ``python benchmarks/bench_run.py``.

Runs each scenario given (default: the box) ``--repeat`` times into a temporary
directory and prints one table row per run: stage times (plan, reach, forces,
simulate), the simulated phases' wall times, steps, and the simulated/wall
ratio of the simulation; then per scenario the median total against the
target (a whole run under 5 s), and the machine's load average (other work on
the machine inflates every number).

``--process`` measures whole ``fcgrasp run`` processes instead (CPU time, imports
and exit included: issue 17's target, 2 s for the paper example), and with
``--baseline DIR`` the same runs of another checkout, alternating with this one's;
then it compares each scenario's result.json between the two trees (timing keys
dropped): held, reason, and the largest difference of any number in it; and whether
their log.jsonl are byte-identical.

    python benchmarks/bench_run.py --process --baseline /tmp/base-exec scenarios/*.toml

``--state-logs`` runs each scenario in process with PyBullet's binary state logs off and
on (``execution.state_logs``), alternating, ``--repeat`` times each: the simulate stage's
CPU time (at the run's own timing points), the .bin files' size, and whether result.json
(timing dropped) and log.jsonl are the same both ways.

    python benchmarks/bench_run.py --state-logs --repeat 3 scenarios/*.toml

``--floor`` prints what no change to the run's own code can go below for each scenario
(default: the paper example), at the time step and phases the evidence fixed
(docs/execution.md): a fresh process that only imports the libraries a run cannot do
without (:data:`RUN_LIBRARIES`, with the console script's deferrals), the CPU time spent
inside PyBullet's ``stepSimulation`` during an in-process run (at the run's 100 solver
iterations, and at 20, the fewest that kept every verdict) and inside the joint control's
PyBullet calls (:data:`CONTROL_CALLS`); their sum against the whole ``fcgrasp run``
process and the 2 s target, with the run's own plan and reach beside it. ``--repeat`` runs
of each, medians.

    python benchmarks/bench_run.py --floor --repeat 5
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import statistics
import sys
import tempfile
import time
import types
from pathlib import Path

from bench_startup import DEFERRALS, child_cpu, process_cpu, trees_of

ROOT = Path(__file__).resolve().parents[1]
TARGET = 5.0
"""s, the issue's target for a whole run."""
PROCESS_TARGET = 2.0
"""CPU s, issue 17's target for a whole ``fcgrasp run`` process of the paper example."""
TIMING_KEYS = {"timing", "wall_time", "phase_wall_times"}
RUN_LIBRARIES = DEFERRALS + (
    "import numpy, shapely.geometry, shapely.ops, scipy.spatial, scipy.sparse.csgraph, trimesh\n"
    "import pybullet, pinocchio, daqp, qpsolvers, osqp\n"
)
"""A process that imports what a run cannot do without, deferred as the console script defers:
the mesh (trimesh, SciPy's graphs), the plan's ε (Qhull), the regions (shapely), the hand and
its IK (Pinocchio with coal, daqp), the forces' QP (qpsolvers, OSQP) and the physics
(PyBullet). Matplotlib and the picture's PNG writer are left out: outputs, not needs."""


def numbers(document, path: str = ""):
    """(path, value) of every leaf of a JSON document but its timing keys."""
    if isinstance(document, dict):
        for key, value in document.items():
            if key not in TIMING_KEYS:
                yield from numbers(value, f"{path}.{key}")
    elif isinstance(document, list):
        for index, value in enumerate(document):
            yield from numbers(value, f"{path}[{index}]")
    else:
        yield path, document


def compare(a: dict, b: dict) -> tuple[float, str, list[str]]:
    """Largest difference of a number in two result.json documents, where, and the paths
    whose values differ otherwise (strings, booleans, missing)."""
    left, right = dict(numbers(a)), dict(numbers(b))
    largest, where, other = 0.0, "-", []
    for path in sorted(left.keys() | right.keys()):
        x, y = left.get(path), right.get(path)
        numeric = all(isinstance(v, int | float) and not isinstance(v, bool) for v in (x, y))
        if numeric and abs(x - y) > largest:
            largest, where = abs(x - y), path
        elif not numeric and x != y:
            other.append(path)
    return largest, where, other


def process_table(scenarios: list[Path], baseline: Path | None, repeat: int) -> None:
    """Whole ``fcgrasp run`` processes: median CPU per tree, and the results compared."""
    from executor.cli.output import format_table

    trees = trees_of(baseline)
    rows, checks = [], []
    with tempfile.TemporaryDirectory() as scratch:
        for scenario in scenarios:
            samples = {name: [] for name in trees}
            results = {}
            for _ in range(repeat):
                for name, tree in trees.items():
                    out = Path(scratch) / name / scenario.stem
                    seconds, code = process_cpu(tree, ["run", str(scenario), "--out", str(out)],
                                                ROOT)  # fmt: skip
                    samples[name].append(seconds)
                    result = json.loads((out / "result.json").read_text())
                    results[name] = (code, result)
            cpu = {name: statistics.median(samples[name]) for name in trees}
            mine = results["this tree"]
            row = [scenario.stem, mine[0], mine[1]["held"], *(f"{cpu[n]:.2f}" for n in trees)]
            if baseline is not None:
                row.append(f"{cpu['baseline'] / cpu['this tree']:.2f}x")
                base = results["baseline"]
                largest, where, other = compare(base[1], mine[1])
                same = base[0] == mine[0] and base[1]["held"] == mine[1]["held"]
                same = same and base[1].get("reason") == mine[1].get("reason")
                logs = [Path(scratch) / name / scenario.stem / "log.jsonl" for name in trees]
                log = "-"  # no log.jsonl: the run stopped before the simulation
                if all(f.is_file() for f in logs):
                    same_log = logs[0].read_bytes() == logs[1].read_bytes()
                    log = "identical" if same_log else "DIFFERENT"
                checks.append([scenario.stem, "same" if same else "DIFFERENT",
                               f"{largest:.3g}", where, ", ".join(other) or "-", log])  # fmt: skip
            rows.append(row)
    headers = ["scenario", "exit", "held", *(f"{name} CPU s" for name in trees)]
    print(format_table(headers + (["speed-up"] if baseline is not None else []), rows))
    if checks:
        print("\nresult.json, baseline against this tree (timing keys dropped):")
        print(format_table(["scenario", "exit/held/reason", "largest |difference|", "at",
                            "other differences", "log.jsonl"], checks))  # fmt: skip
    print(f"\nmedians of {repeat} processes each; target for paper_example: "
          f"{PROCESS_TARGET:g} s of CPU")  # fmt: skip


def state_logs_table(scenarios: list[Path], repeat: int) -> None:
    """In process: each scenario with PyBullet's state logs off and on, alternating."""
    import executor.scenario.run as run
    from executor.cli.output import format_table
    from executor.json_output import to_jsonable
    from executor.scenario.file import load_scenario

    run.time = types.SimpleNamespace(perf_counter=time.process_time)  # its timing, in CPU s
    rows, totals = [], {False: 0.0, True: 0.0}
    for path in scenarios:
        scenario = load_scenario(path)
        cpu, size, outputs = {False: [], True: []}, 0, {}
        for k in range(repeat):
            for logs in (False, True) if k % 2 == 0 else (True, False):
                settings = dataclasses.replace(scenario.settings, state_logs=logs)
                variant = dataclasses.replace(scenario, settings=settings)
                with tempfile.TemporaryDirectory() as out:
                    outcome = run.run_scenario(variant, out)
                    if logs:
                        size = sum(f.stat().st_size for f in Path(out).glob("*.bin"))
                    log = Path(out) / "log.jsonl"
                    document = to_jsonable(outcome.result)  # as result.json has it
                    outputs[logs] = (document, log.read_bytes() if log.is_file() else None)
                cpu[logs].append(outcome.result["timing"].get("simulate", 0.0))
        off, on = (statistics.median(cpu[logs]) for logs in (False, True))
        totals[False], totals[True] = totals[False] + sum(cpu[False]), totals[True] + sum(cpu[True])
        largest, _, other = compare(outputs[False][0], outputs[True][0])
        same = largest == 0.0 and not other and outputs[False][1] == outputs[True][1]
        rows.append([path.stem, outputs[False][0]["held"], f"{off:.3f}", f"{on:.3f}",
                     f"{off / on:.3f}" if on else "-", f"{size / 1e6:.2f}",
                     "identical" if same else "DIFFERENT"])  # fmt: skip
    print(format_table(["scenario", "held", "simulate CPU s, logs off", "logs on", "off / on",
                        ".bin MB", "result.json and log.jsonl"], rows))  # fmt: skip
    ratio = totals[False] / max(totals[True], 1e-9)
    print(f"\nmedians of {repeat} runs each way; all runs: {totals[False]:.2f} s off, "
          f"{totals[True]:.2f} s on, off / on {ratio:.3f}")  # fmt: skip


CONTROL_CALLS = ("getJointStates", "setJointMotorControlArray")
"""The PyBullet calls of the joint control, made every step: read the joints, set the torques."""


def floor_run(scenario, iterations: int) -> dict:
    """One in-process run of the scenario at ``iterations`` solver iterations: CPU seconds of
    its plan and reach stages, inside ``stepSimulation``, inside :data:`CONTROL_CALLS`; steps,
    held."""
    import pybullet

    import executor.scenario.run as run

    spent = {"steps": 0.0, "control": 0.0}
    originals = {name: getattr(pybullet, name) for name in ("stepSimulation", *CONTROL_CALLS)}

    def timed(name: str, key: str):
        call = originals[name]

        def wrapper(*args, **kwargs):
            started = time.process_time()
            value = call(*args, **kwargs)
            spent[key] += time.process_time() - started
            return value

        return wrapper

    pybullet.stepSimulation = timed("stepSimulation", "steps")
    for name in CONTROL_CALLS:
        setattr(pybullet, name, timed(name, "control"))
    clock, run.time = run.time, types.SimpleNamespace(perf_counter=time.process_time)
    settings = dataclasses.replace(scenario.settings, solver_iterations=iterations)
    try:
        with tempfile.TemporaryDirectory() as out:
            outcome = run.run_scenario(dataclasses.replace(scenario, settings=settings), out)
    finally:
        run.time = clock
        for name, call in originals.items():
            setattr(pybullet, name, call)
    timing = outcome.result["timing"]
    spent["plan and reach"] = timing["plan"] + timing["reach"]
    return {**spent, "count": outcome.result.get("steps", 0), "held": outcome.held}


def floor_table(scenarios: list[Path], repeat: int) -> None:
    """Per scenario: the import and physics floors, their sum, the project's own plan and reach,
    the whole process."""
    from executor.cli.output import format_table
    from executor.scenario.file import load_scenario

    imports = [child_cpu([sys.executable, "-c", RUN_LIBRARIES], ROOT) for _ in range(repeat)]
    if any(code != 0 for _, code in imports):
        raise SystemExit("the import-only process failed")
    imported = statistics.median(seconds for seconds, _ in imports)
    rows = []
    for path in scenarios:
        scenario = load_scenario(path)
        floor_run(scenario, 100)  # warm-up: the project's own modules load on first use
        runs = {100: [], 20: []}
        whole = []
        for k in range(repeat):
            for iterations in (100, 20) if k % 2 == 0 else (20, 100):
                runs[iterations].append(floor_run(scenario, iterations))
            with tempfile.TemporaryDirectory() as out:
                whole.append(process_cpu(ROOT, ["run", str(path), "--out", out], ROOT)[0])

        medians = {
            (iterations, key): statistics.median(one[key] for one in runs[iterations])
            for iterations in runs
            for key in ("plan and reach", "steps", "control")
        }
        floor = imported + medians[100, "steps"] + medians[100, "control"]
        held = [one["held"] for one in runs[100] + runs[20]]
        result = "held" if all(held) else f"held {sum(held)} of {len(held)}"
        rows.append([path.stem, runs[100][0]["count"], result,
                     f"{imported:.3f}", f"{medians[100, 'steps']:.3f}",
                     f"{medians[100, 'control']:.3f}", f"{floor:.3f}",
                     f"{medians[20, 'steps']:.3f}", f"{medians[100, 'plan and reach']:.3f}",
                     f"{statistics.median(whole):.3f}", f"{PROCESS_TARGET:g}"])  # fmt: skip
    print(format_table(["scenario", "steps", "result", "imports s", "steps s", "control calls s",
                        "floor s", "steps s (20 it.)", "plan and reach s", "whole process s",
                        "target s"], rows))  # fmt: skip
    print(
        f"\nCPU seconds, medians of {repeat}. imports: a process importing RUN_LIBRARIES; "
        "plan and reach: those stages of an in-process run; steps: inside stepSimulation, at "
        "100 solver iterations (and at 20); control calls: inside getJointStates and "
        "setJointMotorControlArray; floor: imports + steps + control calls (the project's own "
        "work, such as plan and reach, comes on top)"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", nargs="*", type=Path, help="default: the box")
    parser.add_argument("--repeat", type=int, default=1, help="runs per scenario (default 1)")
    parser.add_argument(
        "--process",
        action="store_true",
        help="whole fcgrasp run processes (CPU time), not stages in process",
    )
    parser.add_argument(
        "--baseline",
        type=Path,
        default=None,
        metavar="DIR",
        help="with --process: another checkout, measured in the same run",
    )
    parser.add_argument(
        "--state-logs",
        action="store_true",
        help="in process, each scenario with PyBullet's state logs off and on",
    )
    parser.add_argument(
        "--floor",
        action="store_true",
        help="the imports' and PyBullet's steps' CPU floor of a run (default: the paper example)",
    )
    args = parser.parse_args()
    if args.floor:
        load = os.getloadavg()[0]
        scenarios = args.scenarios or [ROOT / "scenarios/paper_example.toml"]
        floor_table([p.resolve() for p in scenarios], max(1, args.repeat))
        print(f"load average (1 min): {load:.2f} before, {os.getloadavg()[0]:.2f} after")
        return
    args.scenarios = args.scenarios or [ROOT / "scenarios/box.toml"]
    if args.state_logs:
        load = os.getloadavg()[0]
        state_logs_table([p.resolve() for p in args.scenarios], max(1, args.repeat))
        print(f"load average (1 min): {load:.2f} before, {os.getloadavg()[0]:.2f} after")
        return
    if args.process:
        load = os.getloadavg()[0]
        process_table([p.resolve() for p in args.scenarios], args.baseline, args.repeat)
        print(f"load average (1 min): {load:.2f} before, {os.getloadavg()[0]:.2f} after")
        return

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
