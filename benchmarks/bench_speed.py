"""The planner's speed targets of issue 17, now and before: ``python benchmarks/bench_speed.py``.

Each figure is CPU time (``time.process_time``) measured in a child process
that imports ``fcgrasp`` from a source tree: this checkout, and with
``--before DIR`` also a tree holding an older ``fcgrasp/`` package (for
example ``git archive <commit> fcgrasp | tar -x -C DIR``). The children run
alternately (before, now, before, now, ...) so that the machine's load weighs
on both alike, and the table gives the median of ``--repeats`` children each:

- ``§3.2+§3.3 µs/set``: for each shipped object (μ = 0.5, the paper's example
  0.36), the time of :func:`fcgrasp.selection.select_face_sets` less its §3.1
  part (:func:`fcgrasp.orientation.in_front_matrix` and
  :func:`~fcgrasp.orientation.select_by_orientation`), plus
  :func:`fcgrasp.planner.rank`, over the sets that pass §3.1; on a freshly
  loaded polyhedron with the face caches cleared (a plan's first run on it,
  after one warm-up plan that pays the lazy imports). The
  target is the mean over the objects: at most 30 µs;
- ``paper plan``: :func:`fcgrasp.planner.plan` of the paper's example
  (μ = 0.36, ``top_k=1``, the closure test included), fresh polyhedron;
  target at most 3 ms; ``closure`` is its one closure test alone;
- ``sphere N``: the plan of the scaling series' Fibonacci-sphere hulls
  (``bench_planner_scaling``), with the exponent of a least-squares fit of
  log time on log faces; target at most 0.3 s at 44 faces;
- ``import``: CPU time of ``import fcgrasp.planner`` and of ``import
  fcgrasp.loading`` in a fresh interpreter (the interpreter's own start-up
  excluded).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
OBJECTS = HERE.parent / "scenarios" / "objects"
FORMATS = (".stl", ".obj", ".ply", ".off")
SPHERES = (6, 9, 12, 18, 24)
PER_SET_TARGET_US, PAPER_TARGET_MS, SPHERE_TARGET_S = 30.0, 3.0, 0.3


def measure() -> dict:
    """One child's figures (imports fcgrasp from its PYTHONPATH)."""
    start = time.process_time()
    import fcgrasp.planner  # noqa: F401

    import_planner = time.process_time() - start
    sys.path.insert(0, str(HERE))
    from bench_orientation import sphere_polyhedron

    from fcgrasp import orientation
    from fcgrasp.closure import check_force_closure
    from fcgrasp.frames import face_polygon, face_rings
    from fcgrasp.loading import load_polyhedron
    from fcgrasp.planner import DEFAULT_SECURITY_DISTANCE, plan, rank
    from fcgrasp.selection import object_size, select_face_sets
    from fcgrasp.tolerances import Tolerances

    def fresh(path):
        polyhedron = load_polyhedron(path)
        face_polygon.cache_clear()
        face_rings.cache_clear()
        return polyhedron

    plan(load_polyhedron(OBJECTS / "paper_example.obj"), 0.36)  # warm up: lazy imports
    per_set = {}
    for path in sorted(p for p in OBJECTS.iterdir() if p.suffix in FORMATS):
        mu = 0.36 if path.stem == "paper_example" else 0.5
        polyhedron = fresh(path)
        faces = polyhedron.contactable_faces
        size = object_size(polyhedron)
        start = time.process_time()
        front = orientation.in_front_matrix(faces, 1e-7 * size)
        orientation.select_by_orientation(faces, mu, front)
        t_orientation = time.process_time() - start
        start = time.process_time()
        sets = select_face_sets(polyhedron, mu)
        t_select = time.process_time() - start
        start = time.process_time()
        rank(sets, polyhedron, mu, DEFAULT_SECURITY_DISTANCE, Tolerances.for_size(size))
        t_rank = time.process_time() - start
        per_set[path.stem] = (t_select - t_orientation + t_rank) / max(len(sets), 1)

    paper = fresh(OBJECTS / "paper_example.obj")
    start = time.process_time()
    result = plan(paper, 0.36, top_k=1)
    t_paper = time.process_time() - start
    grasp = result.grasps[0]
    start = time.process_time()
    check_force_closure(grasp.points, grasp.normals, 0.36, paper.center_of_mass, paper.torque_scale)
    t_closure = time.process_time() - start

    spheres = {}
    for points in SPHERES:
        polyhedron = sphere_polyhedron(points)
        start = time.process_time()
        plan(polyhedron, 0.5, top_k=1)
        spheres[len(polyhedron.faces)] = time.process_time() - start
    return {
        "import_planner": import_planner,
        "per_set": per_set,
        "paper": t_paper,
        "closure": t_closure,
        "spheres": spheres,
    }


def import_seconds(tree: Path, module: str) -> float:
    """CPU seconds of importing one module in a fresh interpreter."""
    code = f"import time; t = time.process_time(); import {module}; print(time.process_time() - t)"
    return float(_run(tree, ["-c", code]))


def _run(tree: Path, arguments: list[str]) -> str:
    env = dict(os.environ, PYTHONPATH=str(tree))
    done = subprocess.run(
        [sys.executable, *arguments], env=env, cwd=tree, capture_output=True, text=True
    )
    if done.returncode:
        raise SystemExit(f"child failed in {tree}:\n{done.stderr}")
    return done.stdout.strip().splitlines()[-1]


def exponent(times: dict) -> float:
    """The slope of log time on log faces (least squares)."""
    xs = [math.log(int(faces)) for faces in times]
    ys = [math.log(seconds) for seconds in times.values()]
    mx, my = statistics.fmean(xs), statistics.fmean(ys)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys, strict=True)) / sum(
        (x - mx) ** 2 for x in xs
    )


def median_of(runs: list[dict]) -> dict:
    """The element-wise median of the children's figures."""
    first = runs[0]
    return {
        key: (
            {k: statistics.median(run[key][k] for run in runs) for k in first[key]}
            if isinstance(first[key], dict)
            else statistics.median(run[key] for run in runs)
        )
        for key in first
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--before", type=Path, help="a tree with the older fcgrasp package")
    parser.add_argument("--repeats", type=int, default=3, help="children per tree (median)")
    parser.add_argument("--measure", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.measure:
        print(json.dumps(measure()))
        return
    trees = {"now": HERE.parent}
    if args.before:
        trees = {"before": args.before.resolve(), **trees}
    runs = {name: [] for name in trees}
    imports = {name: {"planner": [], "loading": []} for name in trees}
    for _ in range(args.repeats):
        for name, tree in trees.items():
            runs[name].append(json.loads(_run(tree, [__file__, "--measure"])))
            for module in imports[name]:
                imports[name][module].append(import_seconds(tree, f"fcgrasp.{module}"))
    results = {name: median_of(found) for name, found in runs.items()}
    names = list(trees)
    print(f"CPU time, median of {args.repeats} child processes per tree; trees: " + ", ".join(
        f"{name} = {tree}" for name, tree in trees.items()))  # fmt: skip
    header = f"{'figure':<34}" + "".join(f"{name:>12}" for name in names)
    header += f"{'ratio':>8}" * (len(names) > 1) + f"{'target':>12}"
    print(header)
    print("-" * len(header))

    def row(label, values, unit, scale, target=""):
        cells = "".join(f"{scale * v:>12.3g}" for v in values)
        ratio = f"{values[0] / values[-1]:>7.1f}x" if len(values) > 1 else ""
        print(f"{label + f' ({unit})':<34}{cells}{ratio}{target:>12}")

    for stem in results[names[0]]["per_set"]:
        row(f"§3.2+§3.3 {stem}", [results[n]["per_set"][stem] for n in names], "µs/set", 1e6)
    means = [statistics.fmean(results[n]["per_set"].values()) for n in names]
    row("§3.2+§3.3 mean over objects", means, "µs/set", 1e6, f"<= {PER_SET_TARGET_US:g}")
    row("paper example plan", [results[n]["paper"] for n in names], "ms", 1e3,
        f"<= {PAPER_TARGET_MS:g}")  # fmt: skip
    row("  of which its closure test", [results[n]["closure"] for n in names], "ms", 1e3)
    for faces in results[names[0]]["spheres"]:
        target = f"<= {SPHERE_TARGET_S:g}" if int(faces) == 44 else ""
        row(f"sphere, {faces} faces, plan", [results[n]["spheres"][faces] for n in names], "s", 1,
            target)  # fmt: skip
    slopes = [exponent(results[n]["spheres"]) for n in names]
    print(f"{'fitted exponent (time ~ faces^k)':<34}" + "".join(f"{k:>12.2f}" for k in slopes))
    for module in ("planner", "loading"):
        values = [statistics.median(imports[n][module]) for n in names]
        row(f"import fcgrasp.{module}", values, "s", 1)


if __name__ == "__main__":
    main()
