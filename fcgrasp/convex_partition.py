"""A non-convex face as few convex pieces: Hertel–Mehlhorn over its triangulation.

The planner's region kernel (:mod:`fcgrasp.convex`) intersects faces piece by
piece, so a set's cost grows with the product of its faces' piece counts. A
patch of a tessellated surface has tens of triangles; Hertel and Mehlhorn's
greedy merge removes every diagonal whose two sides still form a convex
polygon, which leaves at most four times the minimum number of convex pieces
(Hertel & Mehlhorn 1983) and, on random_urdfs objects, about half as many
pieces as triangles (object 976: 716 triangles, 375 pieces; its plan 2.99 →
1.84 s). The pieces tile the same region as the triangles, vertex for vertex.
"""

from __future__ import annotations

import numpy as np

Ring = list[tuple[float, float]]


def convex_partition(triangles: np.ndarray) -> tuple[Ring, ...]:
    """Convex counter-clockwise pieces of the region that (t, 3, 2) ``triangles`` tile.

    Triangles that share an edge are merged while the union stays strictly
    convex at both ends of the removed edge; diagonals are tried longest first
    (then by vertex order), so the result is deterministic. A triangle of no
    area is never merged and stays a piece of its own.
    """
    points, index = np.unique(triangles.reshape(-1, 2), axis=0, return_inverse=True)
    rings: dict[int, list[int]] = {}
    for number, corners in enumerate(index.reshape(-1, 3).tolist()):
        a, b, c = (points[k] for k in corners)
        turn = _turn(a, b, c)
        rings[number] = corners if turn >= 0 else corners[::-1]
    owner = {
        (ring[k], ring[(k + 1) % 3]): number
        for number, ring in rings.items()
        if _turn(*(points[k] for k in ring)) > 0
        for k in range(3)
    }
    for a, b in _diagonals(owner, points):
        first, second = owner.get((a, b)), owner.get((b, a))
        if first is None or second is None or first == second:
            continue
        merged = _merge(rings[first], rings[second], a, b, points)
        if merged is None:
            continue
        del owner[(a, b)], owner[(b, a)]
        for k, vertex in enumerate(merged):
            owner[(vertex, merged[(k + 1) % len(merged)])] = first
        rings[first] = merged
        del rings[second]
    return tuple([(float(x), float(y)) for x, y in points[ring]] for ring in rings.values())


def _diagonals(owner: dict[tuple[int, int], int], points: np.ndarray) -> list[tuple[int, int]]:
    """The edges two triangles share, once each, longest first."""
    shared = [(a, b) for a, b in owner if a < b and (b, a) in owner]
    lengths = [float(np.sum((points[a] - points[b]) ** 2)) for a, b in shared]
    return [edge for _, edge in sorted(zip(lengths, shared, strict=True), key=_longest_first)]


def _longest_first(item: tuple[float, tuple[int, int]]) -> tuple[float, tuple[int, int]]:
    return -item[0], item[1]


def _merge(
    first: list[int], second: list[int], a: int, b: int, points: np.ndarray
) -> list[int] | None:
    """The ring of ``first`` (holding edge a→b) and ``second`` (b→a) without that edge,
    or None when it would not be strictly convex at a or b."""
    i = first.index(b)
    head = first[i:] + first[:i]  # b ... a
    j = second.index(a)
    tail = second[j:] + second[:j]  # a ... b
    at_a = _turn(points[head[-2]], points[a], points[tail[1]])
    at_b = _turn(points[tail[-2]], points[b], points[head[1]])
    if at_a <= 0 or at_b <= 0:
        return None
    return head + tail[1:-1]


def _turn(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> float:
    """Twice the signed area of triangle abc (positive: counter-clockwise)."""
    return float((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
