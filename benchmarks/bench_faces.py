"""Face extraction on 20,000-triangle meshes: ``python benchmarks/bench_faces.py``.

Two meshes of about 20,000 triangles, written to a temporary OBJ file and loaded
with :func:`fcgrasp.loading.load_polyhedron` (reading, vertex merging,
validation, face grouping and face polygons):

- ``icosphere``: ``trimesh.creation.icosphere(subdivisions=5)``, 20,480
  triangles, no two coplanar: every triangle is its own face (the worst case
  for the number of faces);
- ``gridded box``: a 10 x 6 x 4 cm box whose sides are 41 x 41 grids of
  squares, 20,172 triangles grouping into 6 faces (a CAD export).

Columns: ``load (s)`` the whole :func:`load_polyhedron` (the target, under
0.5 s) and its rate in triangles per second; ``faces (s)`` fcgrasp's grouping
alone (``group_faces`` + ``build_faces``, adjacency included) and, in the same
run as the baseline, ``trimesh facets (s)``: trimesh's own coplanar grouping
``mesh.facets`` (groups of triangles only, no polygons, normals or centroids).
Both grouping timings start from a fresh, uncached copy of the loaded mesh.
Each time is the median of 5 runs.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import trimesh

from fcgrasp.faces import DEFAULT_ANGLE_TOLERANCE, build_faces, group_faces
from fcgrasp.loading import load_polyhedron

TARGET_SECONDS = 0.5


def gridded_box(size: tuple[float, float, float], cells: int) -> trimesh.Trimesh:
    """A box centred at the origin whose six sides are ``cells`` x ``cells`` grids of squares."""
    steps = np.linspace(-0.5, 0.5, cells + 1)
    u, v = (grid.ravel() for grid in np.meshgrid(steps, steps, indexing="ij"))
    index = np.arange((cells + 1) ** 2).reshape(cells + 1, cells + 1)
    a, b = index[:-1, :-1].ravel(), index[1:, :-1].ravel()
    c, d = index[1:, 1:].ravel(), index[:-1, 1:].ravel()
    square = np.vstack([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
    vertices, triangles, offset = [], [], 0
    for axis in range(3):
        for sign in (-1.0, 1.0):
            # The grid spans the two other axes (in cyclic order), so it winds CCW about +axis.
            points = np.empty((len(u), 3))
            points[:, axis] = 0.5 * sign
            points[:, (axis + 1) % 3], points[:, (axis + 2) % 3] = u, v
            vertices.append(points)
            triangles.append((square if sign > 0 else square[:, ::-1]) + offset)
            offset += len(points)
    mesh = trimesh.Trimesh(np.vstack(vertices) * size, np.vstack(triangles), process=False)
    mesh.merge_vertices()  # weld the sides along the box's edges
    return mesh


def median_seconds(work: Callable[[], object], repeats: int) -> float:
    """The median wall time of ``repeats`` calls of ``work``."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        work()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="runs per timing (median)")
    args = parser.parse_args()
    meshes = {
        "icosphere": trimesh.creation.icosphere(subdivisions=5, radius=0.05),
        "gridded box": gridded_box((0.10, 0.06, 0.04), 41),
    }
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        for name, mesh in meshes.items():
            path = Path(folder) / (name.replace(" ", "_") + ".obj")
            mesh.export(path)
            load_polyhedron(path)  # warm-up: imports and file cache
            polyhedron = load_polyhedron(path)
            seconds = median_seconds(lambda path=path: load_polyhedron(path), args.repeats)

            def fresh(polyhedron=polyhedron) -> trimesh.Trimesh:
                return trimesh.Trimesh(polyhedron.vertices, polyhedron.triangles, process=False)

            def ours(fresh=fresh) -> tuple:
                mesh = fresh()
                return build_faces(mesh, group_faces(mesh, DEFAULT_ANGLE_TOLERANCE))

            grouping = median_seconds(ours, args.repeats)
            baseline = median_seconds(lambda fresh=fresh: fresh().facets, args.repeats)
            counts = (len(polyhedron.triangles), len(polyhedron.faces))
            rows.append((name, *counts, seconds, grouping, baseline))
    print(
        f"{'mesh':<12} {'triangles':>9} {'faces':>6} {'load (s)':>9} {'triangles/s':>12} "
        f"{'faces (s)':>10} {'trimesh facets (s)':>19}  target: load < {TARGET_SECONDS} s"
    )
    for name, triangles, faces, seconds, grouping, baseline in rows:
        verdict = "met" if seconds < TARGET_SECONDS else "MISSED"
        print(
            f"{name:<12} {triangles:>9} {faces:>6} {seconds:>9.3f} {triangles / seconds:>12,.0f} "
            f"{grouping:>10.3f} {baseline:>19.3f}  {verdict}"
        )


if __name__ == "__main__":
    main()
