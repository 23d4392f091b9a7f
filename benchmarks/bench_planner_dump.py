"""Are two planner trees' plans the same? ``python benchmarks/bench_planner_dump.py --before DIR``.

Not a timing: the check that a speed change kept every plan. Each tree (this
checkout, and ``DIR`` holding an older ``fcgrasp/`` package, e.g. ``git archive
<commit> fcgrasp | tar -x -C DIR``) plans the same cases in a child process and
dumps, for each case, every §3.1 set (ids, type, φ, stage), the ranking (ids,
q1, q2, q3, Q, or the §3.3 reason), the grasps (ids, contacts, ε) and the
failures. The cases: the shipped objects at μ 0.3, 0.5 and 0.8 and the paper's
example at 0.36; twelve seeded random convex hulls of 6-24 points at three μ;
the Fibonacci-sphere hulls of the scaling series (8-44 faces) at 0.5.

The dumps are compared twice: with every float as its ``repr`` (bit for bit)
and with 12 significant digits (what the CLI's JSON keeps). Ids, types, stages
and reasons must match exactly in both; the table counts the cases that
differ.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
OBJECTS = HERE.parent / "scenarios" / "objects"
FORMATS = (".stl", ".obj", ".ply", ".off")
SPHERES = (6, 9, 12, 18, 24)


def cases():
    """(name, polyhedron, μ) of every case, built the same way in both trees."""
    import numpy as np
    from bench_orientation import sphere_polyhedron
    from scipy.spatial import ConvexHull

    from fcgrasp.loading import load_polyhedron, polyhedron_from_arrays

    for path in sorted(p for p in OBJECTS.iterdir() if p.suffix in FORMATS):
        polyhedron = load_polyhedron(path)
        mus = (0.36,) if path.stem == "paper_example" else (0.3, 0.5, 0.8)
        for mu in mus:
            yield f"{path.stem} mu={mu}", polyhedron, mu
    for seed in range(12):
        rng = np.random.default_rng(seed)
        points = rng.normal(size=(6 + 2 * seed, 3)) * [0.05, 0.04, 0.03]
        hull = ConvexHull(points)
        triangles = hull.simplices.copy()
        # Outward winding: each triangle's normal points away from the centroid.
        centre = points[hull.vertices].mean(axis=0)
        for row, triangle in enumerate(triangles):
            a, b, c = points[triangle]
            if np.cross(b - a, c - a) @ (a - centre) < 0:
                triangles[row] = triangle[[0, 2, 1]]
        polyhedron = polyhedron_from_arrays(points, triangles, source=f"hull{seed}")
        for mu in (0.3, 0.5, 0.8):
            yield f"hull {seed} mu={mu}", polyhedron, mu
    for count in SPHERES:
        polyhedron = sphere_polyhedron(count)
        yield f"sphere {len(polyhedron.faces)} mu=0.5", polyhedron, 0.5


def dump(result) -> dict:
    """The plan as nested lists of ids, strings and floats (repr kept by JSON)."""

    def floats(values):
        return [float(v) for v in values]

    sets = [[list(s.ids), s.kind, float(s.phi), s.stage] for s in result.face_sets]
    ranking = []
    for ranked in result.ranking:
        if ranked.quality is None:
            ranking.append([list(ranked.face_set.ids), ranked.reason])
        else:
            q = ranked.quality
            ranking.append([list(ranked.face_set.ids), floats((q.q1, q.q2, q.q3, q.total))])
    grasps = [
        [list(g.face_set.ids), floats(g.points.ravel()), float(g.closure.epsilon)]
        for g in result.grasps
    ]
    failures = [[list(ids), reason] for ids, reason in result.failures]
    return {"sets": sets, "ranking": ranking, "grasps": grasps, "failures": failures}


def child() -> None:
    """Plan every case (top 3 grasps) and print the dumps as one JSON object."""
    sys.path.insert(0, str(HERE))
    from fcgrasp.planner import plan

    print(json.dumps({name: dump(plan(p, mu, top_k=3)) for name, p, mu in cases()}))


def rounded(value):
    """Floats to 12 significant digits, recursively."""
    if isinstance(value, float):
        return float(f"{value:.12g}")
    if isinstance(value, list):
        return [rounded(v) for v in value]
    if isinstance(value, dict):
        return {key: rounded(v) for key, v in value.items()}
    return value


def run(tree: Path) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree))
    done = subprocess.run(
        [sys.executable, __file__, "--child"], env=env, cwd=tree, capture_output=True, text=True
    )
    if done.returncode:
        raise SystemExit(f"child failed in {tree}:\n{done.stderr}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--before", type=Path, required=False, help="tree with the older fcgrasp")
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        child()
        return
    if args.before is None:
        parser.error("--before DIR is required")
    before, now = run(args.before.resolve()), run(HERE.parent)
    bits = [name for name in now if now[name] != before.get(name)]
    digits = [name for name in now if rounded(now[name]) != rounded(before.get(name))]
    print(f"{len(now)} cases; differ bit for bit: {len(bits)}; differ at 12 digits: {len(digits)}")
    for name in bits:
        mark = "12 digits" if name in digits else "last bits only"
        print(f"  {name}: {mark}")
    if digits:
        raise SystemExit(1)


if __name__ == "__main__":
    main()
