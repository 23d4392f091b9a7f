"""CPU time of each stage of an end-to-end run over random_urdfs objects, against a baseline.

``python benchmarks/bench_run_object.py --sample 40 --seed 7 --baseline DIR``

Each object of the sample (the same rule as ``bench_dataset.py --sample N --seed S``) runs
as ``fcgrasp batch --objects OBJ --mu MU`` runs it (:func:`executor.scenario.run.run_scenario`
of its object scenario), in one persistent worker process per tree (imports paid once, as
a batch's workers), the trees taking turns object by object (which goes first alternates).
A stage's time is CPU time (``time.process_time``) taken at the points where the run
takes its ``timing``: plan (loading included), reach (the force QP of every candidate
included), simulate; the object body's creation inside simulate (convex pieces, from
the decomposition cache when it has them) is its own column, so that a cold cache does
not read as simulation time. Then the outcomes and result.json of the two trees are
compared (timing keys dropped), and their log.jsonl byte for byte.

DIR is another checkout, e.g. ``mkdir DIR && git archive main executor fcgrasp hand_model
| tar -x -C DIR``. The estimate for the 1,000 objects on 2 workers is the sample's mean
CPU time an object x 1,000 / 2 (two busy cores, nothing else running).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from bench_dataset import dataset
from bench_run import compare

ROOT = Path(__file__).resolve().parents[1]
STAGES = ("plan", "reach", "simulate", "body")
WORKER = r"""
import json, sys, time, types, warnings
from pathlib import Path
sys.path.insert(0, sys.argv[1])
warnings.simplefilter("ignore")
import executor.scenario.run as run
import executor.sim.run_loop as run_loop
from executor.json_output import to_jsonable
from executor.scenario.batch_jobs import make_jobs, object_scenario
from fcgrasp.errors import FcgraspError

run.time = types.SimpleNamespace(perf_counter=time.process_time)  # its timing, in CPU s
body = [0.0]
create = run_loop.create_object_body
def timed_body(*args, **kwargs):
    started = time.process_time()
    try:
        return create(*args, **kwargs)
    finally:
        body[0] += time.process_time() - started
run_loop.create_object_body = timed_body
print(json.dumps({"ready": sys.argv[1]}), flush=True)
for line in sys.stdin:
    request = json.loads(line)
    body[0] = 0.0
    [job] = make_jobs([], [request["path"]], Path(request["out"]), mu=request["mu"])
    started = time.process_time()
    try:
        result = run.run_scenario(object_scenario(job), job.out).result
    except FcgraspError as error:
        result = {"held": False, "stage": "input", "reason": str(error)}
    except Exception as error:
        result = {"held": False, "stage": "error", "reason": f"{type(error).__name__}: {error}"}
    result = to_jsonable(result)  # as result.json has it
    timing = dict(result.get("timing", {}), body=body[0], cpu=time.process_time() - started)
    print(json.dumps({"result": result, "timing": timing}, default=str), flush=True)
"""


class Worker:
    """One tree's persistent worker process: a job a line on stdin, a result a line out."""

    def __init__(self, tree: Path) -> None:
        self.process = subprocess.Popen(
            [sys.executable, "-c", WORKER, str(tree)], stdin=subprocess.PIPE,
            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
        )  # fmt: skip
        self.process.stdout.readline()  # "ready": the imports are done

    def run(self, path: str, out: Path, mu: float) -> dict:
        self.process.stdin.write(json.dumps({"path": path, "out": str(out), "mu": mu}) + "\n")
        self.process.stdin.flush()
        return json.loads(self.process.stdout.readline())

    def close(self) -> None:
        self.process.stdin.close()
        self.process.wait()


def outcome(result: dict) -> str:
    """held, dropped, or the stage that stopped the run."""
    if result.get("stage") == "simulate":
        return "held" if result["held"] else "dropped"
    return result.get("stage", "?")


def stats(values: list[float]) -> str:
    return f"{statistics.mean(values):.2f} / {statistics.median(values):.2f}"


def main() -> None:
    from executor.cli.output import format_table

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sample", type=int, default=40)
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--mu", type=float, default=0.5)
    parser.add_argument("--baseline", type=Path, default=None, metavar="DIR",
                        help="another checkout, measured in the same run")  # fmt: skip
    parser.add_argument("--json", type=Path, default=None, help="write every row here too")
    args = parser.parse_args()
    paths = dataset()
    rng = np.random.default_rng(args.seed)
    paths = sorted(rng.choice(paths, size=min(args.sample, len(paths)), replace=False))
    trees = {"this tree": ROOT}
    if args.baseline is not None:
        trees = {"baseline": args.baseline.resolve(), **trees}
    load = os.getloadavg()[0]
    workers = {name: Worker(tree) for name, tree in trees.items()}
    rows: dict[str, list[dict]] = {name: [] for name in trees}
    logs_same = logs_both = 0  # objects whose run wrote a log.jsonl in both trees
    with tempfile.TemporaryDirectory() as scratch:
        for index, path in enumerate(paths):
            order = list(trees) if index % 2 == 0 else list(reversed(trees))
            logs = []
            for name in order:
                out = Path(scratch) / name.replace(" ", "_") / Path(path).stem
                rows[name].append(
                    {"object": Path(path).stem, **workers[name].run(path, out, args.mu)}
                )
                logs.append(out / Path(path).stem / "log.jsonl")  # make_jobs: OUT/<name>/
            if len(logs) == 2 and all(log.is_file() for log in logs):
                logs_both += 1
                logs_same += logs[0].read_bytes() == logs[1].read_bytes()
            print(f"[{index + 1}/{len(paths)}] {Path(path).stem}: "
                  + ", ".join(f"{n} {outcome(rows[n][-1]['result'])} "
                              f"{rows[n][-1]['timing']['cpu']:.1f} s" for n in order),
                  file=sys.stderr, flush=True)  # fmt: skip
    for worker in workers.values():
        worker.close()

    table = []
    for name in trees:
        timings = [row["timing"] for row in rows[name]]
        cpu = [t["cpu"] for t in timings]
        line = [name]
        for stage in STAGES:
            ran = [t[stage] for t in timings if ("simulate" if stage == "body" else stage) in t]
            line.append(f"{stats(ran)} ({len(ran)})" if ran else "-")
        sim = [t["simulate"] - t["body"] for t in timings if "simulate" in t]
        line += [stats(sim) if sim else "-", f"{stats(cpu)}", f"{sum(cpu):.0f}",
                 f"{statistics.mean(cpu) * 1000 / 2 / 60:.0f} min"]  # fmt: skip
        table.append(line)
    headers = ["tree", *(f"{s} mean / median s (runs)" for s in STAGES),
               "simulate less body", "whole run", "sum s", "1,000 on 2 workers"]  # fmt: skip
    print(f"{len(paths)} random_urdfs objects (--sample {args.sample} --seed {args.seed}), "
          f"mu {args.mu}; CPU seconds\n")  # fmt: skip
    print(format_table(headers, table))
    counts = {name: {} for name in trees}
    for name in trees:
        for row in rows[name]:
            key = outcome(row["result"])
            counts[name][key] = counts[name].get(key, 0) + 1
    print("\noutcomes: " + "; ".join(f"{n}: {dict(sorted(c.items()))}" for n, c in counts.items()))
    if args.baseline is not None:
        checks, same, identical = [], 0, 0
        for base, mine in zip(rows["baseline"], rows["this tree"], strict=True):
            a, b = base["result"], mine["result"]
            verdict = all(a.get(k) == b.get(k) for k in ("held", "stage", "reason"))
            largest, where, other = compare(a, b)
            same += verdict
            identical += largest == 0.0 and not other
            if not verdict or largest or other:
                checks.append([base["object"], "same" if verdict else "DIFFERENT",
                               f"{largest:.3g}", where, ", ".join(other[:6]) or "-"])  # fmt: skip
        print(
            f"\nheld, stage and reason the same in both trees: {same} of {len(paths)}; "
            f"result.json identical (timing dropped): {identical} of {len(paths)}; "
            f"log.jsonl byte-identical: {logs_same} of the {logs_both} simulated in both"
        )
        if checks:
            print(format_table(["object", "verdict", "largest |difference|", "at",
                                "other differences"], checks))  # fmt: skip
    print(f"\nload average (1 min): {load:.2f} before, {os.getloadavg()[0]:.2f} after")
    if args.json is not None:
        args.json.write_text(json.dumps(rows, indent=1) + "\n")


if __name__ == "__main__":
    main()
