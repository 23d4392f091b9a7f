"""What batching across face sets would buy: ``python benchmarks/bench_batched_clip.py``.

§3.2 and §3.3 clip small convex polygons by half-planes about 19 times per
face set (docs/performance.md), one set at a time in plain Python
(:func:`fcgrasp.convex.clip`). This benchmark clips B polygons at once with
NumPy (one half-plane each, the same Sutherland–Hodgman arithmetic on
padded arrays, so the result is bit for bit the scalar one, which it checks)
and prints the CPU time per polygon against the scalar kernel's, for batch
sizes from one set's worth to the 44-face sphere's 7,266 sets. Seeded random
convex polygons of 3 to 8 vertices, lines through their bounding boxes.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from fcgrasp import convex

BATCHES = (1, 25, 700, 7266)


def batched_clip(xy: np.ndarray, count: np.ndarray, lines: np.ndarray):
    """Clip polygon b (its first count[b] rows of xy[b]) by a[b] x + b[b] y <= c[b].

    Returns (out, out_count) in the same padded layout; out rows follow the
    scalar loop's order (for each vertex q: the crossing into q, then q).
    """
    batch, width, _ = xy.shape
    slots = np.arange(width)
    valid = slots[None, :] < count[:, None]
    previous = np.where(slots[None, :] == 0, count[:, None] - 1, slots[None, :] - 1)
    a, b, c = lines[:, 0:1], lines[:, 1:2], lines[:, 2:3]
    d = a * xy[..., 0] + b * xy[..., 1] - c
    rows = np.arange(batch)[:, None]
    dp, p = d[rows, previous], xy[rows, previous]
    crossing = valid & (((dp > 0) & (d < 0)) | ((dp < 0) & (d > 0)))
    with np.errstate(divide="ignore", invalid="ignore"):
        t = dp / (dp - d)
        cross_xy = p + t[..., None] * (xy - p)
    candidates = np.stack([cross_xy, xy], axis=2).reshape(batch, 2 * width, 2)
    keep = np.stack([crossing, valid & (d <= 0)], axis=2).reshape(batch, 2 * width)
    position = np.cumsum(keep, axis=1) - 1  # where each kept candidate goes, in order
    out = np.zeros((batch, width + 1, 2))
    kept_rows, kept_slots = np.nonzero(keep)
    out[kept_rows, position[kept_rows, kept_slots]] = candidates[kept_rows, kept_slots]
    return out, position[:, -1] + 1


def random_polygons(rng: np.random.Generator, batch: int):
    """Seeded convex polygons (hulls of 3-8 random points) and lines across them."""
    polygons = []
    while len(polygons) < batch:
        hull = convex.hull(map(tuple, rng.random((rng.integers(3, 9), 2)).tolist()))
        if len(hull) >= 3:
            polygons.append(hull)
    normals = rng.normal(size=(batch, 2))
    through = rng.random((batch, 2))
    offsets = np.einsum("ij,ij->i", normals, through)
    return polygons, np.column_stack([normals, offsets])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="timed runs (best)")
    args = parser.parse_args()
    rng = np.random.default_rng(17)
    print("CPU time per clipped polygon (best of runs); batched = NumPy over the batch")
    header = f"{'batch':>6} {'scalar (µs)':>12} {'batched (µs)':>13} {'speed-up':>9} {'same':>5}"
    print(header)
    print("-" * len(header))
    for batch in BATCHES:
        polygons, lines = random_polygons(rng, batch)
        width = max(len(p) for p in polygons)
        xy = np.zeros((batch, width, 2))
        for row, polygon in enumerate(polygons):
            xy[row, : len(polygon)] = polygon
        count = np.array([len(p) for p in polygons])
        line_list = lines.tolist()
        scalar = batched = float("inf")
        for _ in range(args.repeats):
            start = time.process_time()
            pairs = zip(polygons, line_list, strict=True)
            expected = [convex.clip(p, a, b, c) for p, (a, b, c) in pairs]
            scalar = min(scalar, time.process_time() - start)
            start = time.process_time()
            out, out_count = batched_clip(xy, count, lines)
            batched = min(batched, time.process_time() - start)
        same = all(
            [tuple(v) for v in out[row, : out_count[row]].tolist()] == expected[row]
            for row in range(batch)
        )
        print(
            f"{batch:>6} {1e6 * scalar / batch:>12.2f} {1e6 * batched / batch:>13.2f} "
            f"{scalar / batched:>8.1f}x {'yes' if same else 'NO':>5}"
        )


if __name__ == "__main__":
    main()
