"""§3.1 throughput on a 300-face mesh: ``python benchmarks/bench_orientation.py``.

The mesh is the convex hull of 152 points on a Fibonacci sphere (radius 5 cm):
300 triangles, no two coplanar, so 300 faces, none resting on the table
(min z is a vertex), and C(300, 3) = 4,455,100 triples. Three implementations
of the same tests (φ < α, thumb and fingers, type, half-space, the frictional
spanning test of non-parallel sets) are timed in the same run:

- ``fcgrasp``: :func:`fcgrasp.orientation.select_by_orientation` (Gram-matrix
  form, chunked), the half-space matrix included;
- ``np.cross``: a vectorised version that gathers the three normals of every
  triple and computes the tip plane with ``np.cross`` (chunks of 2^20 triples);
- ``python loop``: a plain Python loop over a seeded sample of triples,
  extrapolated to all triples.

Both baselines are checked against fcgrasp: the np.cross version must select
the same triples, and the loop must agree on every sampled triple. Times are
medians of ``--repeats`` runs (the loop: one run). Target: fcgrasp under 2 s.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np
import trimesh

from fcgrasp import orientation
from fcgrasp.loading import polyhedron_from_arrays
from fcgrasp.polyhedron import Polyhedron
from fcgrasp.selection import HALF_SPACE_TOLERANCE, object_size

TARGET_SECONDS = 2.0
CHUNK = 1 << 20


def sphere_polyhedron(points: int = 152, radius: float = 0.05) -> Polyhedron:
    """The convex hull of a Fibonacci sphere: 2 * points - 4 triangular faces."""
    index = np.arange(points) + 0.5
    polar = np.arccos(1 - 2 * index / points)
    azimuth = np.pi * (1 + 5**0.5) * index
    xyz = np.column_stack(
        [np.cos(azimuth) * np.sin(polar), np.sin(azimuth) * np.sin(polar), np.cos(polar)]
    )
    hull = trimesh.convex.convex_hull(radius * xyz)
    return polyhedron_from_arrays(hull.vertices, hull.faces, source="fibonacci sphere")


def run_fcgrasp(faces, mu: float, tolerance: float) -> np.ndarray:
    """fcgrasp's §3.1 (half-space matrix included); the selected (f1, f2, thumb) rows."""
    front = orientation.in_front_matrix(faces, tolerance)
    chosen = orientation.select_by_orientation(faces, mu, front)
    return np.column_stack([chosen.finger1, chosen.finger2, chosen.thumb])


def run_cross(faces, mu: float, tolerance: float) -> np.ndarray:
    """The same tests vectorised with np.cross on gathered normals (no Gram matrix)."""
    normals = np.array([f.normal for f in faces])
    areas = np.array([f.area for f in faces])
    areas = np.round(areas / areas.max(), 9)
    front = orientation.in_front_matrix(faces, tolerance)
    triples = orientation.all_triples(len(faces))
    alpha = math.atan(mu)
    kept = []
    for start in range(0, len(triples), CHUNK):
        i, j, k = triples[start : start + CHUNK].T
        n1, n2, n3 = normals[i], normals[j], normals[k]
        cross = np.cross(n2 - n1, n3 - n1)
        m = np.linalg.norm(cross, axis=1)
        sin_phi = np.abs(np.einsum("ij,ij->i", n1, cross)) / np.maximum(m, 1e-300)
        collinear = m < orientation.COLLINEAR_TIPS
        g = np.column_stack(
            [np.einsum("ij,ij->i", a, b) for a, b in ((n1, n2), (n1, n3), (n2, n3))]
        )
        if collinear.any():
            sin_phi[collinear] = np.sqrt(np.maximum(1 + g[collinear].min(axis=1), 0) / 2)
        keep = sin_phi < math.sin(alpha) - orientation.PHI_MARGIN
        i, j, k, g, sin_phi, collinear = (
            i[keep],
            j[keep],
            k[keep],
            g[keep],
            sin_phi[keep],
            collinear[keep],
        )
        members = np.column_stack([k, j, i])  # the thumb opposite the pair (i,j), (i,k), (j,k)
        dots = np.round(g, 12)
        best = dots.max(axis=1, keepdims=True)
        score = np.where(dots == best, areas[members], -1.0)
        # Unique closest pair -> its outsider; ties -> larger area, then the order i, j, k.
        pick = np.where((dots == best).sum(axis=1) == 1, dots.argmax(axis=1), 0)
        tied = (dots == best).sum(axis=1) > 1
        order = np.column_stack([score[:, 2], score[:, 1], score[:, 0]])  # i, j, k
        pick[tied] = 2 - order[tied].argmax(axis=1)
        thumb = members[np.arange(len(i)), pick]
        others = np.where(pick[:, None] == 0, np.column_stack([i, j]), 0)
        others = np.where(pick[:, None] == 1, np.column_stack([i, k]), others)
        others = np.where(pick[:, None] == 2, np.column_stack([j, k]), others)
        a, b = others.T
        a_first = np.round(np.einsum("ij,ij->i", normals[a], normals[thumb]), 12) <= np.round(
            np.einsum("ij,ij->i", normals[b], normals[thumb]), 12
        )
        f1, f2 = np.where(a_first, a, b), np.where(a_first, b, a)
        opposite = (-g > math.cos(alpha) + 1e-12).sum(axis=1)
        ok = front[thumb, f1] & front[thumb, f2]
        non_parallel = ok & (opposite == 0)
        ok[non_parallel] = ~collinear[non_parallel] & _spans(
            g[non_parallel], sin_phi[non_parallel], alpha
        )
        kept.append(np.column_stack([f1[ok], f2[ok], thumb[ok]]))
    return np.concatenate(kept)


def _spans(g: np.ndarray, sin_phi: np.ndarray, alpha: float) -> np.ndarray:
    """The frictional spanning test in the tip plane (docstring of fcgrasp.orientation)."""
    s2 = sin_phi[:, None] ** 2
    theta = np.arccos(np.clip((g - s2) / np.maximum(1 - s2, 1e-300), -1, 1))
    largest = theta.max(axis=1)
    rest = theta.sum(axis=1) - largest
    gap = np.where(rest - largest > 1e-9, largest, 2 * np.pi - largest)
    beta = np.arccos(np.clip(math.cos(alpha) / np.sqrt(np.maximum(1 - sin_phi**2, 1e-300)), -1, 1))
    return gap - 2 * beta < np.pi - 1e-12


def loop_triple(normals, areas, front, triple, mu: float):
    """One triple with plain Python floats: (f1, f2, thumb) when it passes, else None."""
    alpha = math.atan(mu)
    i, j, k = triple
    n = {m: tuple(float(c) for c in normals[m]) for m in triple}
    dot = lambda a, b: sum(x * y for x, y in zip(n[a], n[b], strict=True))  # noqa: E731
    u = [n[j][c] - n[i][c] for c in range(3)]
    v = [n[k][c] - n[i][c] for c in range(3)]
    w = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
    m = math.sqrt(sum(c * c for c in w))
    g = {(i, j): dot(i, j), (i, k): dot(i, k), (j, k): dot(j, k)}
    collinear = m < orientation.COLLINEAR_TIPS
    if collinear:
        sin_phi = math.sqrt(max(1 + min(g.values()), 0) / 2)
    else:
        sin_phi = abs(sum(a * b for a, b in zip(n[i], w, strict=True))) / m
    if not sin_phi < math.sin(alpha) - orientation.PHI_MARGIN:
        return None
    rounded = {pair: round(value, 12) for pair, value in g.items()}
    best = max(rounded.values())
    outsider = {(i, j): k, (i, k): j, (j, k): i}
    thumbs = [outsider[pair] for pair in ((j, k), (i, k), (i, j)) if rounded[pair] == best]
    thumb = max(thumbs, key=lambda t: (areas[t], -triple.index(t)))
    a, b = (m for m in triple if m != thumb)
    f1, f2 = (a, b) if round(dot(a, thumb), 12) <= round(dot(b, thumb), 12) else (b, a)
    opposite = sum(-value > math.cos(alpha) + 1e-12 for value in g.values())
    if not (front[thumb, f1] and front[thumb, f2]):
        return None
    if opposite == 0:
        if collinear:
            return None
        s2 = sin_phi**2
        theta = [math.acos(min(max((x - s2) / (1 - s2), -1), 1)) for x in g.values()]
        largest, rest = max(theta), sum(theta) - max(theta)
        gap = largest if rest - largest > 1e-9 else 2 * math.pi - largest
        beta = math.acos(min(max(math.cos(alpha) / math.sqrt(1 - s2), -1), 1))
        if not gap - 2 * beta < math.pi - 1e-12:
            return None
    return (f1, f2, thumb)


def median_seconds(work, repeats: int):
    """(median seconds, last result) of ``repeats`` calls."""
    times, result = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        result = work()
        times.append(time.perf_counter() - start)
    return statistics.median(times), result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mu", type=float, default=0.5)
    parser.add_argument("--repeats", type=int, default=5, help="runs per timing (median)")
    parser.add_argument("--sample", type=int, default=20_000, help="triples for the Python loop")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    polyhedron = sphere_polyhedron()
    faces = polyhedron.contactable_faces
    tolerance = HALF_SPACE_TOLERANCE * object_size(polyhedron)
    total = len(faces) * (len(faces) - 1) * (len(faces) - 2) // 6
    print(f"{polyhedron.source}: {len(faces)} contactable faces, {total:,} triples, mu = {args.mu}")

    t_fc, chosen = median_seconds(lambda: run_fcgrasp(faces, args.mu, tolerance), args.repeats)
    t_cross, crossed = median_seconds(lambda: run_cross(faces, args.mu, tolerance), args.repeats)
    same = {tuple(r) for r in chosen.tolist()} == {tuple(r) for r in crossed.tolist()}

    rng = np.random.default_rng(args.seed)
    sample = orientation.all_triples(len(faces))[rng.choice(total, args.sample, replace=False)]
    normals = np.array([f.normal for f in faces])
    areas = np.round(np.array([f.area for f in faces]) / max(f.area for f in faces), 9)
    front = orientation.in_front_matrix(faces, tolerance)
    start = time.perf_counter()
    looped = [loop_triple(normals, areas, front, tuple(int(x) for x in t), args.mu) for t in sample]
    t_loop = (time.perf_counter() - start) * total / args.sample
    selected = {tuple(sorted(r)): tuple(r) for r in chosen.tolist()}
    agree = all(selected.get(tuple(t)) == r for t, r in zip(sample.tolist(), looped, strict=True))

    rows = [
        ("fcgrasp (Gram, chunked)", t_fc, len(chosen), "-"),
        ("np.cross, vectorised", t_cross, len(crossed), "same sets" if same else "DIFFERENT"),
        (
            f"python loop (x{total // args.sample} of {args.sample:,})",
            t_loop,
            "-",
            "agrees" if agree else "DISAGREES",
        ),
    ]
    print(
        f"\n{'implementation':<34} {'time (s)':>9} {'triples/s':>12} {'vs fcgrasp':>10} "
        f"{'selected':>10}  check"
    )
    for name, seconds, count, check in rows:
        print(
            f"{name:<34} {seconds:>9.3f} {total / seconds:>12.3g} {seconds / t_fc:>9.1f}x "
            f"{count!s:>10}  {check}"
        )
    verdict = "met" if t_fc < TARGET_SECONDS else "MISSED"
    print(
        f"\ntarget: fcgrasp under {TARGET_SECONDS} s on {total:,} triples: {verdict} "
        f"(median of {args.repeats})"
    )


if __name__ == "__main__":
    main()
