"""The heuristic against random samplers at equal quality: ``python bench_equal_quality.py``.

For every shipped object (``scenarios/objects``, μ = 0.5; the paper's example
at μ = 0.36) and every size of the scaling series (``bench_planner_scaling``'s
Fibonacci-sphere hulls, up to ``--max-faces`` faces), the table gives:

- ``heur (s)``: CPU time (``time.process_time``) of :func:`fcgrasp.planner.plan`
  with ``top_k=1`` to its verified grasp, the median of ``--repeats`` runs, and
  ``ε heur``, that grasp's ε;
- for two samplers, the CPU time to a contact triple whose ε (the same
  independent closure test, :func:`fcgrasp.closure.check_force_closure`, same
  μ, cone edges and torque scale, same contactable faces) is at least the
  heuristic's: ``faces``, a face drawn uniformly and a point uniform on it, and
  ``area``, points uniform by area over the contactable surface (the face drawn
  with probability proportional to its area). The mean over ``--seeds`` seeds
  (seed s seeds sampler run s); a run that reaches none within ``--cap``
  seconds of CPU stops there and counts as the cap: the mean is then a lower
  bound, marked ``>``, and ``found`` says how many runs reached the quality;
- ``ratio``: sampler mean / heuristic time (target: at least 10 for both).
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np
from bench_orientation import sphere_polyhedron
from bench_planner_scaling import SPHERE_POINTS

from fcgrasp.closure import DEFAULT_CONE_EDGES, check_force_closure
from fcgrasp.loading import load_polyhedron
from fcgrasp.planner import plan
from fcgrasp.polyhedron import Polyhedron

OBJECTS = Path(__file__).resolve().parents[1] / "scenarios" / "objects"
FORMATS = (".stl", ".obj", ".ply", ".off")
RATIO_TARGET = 10.0


class TriangleSampler:
    """Contact points on the contactable faces: a face by the given weights, then uniform on it."""

    def __init__(self, polyhedron: Polyhedron, by_area: bool) -> None:
        faces = polyhedron.contactable_faces
        self.triangles = [face.triangles for face in faces]
        self.normals = np.array([face.normal for face in faces])
        weights = np.array([face.area for face in faces]) if by_area else np.ones(len(faces))
        self.face_cumulative = np.cumsum(weights) / weights.sum()
        self.triangle_cumulative = []
        for triangles in self.triangles:
            edges = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
            areas = 0.5 * np.linalg.norm(edges, axis=1)
            self.triangle_cumulative.append(np.cumsum(areas) / areas.sum())

    def draw(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """Three contact points and their inward normals."""
        last = len(self.face_cumulative) - 1
        faces = np.minimum(np.searchsorted(self.face_cumulative, rng.random(3)), last)
        points = np.empty((3, 3))
        for row, face in enumerate(faces):
            cumulative = self.triangle_cumulative[face]
            index = min(int(np.searchsorted(cumulative, rng.random())), len(cumulative) - 1)
            a, b, c = self.triangles[face][index]
            r1, r2 = np.sqrt(rng.random()), rng.random()
            points[row] = (1 - r1) * a + r1 * (1 - r2) * b + r1 * r2 * c
        return points, self.normals[faces]


def seconds_to_quality(polyhedron, mu, epsilon, seed, by_area, cap) -> tuple[float, bool]:
    """CPU seconds until a sampled triple is force-closure with ε >= ``epsilon`` (or the cap)."""
    rng = np.random.default_rng(seed)
    start = time.process_time()
    sampler = TriangleSampler(polyhedron, by_area)
    com, rho = polyhedron.center_of_mass, polyhedron.torque_scale
    while True:
        points, normals = sampler.draw(rng)
        closure = check_force_closure(points, normals, mu, com, rho, DEFAULT_CONE_EDGES)
        elapsed = time.process_time() - start
        if closure.force_closure and closure.epsilon >= epsilon:
            return elapsed, True
        if elapsed >= cap:
            return elapsed, False


def heuristic(polyhedron, mu, repeats) -> tuple[float, float]:
    """(median CPU seconds of plan(top_k=1), the ε of its grasp)."""
    times, epsilon = [], float("nan")
    for _ in range(repeats):
        start = time.process_time()
        result = plan(polyhedron, mu, top_k=1)
        times.append(time.process_time() - start)
        epsilon = result.grasps[0].closure.epsilon if result.grasps else float("nan")
    return statistics.median(times), epsilon


def cases(max_faces: int):
    """(name, polyhedron, μ): the shipped objects, then the scaling series."""
    for path in sorted(p for p in OBJECTS.iterdir() if p.suffix in FORMATS):
        yield path.stem, load_polyhedron(path), 0.36 if path.stem == "paper_example" else 0.5
    for points in SPHERE_POINTS:
        polyhedron = sphere_polyhedron(points)
        if len(polyhedron.faces) <= max_faces:
            yield f"sphere, {len(polyhedron.faces)} faces", polyhedron, 0.5


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="heuristic runs (median)")
    parser.add_argument("--seeds", type=int, default=3, help="sampler runs per sampler")
    parser.add_argument("--cap", type=float, default=60.0, help="CPU seconds per sampler run")
    parser.add_argument("--max-faces", type=int, default=44, help="largest sphere of the series")
    args = parser.parse_args()
    print(
        f"CPU time; heuristic: median of {args.repeats}; samplers: mean of {args.seeds} seeded "
        f"runs, each capped at {args.cap:g} s (> : a lower bound, some run hit the cap)"
    )
    header = (
        f"{'object':<20} {'mu':>4} {'heur (s)':>9} {'ε heur':>7} "
        f"{'faces (s)':>10} {'found':>5} {'ratio':>7} {'area (s)':>10} {'found':>5} {'ratio':>7}"
    )
    print(header)
    print("-" * len(header))
    met = total = 0
    for name, polyhedron, mu in cases(args.max_faces):
        t_heur, eps_heur = heuristic(polyhedron, mu, args.repeats)
        cells, ok = [], True
        for by_area in (False, True):
            runs = [
                seconds_to_quality(polyhedron, mu, eps_heur, seed, by_area, args.cap)
                for seed in range(args.seeds)
            ]
            mean = statistics.fmean(t for t, _ in runs)
            found = sum(hit for _, hit in runs)
            mark = ">" if found < len(runs) else ""
            ratio = mean / t_heur
            ok &= ratio >= RATIO_TARGET
            cells.append(
                f"{mark + f'{mean:.3f}':>10} {f'{found}/{len(runs)}':>5} {mark + f'{ratio:.3g}':>7}"
            )
        met, total = met + ok, total + 1
        print(f"{name:<20} {mu:>4} {t_heur:>9.4f} {eps_heur:>7.4f} {' '.join(cells)}", flush=True)
    print(f"\nratio >= {RATIO_TARGET:.0f} for both samplers: {met} of {total} cases")


if __name__ == "__main__":
    main()
