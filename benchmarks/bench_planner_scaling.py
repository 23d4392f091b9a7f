"""How the heuristic's time grows with the faces: ``python benchmarks/bench_planner_scaling.py``.

The paper's method examines every triple of contactable faces (§3.1), then
runs the position test (§3.2) and the quality (§3.3) on each survivor, so its
time grows with the number of surviving sets: about the cube of the face
count on a round object. The objects are convex hulls of Fibonacci spheres
of 5 cm radius (2 n − 4 triangles, none coplanar, none lying flat on the
table, so all are contactable), μ = 0.5. The table gives the face count, the sets that pass §3.1 and
§3.2, the time of :func:`fcgrasp.planner.plan` (``top_k=1``, median of
``--repeats``), its time per §3.1 set, and, in the same run, the uniform
sampler's mean time to its first force-closure triple (``bench_planner``'s
baseline, ``--seeds`` seeds, at most ``MAX_SAMPLES`` draws each: ``>`` marks
a mean that is then a lower bound) and ``heur/samp``, the heuristic's time
over the sampler's (above 1: the sampler is faster).
"""

from __future__ import annotations

import argparse
import statistics
import time

from bench_orientation import sphere_polyhedron
from bench_planner import run_sampler

from fcgrasp.planner import plan

SPHERE_POINTS = (6, 9, 12, 18, 24)
MU = 0.5
MAX_SAMPLES = 100_000


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="heuristic runs per object")
    parser.add_argument("--seeds", type=int, default=20, help="sampler seeds per object")
    args = parser.parse_args()
    header = (
        f"{'faces':>5} {'§3.1 sets':>9} {'accepted':>8} {'heur (ms)':>10} {'µs/set':>7} "
        f"{'ε heur':>7} {'sampler (ms)':>12} {'heur/samp':>9}"
    )
    print(f"Fibonacci-sphere hulls, mu = {MU}; heuristic: median of {args.repeats}")
    print(header)
    print("-" * len(header))
    for points in SPHERE_POINTS:
        polyhedron = sphere_polyhedron(points)
        times, result = [], None
        for _ in range(args.repeats):
            start = time.perf_counter()
            result = plan(polyhedron, MU, top_k=1)
            times.append(time.perf_counter() - start)
        t_heur = statistics.median(times)
        runs = [run_sampler(polyhedron, MU, seed, 0.0, MAX_SAMPLES) for seed in range(args.seeds)]
        sampler = statistics.fmean(run.first_seconds for run in runs)
        mark = "" if all(run.found for run in runs) else ">"
        accepted = sum(face_set.accepted for face_set in result.face_sets)
        epsilon = result.grasps[0].closure.epsilon if result.grasps else float("nan")
        print(
            f"{len(polyhedron.faces):>5} {len(result.face_sets):>9} {accepted:>8} "
            f"{1e3 * t_heur:>10.1f} {1e6 * t_heur / max(len(result.face_sets), 1):>7.0f} "
            f"{epsilon:>7.4f} {mark + f'{1e3 * sampler:.1f}':>12} "
            f"{('<' if mark else '') + f'{t_heur / sampler:.3g}':>9}"
        )


if __name__ == "__main__":
    main()
