"""The heuristic planner against a uniform-sampling planner: ``python benchmarks/bench_planner.py``.

The baseline samples contact triples as sampling grasp planners do: three
points drawn independently and uniformly by area over the contactable faces
(support faces excluded), each triple checked by the same independent
closure test as the heuristic's grasps (:func:`fcgrasp.closure.check_force_closure`,
same μ, cone edges m and torque scale ρ), one triple at a time, seeded.

For every shipped object (``scenarios/objects/*.stl|obj|ply|off``, μ = 0.5;
the paper's example ``paper_example.obj`` at μ = 0.36), the table gives:

- ``heur (ms)``: :func:`fcgrasp.planner.plan` with ``top_k=1`` on a freshly
  loaded polyhedron (face caches cleared), median of ``--repeats`` runs
  and of one more run after each sampler seed (interleaved, so that the
  machine's changing load affects both sides of the ratio alike);
- ``ε heur``: the ε of its verified grasp;
- ``samp mean (ms)``: the sampler's expected time to its first force-closure
  triple, the mean over ``--seeds`` seeds with its standard error, then the
  median and the mean number of samples drawn. The sampler is a Las Vegas
  algorithm (its time is geometric in the number of draws), so its cost to
  a user is the mean; the median of a geometric count is only about ln 2 of
  its mean. A seed that finds none within ``--max-samples`` counts as that
  cap's time, and the figure is then a lower bound, marked ``>``;
- ``ε samp @10x``: the best ε the sampler finds within 10 times the
  heuristic's time (median over seeds, 0 when none found), and how many
  seeds found any;
- ``ratio``: the sampler's mean time / the heuristic's time (target: at least 10),
  and the same with the sampler's median;
- ``closure (ms)``: one closure test on the heuristic's grasp (median of 30),
  and ``bound``: the sampler's mean time / closure time. The heuristic verifies its grasp
  with that same test, so its time is at least one test and the ratio can
  never exceed this bound, however fast the rest of the heuristic is.

``--equal-quality SEEDS`` adds a table of the sampler's mean time to a triple
whose ε is at least the heuristic's (at most ``--quality-samples`` draws a
seed), and its ratio to the heuristic's time: the speed-up at equal quality.

``--clock cpu`` times with the process's CPU time instead of wall time (less
sensitive to other jobs on a shared machine). Then, on the paper's example,
the time of the selection (:func:`fcgrasp.selection.select_face_sets`), of
the ranking (:func:`fcgrasp.planner.rank`), of the returned grasp's closure
test, and of the whole plan (targets: selection and whole plan under 20 ms).
"""

from __future__ import annotations

import argparse
import statistics
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fcgrasp.closure import DEFAULT_CONE_EDGES, check_force_closure
from fcgrasp.frames import face_polygon, face_rings
from fcgrasp.loading import load_polyhedron
from fcgrasp.planner import DEFAULT_SECURITY_DISTANCE, plan, rank
from fcgrasp.polyhedron import Polyhedron
from fcgrasp.selection import object_size, select_face_sets
from fcgrasp.tolerances import Tolerances

OBJECTS = Path(__file__).resolve().parents[1] / "scenarios" / "objects"
PAPER_EXAMPLE = OBJECTS / "paper_example.obj"
FORMATS = (".stl", ".obj", ".ply", ".off")
PAPER_TARGET_MS = 20.0
CLOCK = time.perf_counter
"""The timer: wall time by default, process CPU time with ``--clock cpu``."""
RATIO_TARGET = 10.0


@dataclass(frozen=True)
class SamplerRun:
    """One seeded sampler run: time and samples to the first grasp, best ε in the budget."""

    first_seconds: float
    first_samples: int
    found: bool
    best_epsilon: float


class UniformSampler:
    """Area-uniform contact points on the contactable faces, with their inward normals."""

    def __init__(self, polyhedron: Polyhedron) -> None:
        faces = polyhedron.contactable_faces
        self.triangles = np.concatenate([face.triangles for face in faces])
        self.normals = np.concatenate(
            [np.repeat(face.normal[None, :], len(face.triangles), axis=0) for face in faces]
        )
        edges = np.cross(
            self.triangles[:, 1] - self.triangles[:, 0], self.triangles[:, 2] - self.triangles[:, 0]
        )
        areas = 0.5 * np.linalg.norm(edges, axis=1)
        self.cumulative = np.cumsum(areas) / areas.sum()

    def draw(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """Three contact points and their normals, uniform by area."""
        index = np.minimum(
            np.searchsorted(self.cumulative, rng.random(3)), len(self.cumulative) - 1
        )
        r1, r2 = np.sqrt(rng.random(3)), rng.random(3)
        corners = self.triangles[index]
        points = (
            (1 - r1)[:, None] * corners[:, 0]
            + (r1 * (1 - r2))[:, None] * corners[:, 1]
            + (r1 * r2)[:, None] * corners[:, 2]
        )
        return points, self.normals[index]


def run_sampler(
    polyhedron: Polyhedron, mu: float, seed: int, budget: float, max_samples: int
) -> SamplerRun:
    """Sample until the first force-closure triple, then on until ``budget`` seconds."""
    rng = np.random.default_rng(seed)
    start = CLOCK()
    sampler = UniformSampler(polyhedron)
    com, rho = polyhedron.center_of_mass, polyhedron.torque_scale
    first_seconds, first_samples, best = None, max_samples, 0.0
    for count in range(1, max_samples + 1):
        points, normals = sampler.draw(rng)
        closure = check_force_closure(points, normals, mu, com, rho, DEFAULT_CONE_EDGES)
        elapsed = CLOCK() - start
        if closure.force_closure:
            if first_seconds is None:
                first_seconds, first_samples = elapsed, count
            if elapsed <= budget:
                best = max(best, closure.epsilon)
        if first_seconds is not None and elapsed > budget:
            break
    found = first_seconds is not None
    return SamplerRun(first_seconds if found else elapsed, first_samples, found, best)


def seconds_to_quality(
    polyhedron: Polyhedron, mu: float, seed: int, epsilon: float, max_samples: int
) -> tuple[float, bool]:
    """Seconds the sampler takes to a force-closure triple with ε >= ``epsilon``; found or not."""
    rng = np.random.default_rng(seed)
    start = CLOCK()
    sampler = UniformSampler(polyhedron)
    com, rho = polyhedron.center_of_mass, polyhedron.torque_scale
    for _ in range(max_samples):
        points, normals = sampler.draw(rng)
        closure = check_force_closure(points, normals, mu, com, rho, DEFAULT_CONE_EDGES)
        if closure.force_closure and closure.epsilon >= epsilon:
            return CLOCK() - start, True
    return CLOCK() - start, False


def print_equal_quality(measured, seeds: int, max_samples: int) -> None:
    """The sampler's time to a grasp as good as the heuristic's (ε at least as high)."""
    print(
        f"\nsampler to a grasp with ε >= the heuristic's: mean over {seeds} seeds, at most "
        f"{max_samples} samples each (> when a seed found none: the mean is then a lower bound)"
    )
    header = (
        f"{'object':<17} {'ε heur':>7} {'heur (ms)':>9} {'sampler (ms)':>13} "
        f"{'found':>6} {'ratio':>7}"
    )
    print(header)
    print("-" * len(header))
    for name, path, mu, t_heur, eps_heur in measured:
        polyhedron = load_polyhedron(path)
        runs = [seconds_to_quality(polyhedron, mu, s, eps_heur, max_samples) for s in range(seeds)]
        mean = statistics.fmean(t for t, _ in runs)
        found = sum(ok for _, ok in runs)
        mark = ">" if found < seeds else ""
        print(
            f"{name:<17} {eps_heur:>7.4f} {1e3 * t_heur:>9.1f} {mark + f'{1e3 * mean:.1f}':>13} "
            f"{f'{found}/{seeds}':>6} {mark + f'{mean / t_heur:.0f}':>7}"
        )


def fresh_polyhedron(path: Path) -> Polyhedron:
    """The object loaded anew, the face caches cleared: a plan's first run on it."""
    polyhedron = load_polyhedron(path)
    face_polygon.cache_clear()
    face_rings.cache_clear()
    return polyhedron


def heuristic_runs(path: Path, mu: float, repeats: int):
    """(median seconds of plan(top_k=1) on a freshly loaded polyhedron, its first grasp)."""
    times, grasp = [], None
    for _ in range(repeats):
        polyhedron = fresh_polyhedron(path)
        start = CLOCK()
        result = plan(polyhedron, mu, top_k=1)
        times.append(CLOCK() - start)
        grasp = result.grasps[0] if result.grasps else None
    return statistics.median(times), grasp


def closure_seconds(polyhedron: Polyhedron, grasp, mu: float, repeats: int = 30) -> float:
    """Median seconds of one closure test on the grasp's contacts."""
    times = []
    for _ in range(repeats):
        start = CLOCK()
        check_force_closure(
            grasp.points, grasp.normals, mu, polyhedron.center_of_mass, polyhedron.torque_scale
        )
        times.append(CLOCK() - start)
    return statistics.median(times)


def front_stages(path: Path, mu: float) -> tuple[float, float]:
    """Seconds of the selection and of the ranking of one plan, on a fresh polyhedron."""
    polyhedron = fresh_polyhedron(path)
    tol = Tolerances.for_size(object_size(polyhedron))
    start = CLOCK()
    face_sets = select_face_sets(polyhedron, mu)
    selected = CLOCK()
    rank(face_sets, polyhedron, mu, DEFAULT_SECURITY_DISTANCE, tol)
    return selected - start, CLOCK() - selected


def print_stages(path: Path, mu: float, repeats: int) -> None:
    """Median times of a plan's stages and of the whole plan, with the targets of two."""
    fronts = [front_stages(path, mu) for _ in range(repeats)]
    whole, grasp = heuristic_runs(path, mu, repeats)
    stages = {
        "selection (§3.1-§3.2, select_face_sets)": statistics.median(f[0] for f in fronts),
        "ranking (§3.3 grasp planes, Q; rank)": statistics.median(f[1] for f in fronts),
        "closure test of the returned grasp": closure_seconds(load_polyhedron(path), grasp, mu),
        "whole plan (plan, top_k=1)": whole,
    }
    targets = ("selection (§3.1-§3.2, select_face_sets)", "whole plan (plan, top_k=1)")
    print(f"\n{path.stem}, mu = {mu} (median of {repeats}, fresh polyhedron each run):")
    for label, seconds in stages.items():
        verdict = "met" if 1e3 * seconds < PAPER_TARGET_MS else "MISSED"
        target = f"  (target < {PAPER_TARGET_MS:.0f} ms: {verdict})" if label in targets else ""
        print(f"  {label:<42} {1e3 * seconds:7.2f} ms{target}")


def main() -> None:
    """Print the comparison table and the paper-example timings."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="heuristic runs (median)")
    parser.add_argument("--seeds", type=int, default=60, help="sampler seeds")
    parser.add_argument("--max-samples", type=int, default=20_000, help="sampler cap per seed")
    parser.add_argument("--clock", choices=("wall", "cpu"), default="wall", help="timer")
    parser.add_argument(
        "--equal-quality",
        type=int,
        default=0,
        metavar="SEEDS",
        help="also time the sampler to a grasp as good as the heuristic's, over SEEDS seeds",
    )
    parser.add_argument(
        "--quality-samples", type=int, default=3000, help="sampler cap per seed for that table"
    )
    args = parser.parse_args()
    global CLOCK
    CLOCK = time.perf_counter if args.clock == "wall" else time.process_time
    print(
        f"clock: {args.clock} time; heuristic: median; sampler: mean (± standard error) and"
        f" median over {args.seeds} seeds; sampler budget for ε: 10 x the heuristic's time\n"
    )

    shipped = [p for p in sorted(OBJECTS.iterdir()) if p.suffix in FORMATS and p != PAPER_EXAMPLE]
    cases = [(p.stem, p, 0.5) for p in shipped] + [(PAPER_EXAMPLE.stem, PAPER_EXAMPLE, 0.36)]
    header = (
        f"{'object':<17} {'mu':>4} {'heur (ms)':>9} {'ε heur':>7} {'samp mean (ms)':>15} "
        f"{'median':>7} {'samples':>8} {'ε samp @10x':>12} {'found':>6} {'ratio':>6} "
        f"{'(median)':>8} {'closure (ms)':>12} {'bound':>6}"
    )
    print(header)
    print("-" * len(header))
    reached, measured = [], []
    for name, path, mu in cases:
        first, grasp = heuristic_runs(path, mu, args.repeats)
        polyhedron = load_polyhedron(path)
        eps_heur = grasp.closure.epsilon
        t_closure = closure_seconds(polyhedron, grasp, mu)
        # Interleave further heuristic runs with the sampler's seeds, so that a change
        # in the machine's load affects both sides of the ratio alike.
        heuristic_times, runs = [first], []
        for seed in range(args.seeds):
            runs.append(run_sampler(polyhedron, mu, seed, 10 * first, args.max_samples))
            heuristic_times.append(heuristic_runs(path, mu, 1)[0])
        t_heur = statistics.median(heuristic_times)
        first_times = [r.first_seconds for r in runs]
        t_mean, t_median = statistics.fmean(first_times), statistics.median(first_times)
        t_error = statistics.stdev(first_times) / len(runs) ** 0.5 if len(runs) > 1 else 0.0
        samples = statistics.fmean(r.first_samples for r in runs)
        eps_samp = statistics.median(r.best_epsilon for r in runs)
        found = sum(r.best_epsilon > 0 for r in runs)
        # A seed that found nothing counts as the cap's time: the figure is then a lower bound.
        mean_mark = ">" if any(not r.found for r in runs) else ""
        median_mark = ">" if sum(not r.found for r in runs) > len(runs) // 2 else ""
        if t_mean / t_heur >= RATIO_TARGET:
            reached.append(name)
        measured.append((name, path, mu, t_heur, eps_heur))
        mean_text = f"{mean_mark}{1e3 * t_mean:.1f} ± {1e3 * t_error:.1f}"
        print(
            f"{name:<17} {mu:>4} {1e3 * t_heur:>9.1f} {eps_heur:>7.4f} {mean_text:>15} "
            f"{median_mark + f'{1e3 * t_median:.1f}':>7} {samples:>8.1f} {eps_samp:>12.4f} "
            f"{f'{found}/{len(runs)}':>6} {mean_mark + f'{t_mean / t_heur:.1f}':>6} "
            f"{median_mark + f'{t_median / t_heur:.1f}':>8} {1e3 * t_closure:>12.2f} "
            f"{t_mean / t_closure:>6.1f}"
        )
    print(
        f"\nratio >= {RATIO_TARGET:.0f}: {len(reached)} of {len(cases)} objects"
        f" ({', '.join(reached) or 'none'})"
    )

    if args.equal_quality:
        print_equal_quality(measured, args.equal_quality, args.quality_samples)
    print_stages(PAPER_EXAMPLE, 0.36, args.repeats)


if __name__ == "__main__":
    main()
