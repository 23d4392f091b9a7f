"""What a compiled kernel would cost and buy: ``python benchmarks/bench_planner_numba.py``.

Numba is not a dependency of fcgrasp; this measures what adding it for §3.2 +
§3.3 would cost, with numba installed outside the project, for example
``pip install --target DIR --no-deps numba llvmlite`` and
``PYTHONPATH=DIR python benchmarks/bench_planner_numba.py``. It prints the CPU
time of ``import numba``, of the first call of the compiled Sutherland–Hodgman
clip kernel (its compilation: every process pays it unless numba caches the
machine code in files, which the project may not write beside its sources), and
of one call of it from Python, on one clip, once compiled.

``--replay`` then records every clip and hull of each object's §3.1–§3.3
(``bench_planner_floor.recorded_calls``: the shipped objects and the 20- and
44-face spheres) and makes them all again in one call of compiled code, the same
arithmetic as :func:`fcgrasp.convex.clip` and :func:`fcgrasp.convex.hull`
(checked: every result the same, bit for bit): the *compiled kernel floor* a set,
beside the scalar kernel's (the same calls replayed in Python). A compiled
§3.2–§3.3 would pay that, plus the rest of its work in compiled code, plus
building the plan's Python objects (docs/performance.md, "What is left
(session 11)").
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

CALLS = 100_000
OBJECTS = Path(__file__).resolve().parents[1] / "scenarios" / "objects"
FORMATS = (".stl", ".obj", ".ply", ".off")


def call_cost(clip_all) -> None:
    """Print the compilation of the clip kernel (its first call) and one call from Python."""
    xy, offsets = packed([[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]])
    line = np.array([[1.0, 0.3, 0.5]])
    out, ends = np.empty((9, 2)), np.zeros(2, dtype=np.int64)
    start = time.process_time()
    clip_all(xy, offsets, line, out, ends)
    t_compile = time.process_time() - start
    start = time.process_time()
    for _ in range(CALLS):
        clip_all(xy, offsets, line, out, ends)
    t_call = (time.process_time() - start) / CALLS
    print(f"first call (compiling the clip kernel) {t_compile:.2f} s; one call of one clip "
          f"from Python after that {1e6 * t_call:.2f} µs")  # fmt: skip


def compiled_kernels(numba):
    """``clip_all`` and ``hull_all``: every recorded call of the scalar kernel, in one call."""

    @numba.njit(cache=False)
    def clip_all(xy, offsets, lines, out, out_offsets):
        for k in range(len(lines)):
            a, b, c = lines[k, 0], lines[k, 1], lines[k, 2]
            first, last, m = offsets[k], offsets[k + 1], out_offsets[k]
            if last == first:
                out_offsets[k + 1] = m
                continue
            px, py = xy[last - 1, 0], xy[last - 1, 1]
            dp = a * px + b * py - c
            for i in range(first, last):
                qx, qy = xy[i, 0], xy[i, 1]
                dq = a * qx + b * qy - c
                if (dp > 0 and dq < 0) or (dp < 0 and dq > 0):
                    t = dp / (dp - dq)
                    out[m, 0], out[m, 1] = px + t * (qx - px), py + t * (qy - py)
                    m += 1
                if dq <= 0:
                    out[m, 0], out[m, 1] = qx, qy
                    m += 1
                px, py, dp = qx, qy, dq
            out_offsets[k + 1] = m

    @numba.njit(cache=False)
    def chain(points, n, forward, out, m):
        start = m
        for j in range(n):
            i = j if forward else n - 1 - j
            px, py = points[i, 0], points[i, 1]
            while m - start >= 2:
                ox, oy, ax, ay = out[m - 2, 0], out[m - 2, 1], out[m - 1, 0], out[m - 1, 1]
                if (ax - ox) * (py - oy) - (ay - oy) * (px - ox) > 0:
                    break
                m -= 1
            out[m, 0], out[m, 1] = px, py
            m += 1
        return m - 1  # the chain without its last point

    @numba.njit(cache=False)
    def hull_all(xy, offsets, out, out_offsets, work):
        for k in range(len(offsets) - 1):
            first, last, m = offsets[k], offsets[k + 1], out_offsets[k]
            n = 0
            for i in range(first, last):  # insertion sort by (x, y), dropping repeats
                x, y = xy[i, 0], xy[i, 1]
                j = n
                while j > 0 and (
                    work[j - 1, 0] > x or (work[j - 1, 0] == x and work[j - 1, 1] > y)
                ):
                    j -= 1
                if j > 0 and work[j - 1, 0] == x and work[j - 1, 1] == y:
                    continue
                for s in range(n, j, -1):
                    work[s, 0], work[s, 1] = work[s - 1, 0], work[s - 1, 1]
                work[j, 0], work[j, 1] = x, y
                n += 1
            if n <= 2:
                for i in range(n):
                    out[m + i, 0], out[m + i, 1] = work[i, 0], work[i, 1]
                out_offsets[k + 1] = m + n
                continue
            m = chain(work, n, True, out, m)
            m = chain(work, n, False, out, m)
            out_offsets[k + 1] = m

    return clip_all, hull_all


def packed(polygons) -> tuple[np.ndarray, np.ndarray]:
    """Polygons as one (n, 2) array of their vertices and the offsets of each."""
    counts = [len(polygon) for polygon in polygons]
    offsets = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    points = [point for polygon in polygons for point in polygon]
    return np.array(points, dtype=float).reshape(-1, 2), offsets


def unpacked(points: np.ndarray, offsets: np.ndarray) -> list[list[tuple[float, float]]]:
    rows = list(map(tuple, points.tolist()))
    return [rows[offsets[k] : offsets[k + 1]] for k in range(len(offsets) - 1)]


def replay_table(clip_all, hull_all, repeats: int) -> None:
    """Per object: sets, clips and hulls a set, the scalar and the compiled kernel floors."""
    from bench_orientation import sphere_polyhedron
    from bench_planner_floor import recorded_calls

    from fcgrasp import convex
    from fcgrasp.loading import load_polyhedron

    cases = [(path.stem, load_polyhedron(path), 0.36 if path.stem == "paper_example" else 0.5)
             for path in sorted(p for p in OBJECTS.iterdir() if p.suffix in FORMATS)]  # fmt: skip
    cases += [(f"sphere {2 * n - 4}", sphere_polyhedron(n), 0.5) for n in (12, 24)]
    print(f"\n{'object':<18} {'sets':>5} {'clips/set':>9} {'hulls/set':>9} "
          f"{'scalar µs/set':>13} {'compiled µs/set':>15} {'same':>5}")  # fmt: skip
    for name, polyhedron, mu in cases:
        sets, calls = recorded_calls(polyhedron, mu)
        clips = [args for function, args in calls if function is convex.clip]
        hulls = [args[0] for function, args in calls if function is convex.hull]
        clip_xy, clip_offsets = packed([polygon for polygon, *_ in clips])
        lines = np.array([line for _, *line in clips], dtype=float).reshape(-1, 3)
        hull_xy, hull_offsets = packed(hulls)
        clip_out = np.empty((2 * len(clip_xy) + 1, 2))  # a clip adds at most a point an edge
        hull_out = np.empty((2 * len(hull_xy) + 2, 2))
        clip_ends = np.zeros(len(clips) + 1, dtype=np.int64)
        hull_ends = np.zeros(len(hulls) + 1, dtype=np.int64)
        work = np.empty((max(np.diff(hull_offsets), default=0) + 1, 2))

        clip_args = (clip_xy, clip_offsets, lines, clip_out, clip_ends)
        hull_args = (hull_xy, hull_offsets, hull_out, hull_ends, work)
        hull_all(*hull_args)  # compiles the hull kernel
        t_compiled = min(
            _seconds(clip_all, *clip_args) + _seconds(hull_all, *hull_args) for _ in range(repeats)
        )
        t_scalar = min(_seconds(_replay, calls) for _ in range(repeats))
        same = unpacked(clip_out, clip_ends) == [convex.clip(*args) for args in clips]
        same &= unpacked(hull_out, hull_ends) == [convex.hull(points) for points in hulls]
        count = max(len(sets), 1)
        print(f"{name:<18} {len(sets):>5} {len(clips) / count:>9.1f} {len(hulls) / count:>9.1f} "
              f"{1e6 * t_scalar / count:>13.1f} {1e6 * t_compiled / count:>15.2f} "
              f"{'yes' if same else 'NO':>5}")  # fmt: skip


def _replay(calls) -> None:
    for function, args in calls:
        function(*args)


def _seconds(function, *args) -> float:
    start = time.process_time()
    function(*args)
    return time.process_time() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--replay", action="store_true", help="also the compiled kernel floor")
    parser.add_argument("--repeats", type=int, default=5, help="timed replays (best)")
    args = parser.parse_args()
    start = time.process_time()
    try:
        import numba
    except ImportError:
        raise SystemExit("numba is not installed (see this script's docstring)") from None
    print(f"numba {numba.__version__}: import {time.process_time() - start:.2f} s CPU")
    clip_all, hull_all = compiled_kernels(numba)
    call_cost(clip_all)
    if args.replay:
        replay_table(clip_all, hull_all, args.repeats)


if __name__ == "__main__":
    main()
