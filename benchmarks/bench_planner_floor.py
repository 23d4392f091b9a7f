"""How fast §3.2 + §3.3 could be at best: ``python benchmarks/bench_planner_floor.py``.

Issue 17 asks for §3.2 + §3.3 in at most 30 µs per face set on average over
the shipped objects. This benchmark measures two lower bounds on that time,
each on the work the planner actually does, so that a target out of reach is
shown to be, not guessed:

- ``kernel floor``: every call of the convex-polygon kernel's two leaves,
  :func:`fcgrasp.convex.clip` (which ``clip_band``, ``intersect`` and ``inset``
  reduce to) and :func:`fcgrasp.convex.hull`, recorded with its arguments
  during the object's §3.2 + §3.3 (a fresh polyhedron, after one warm-up plan),
  then replayed alone: their CPU time per set, with no other work of a set
  counted. Any implementation that keeps the scalar kernel costs more.
- ``batched floor``: the same clips made B at a time with NumPy
  (``bench_batched_clip.batched_clip``, bit for bit the scalar clip), B the
  object's number of sets, one batched call per clip of a set: the CPU time
  per set of those batched calls alone, on random polygons of the same size.
  Vectorising across sets (while keeping the clips) costs more than that.

``numpy call`` is the CPU time of one small NumPy ufunc call (``np.add`` of two
arrays of B floats): a set's whole 30 µs budget is that many calls divided
into B sets. The last lines give the paper example's stages that come
before or after every set, against the 3 ms plan target: the contactable
faces (:func:`fcgrasp.contactable.contactable_polyhedron` on a freshly loaded
polyhedron, less the load), §3.1, and the closure test of its grasp. CPU
time (``time.process_time``), best of ``--repeats``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np
from bench_batched_clip import batched_clip, random_polygons
from bench_orientation import sphere_polyhedron

from fcgrasp import convex, orientation
from fcgrasp.closure import check_force_closure
from fcgrasp.contactable import contactable_polyhedron
from fcgrasp.loading import load_polyhedron
from fcgrasp.planner import DEFAULT_SECURITY_DISTANCE, plan, rank
from fcgrasp.selection import HALF_SPACE_TOLERANCE, object_size, select_face_sets
from fcgrasp.tolerances import Tolerances

OBJECTS = Path(__file__).resolve().parents[1] / "scenarios" / "objects"
FORMATS = (".stl", ".obj", ".ply", ".off")
PER_SET_TARGET_US = 30.0


def recorded_calls(polyhedron, mu: float):
    """The sets, and the (function, arguments) of every clip and hull of §3.1-§3.3."""
    calls = []
    originals = {name: getattr(convex, name) for name in ("clip", "hull")}

    def recorder(name):
        original = originals[name]

        def record(points, *rest):
            args = (list(points), *rest)  # hull may take a generator: keep its points
            calls.append((original, args))
            return original(*args)

        return record

    for name in originals:
        setattr(convex, name, recorder(name))
    try:
        sets = select_face_sets(polyhedron, mu)
        tol = Tolerances.for_size(object_size(polyhedron))
        rank(sets, polyhedron, mu, DEFAULT_SECURITY_DISTANCE, tol)
    finally:
        for name, original in originals.items():
            setattr(convex, name, original)
    return sets, calls


def best(function, repeats: int) -> float:
    """The least CPU time of ``repeats`` calls of ``function``."""
    times = []
    for _ in range(repeats):
        start = time.process_time()
        function()
        times.append(time.process_time() - start)
    return min(times)


def replay(calls) -> None:
    for function, args in calls:
        function(*args)


def batched_clip_seconds(batch: int, repeats: int) -> float:
    """CPU time of one batched clip of ``batch`` polygons (random, 3-8 vertices)."""
    polygons, lines = random_polygons(np.random.default_rng(batch), batch)
    width = max(len(p) for p in polygons)
    xy = np.zeros((batch, width, 2))
    for row, polygon in enumerate(polygons):
        xy[row, : len(polygon)] = polygon
    count = np.array([len(p) for p in polygons])

    def twenty():
        for _ in range(20):
            batched_clip(xy, count, lines)

    return best(twenty, repeats) / 20


def numpy_call_seconds(batch: int, repeats: int) -> float:
    a, b, out = np.ones(batch), np.ones(batch), np.empty(batch)

    def thousand():
        for _ in range(1000):
            np.add(a, b, out=out)

    return best(thousand, repeats) / 1000


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="timed runs (best)")
    args = parser.parse_args()
    plan(load_polyhedron(OBJECTS / "paper_example.obj"), 0.36)  # warm-up: lazy imports
    cases = [
        (path.stem, load_polyhedron(path), 0.36 if path.stem == "paper_example" else 0.5)
        for path in sorted(p for p in OBJECTS.iterdir() if p.suffix in FORMATS)
    ]
    cases += [(f"sphere {2 * n - 4}", sphere_polyhedron(n), 0.5) for n in (12, 24)]
    header = (
        f"{'object':<18}{'sets':>6}{'clips/set':>10}{'hulls/set':>10}{'kernel floor':>13}"
        f"{'batched floor':>14}{'numpy call':>11}"
    )
    print("CPU time per §3.1 set (µs), best of runs; floors: the clips and hulls alone")
    print(header)
    print("-" * len(header))
    floors = {"kernel": [], "batched": []}
    for name, polyhedron, mu in cases:
        sets, calls = recorded_calls(polyhedron, mu)
        count = max(len(sets), 1)
        clips = sum(function is convex.clip for function, _ in calls)
        hulls = len(calls) - clips
        kernel = best(lambda calls=calls: replay(calls), args.repeats) / count
        batched = (clips / count) * batched_clip_seconds(count, args.repeats) / count
        numpy_call = numpy_call_seconds(count, args.repeats)
        if not name.startswith("sphere"):
            floors["kernel"].append(kernel)
            floors["batched"].append(batched)
        print(
            f"{name:<18}{len(sets):>6}{clips / count:>10.1f}{hulls / count:>10.1f}"
            f"{1e6 * kernel:>13.1f}{1e6 * batched:>14.1f}{1e6 * numpy_call:>11.2f}"
        )
    kernel, batched = (statistics.fmean(floors[k]) for k in ("kernel", "batched"))
    print(
        f"{'mean, shipped':<18}{'':>26}{1e6 * kernel:>13.1f}{1e6 * batched:>14.1f}"
        f"   target <= {PER_SET_TARGET_US:g}"
    )

    paper = load_polyhedron(OBJECTS / "paper_example.obj")
    faces, size = paper.contactable_faces, object_size(paper)

    def orientation_stage():
        front = orientation.in_front_matrix(faces, HALF_SPACE_TOLERANCE * size)
        orientation.select_by_orientation(faces, 0.36, front)

    def contactable_stage():
        contactable_polyhedron(load_polyhedron(OBJECTS / "paper_example.obj"), 0.005, 0.0)

    def load_only():
        load_polyhedron(OBJECTS / "paper_example.obj")

    grasp = plan(paper, 0.36).grasps[0]
    closure_args = (grasp.points, grasp.normals, 0.36, paper.center_of_mass, paper.torque_scale)
    t_orientation = best(orientation_stage, args.repeats)
    t_closure = best(lambda: check_force_closure(*closure_args), args.repeats)
    t_contactable = best(contactable_stage, args.repeats) - best(load_only, args.repeats)
    total = t_contactable + t_orientation + t_closure
    print(f"paper example: contactable faces {1e3 * t_contactable:.2f} ms, ", end="")
    print(f"§3.1 {1e3 * t_orientation:.2f} ms, closure test {1e3 * t_closure:.2f} ms:")
    print(f"  together {1e3 * total:.2f} ms of the 3 ms plan target, before any set's §3.2")


if __name__ == "__main__":
    main()
