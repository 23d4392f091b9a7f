"""Find the heptagonal prism of the paper's Section 5 (Table 1) by a deterministic search.

Run ``python scenarios/objects/design_paper_example.py [--full] [--png FILE]``.

The paper gives Table 1 (the 16 triples of side faces that pass §3.1, their
types and thumbs) but not the object. This script searches a heptagon whose
side faces reproduce Table 1 through the §3.1 rules, and prints the outline,
the height and the match table checked with the project's own code.

The search works in three deterministic stages. ``--full`` runs all three;
without it, stages 1 and 2 start from their recorded results (from the
exploratory runs of the same algorithms; a ``--full`` run may land on another,
equivalent start), and only stage 3 runs (a few minutes):

1. Angles. With coplanar normals φ = 0, so only the directions of the
   inward normals decide the types and thumbs. A seeded annealing finds
   seven normal angles (face #4 at 0) for which every Table 1 row gets its
   type and thumb and every non-parallel row spans the plane.
2. Boundary order. For those angles, every cyclic order of the seven edges
   with total turning +360° is tried with random edge lengths closing the
   polygon; the best order is kept. Convex orders cannot work: four absent
   triples ({2,5,6}, {2,5,7}, {2,6,7}, {4,6,7}) pass on angles alone and
   must be removed by the nested-projection or half-space rules, which a
   convex outline cannot provide for all of them.
3. Refinement. Angles and lengths are annealed with the order fixed, the
   objective being: Table 1 mismatches, the §3.2 facts of Section 5, then
   robustness margins and the fit of the widths to Table 2's U_ob^s areas.
"""

from __future__ import annotations

import argparse
import itertools
import sys

import numpy as np
from shapely.geometry import Polygon

MU = 0.36
ALPHA = np.arctan(MU)
COS_ALPHA = np.cos(ALPHA)
NP, DOUBLE, SIMPLE = 0, 1, 2
KIND_NAMES = ("non-parallel", "double-opposite-parallel", "simple-opposite-parallel")
TRIPLES = list(itertools.combinations(range(1, 8), 3))

TABLE_1 = {
    (1, 2, 4): (SIMPLE, 1),
    (1, 2, 5): (NP, 5),
    (1, 2, 7): (SIMPLE, 2),
    (1, 3, 4): (SIMPLE, 1),
    (1, 3, 5): (NP, 3),  # the paper's table says simple; its text and Table 1 itself imply NP
    (1, 3, 7): (NP, 3),
    (1, 4, 5): (SIMPLE, 1),
    (1, 4, 6): (DOUBLE, 4),
    (1, 4, 7): (SIMPLE, 4),
    (2, 3, 7): (SIMPLE, 7),
    (2, 4, 6): (SIMPLE, 6),
    (2, 4, 7): (SIMPLE, 7),
    (3, 4, 6): (SIMPLE, 6),
    (3, 5, 6): (NP, 6),
    (3, 6, 7): (NP, 3),
    (4, 5, 6): (SIMPLE, 6),
}
"""Paper face numbers -> (type, thumb), {1,3,5} read as non-parallel."""

U_OB_S = {1: 26.25, 5: 21.75, 2: 16.80, 4: 25.95}
"""Table 2's area(U_ob^s) in cm² by thumb: height x the heptagon's width along the thumb edge."""
AREA_CM2 = 32.0

RECORDED_ANGLES_DEG = (173.0, 66.6, 40.0, 0.0, 286.2, 161.4, 260.0)
"""Stage 1's result (normal angles of faces #1..#7), the start of stages 2 and 3."""
RECORDED_ORDER = (4, 5, 3, 2, 1, 6, 7)
"""Stage 2's result: the paper numbers of the edges in counter-clockwise boundary order."""


# ----------------------------------------------------------------------------- §3.1 on angles
def angle_table(theta: np.ndarray) -> list[tuple]:
    """Per triple: (triple, passes on angles, kind, thumb, finger a, finger b, margins in rad).

    The margins are the distances of the deciding quantities from their
    thresholds: the opposite-parallel test of each pair, the closest-pair
    choice of the thumb, and (non-parallel) the spanning test.
    """
    normals = {k: np.array([np.cos(theta[k - 1]), np.sin(theta[k - 1])]) for k in range(1, 8)}
    rows = []
    for triple in TRIPLES:
        pairs = list(itertools.combinations(triple, 2))
        angle = {p: np.arccos(np.clip(normals[p[0]] @ normals[p[1]], -1, 1)) for p in pairs}
        opposite = {p: np.pi - angle[p] < ALPHA for p in pairs}
        count = sum(opposite.values())
        kind = NP if count == 0 else SIMPLE if count == 1 else DOUBLE
        ranked = sorted(pairs, key=lambda p: angle[p])
        closest = ranked[0]
        thumb = next(x for x in triple if x not in closest)
        margins = [abs(np.pi - angle[p] - ALPHA) for p in pairs]
        passes = True
        if kind == NP:
            directions = sorted(np.arctan2(normals[x][1], normals[x][0]) for x in triple)
            gaps = np.diff(np.r_[directions, directions[0] + 2 * np.pi])
            passes = gaps.max() - 2 * ALPHA < np.pi
            margins.append(abs(gaps.max() - 2 * ALPHA - np.pi))
        if passes:
            margins.append(angle[ranked[1]] - angle[closest])
        rows.append((triple, passes, kind, thumb, closest[0], closest[1], min(margins)))
    return rows


def top_face_pairs(theta: np.ndarray) -> list[tuple[int, int]]:
    """Non-opposite-parallel side pairs that pass the φ test with the top face #9.

    With n9 vertical, the tip plane of (n_a, n_b, n9) is at distance r / sqrt(1 + r²)
    from the origin, r = |n_a + n_b| / 2: φ < α once n_a, n_b are within about
    42° of antiparallel. The paper says #9 passes with no pair; for the
    opposite-parallel pairs (within 19.8°) that cannot hold, for the others it can.
    """
    normals = np.column_stack([np.cos(theta), np.sin(theta)])
    pairs = []
    for a, b in itertools.combinations(range(1, 8), 2):
        dot = normals[a - 1] @ normals[b - 1]
        r = np.linalg.norm(normals[a - 1] + normals[b - 1]) / 2
        if -dot <= COS_ALPHA and r / np.sqrt(1 + r * r) < np.sin(ALPHA) + 0.01:
            pairs.append((a, b))
    return pairs


def angle_mismatches(theta: np.ndarray) -> int:
    """Table 1 rows whose type, thumb or spanning test the angles get wrong."""
    got = {row[0]: (row[2], row[3]) for row in angle_table(theta) if row[1]}
    return sum(got.get(triple) != value for triple, value in TABLE_1.items())


def stage_angles(seed: int = 1) -> np.ndarray:
    """Stage 1: seeded annealing of the seven normal angles (face #4 fixed at 0)."""
    rng = np.random.default_rng(seed)
    best = None
    for _ in range(200):
        x = rng.uniform(0, 2 * np.pi, 7)
        x[3] = 0
        score = angle_mismatches(x)
        for _ in range(3000):
            y = x + np.where(np.arange(7) == rng.integers(7), rng.normal() * 0.2, 0.0)
            y[3] = 0
            trial = angle_mismatches(y)
            if trial <= score:
                x, score = y, trial
        if best is None or score < best[0]:
            best = (score, x % (2 * np.pi))
        if score == 0:
            break
    return best[1]


# ----------------------------------------------------------------------------- polygon and rules
def tangents(theta: np.ndarray) -> np.ndarray:
    """Counter-clockwise edge directions t = (n_y, -n_x) of inward normals n at ``theta``."""
    return np.column_stack([np.sin(theta), -np.cos(theta)])


def polygon(theta: np.ndarray, lengths: np.ndarray, order: tuple[int, ...]) -> np.ndarray | None:
    """Vertices of the closed outline with edges ``order`` (paper numbers), or None if invalid.

    The lengths are projected on the closure constraint sum L_i t_i = 0; the
    outline must be simple, counter-clockwise, with no edge under 3 % of the longest.
    """
    t = tangents(theta)[np.array(order) - 1]
    a = t.T
    lengths = lengths - a.T @ np.linalg.solve(a @ a.T, a @ lengths)
    if lengths.min() < 0.03 * lengths.max():
        return None
    vertices = np.vstack([[0.0, 0.0], np.cumsum(lengths[:, None] * t, axis=0)[:-1]])
    shape = Polygon(vertices)
    if not shape.is_valid or shape.area <= 0 or not shape.exterior.is_ccw:
        return None
    return vertices


def edge_map(vertices: np.ndarray, order: tuple[int, ...]) -> dict[int, tuple]:
    """Paper number -> (start, end) of its edge."""
    n = len(vertices)
    return {order[i]: (vertices[i], vertices[(i + 1) % n]) for i in range(n)}


def interval(edges: dict, face: int, direction: np.ndarray) -> np.ndarray:
    """The projection of an edge on ``direction``, as a sorted pair."""
    return np.sort([direction @ edges[face][0], direction @ edges[face][1]])


def nesting_margin(i1: np.ndarray, i2: np.ndarray) -> float:
    """> 0: one interval is inside the other, by the smallest gap not shared by construction.

    < 0: neither is inside, by how little the lesser protrusion is. A shared
    endpoint (adjacent edges) is nested there by construction, exactly.
    """
    best = -np.inf
    for inner, outer in ((i1, i2), (i2, i1)):
        gaps = np.array([inner[0] - outer[0], outer[1] - inner[1]])
        if gaps.min() > -1e-12:
            free = gaps[np.abs(gaps) > 1e-12]
            return float(free.min()) if len(free) else 0.0
        best = max(best, float(gaps.min()))
    return best


def classify(vertices: np.ndarray, order: tuple[int, ...], rows: list[tuple]):
    """§3.1 on the outline: the kept triples and the smallest length margin of a decision."""
    edges = edge_map(vertices, order)
    kept, margins = {}, []
    for triple, passes, kind, thumb, fa, fb, _ in rows:
        if not passes:
            continue
        start, end = edges[thumb]
        t = (end - start) / np.linalg.norm(end - start)
        n = np.array([-t[1], t[0]])
        fronts = [max(n @ (edges[f][0] - start), n @ (edges[f][1] - start)) for f in (fa, fb)]
        margins += [abs(h) for h in fronts]
        if min(fronts) <= 0:
            continue
        if kind != DOUBLE:
            nest = nesting_margin(interval(edges, fa, t), interval(edges, fb, t))
            margins.append(abs(nest))
            if nest >= 0:
                continue
        kept[triple] = (kind, thumb)
    return kept, min(margins)


def mismatches(kept: dict) -> list[tuple]:
    """(triple, Table 1's (kind, thumb) or None, ours or None) for every disagreement."""
    rows = []
    for triple in sorted(set(kept) | set(TABLE_1)):
        if TABLE_1.get(triple) != kept.get(triple):
            rows.append((triple, TABLE_1.get(triple), kept.get(triple)))
    return rows


def strips(edges: dict, faces: tuple[int, ...]) -> Polygon:
    """The common part of the strips swept by the edges along their normals (both ways)."""
    region = None
    for face in faces:
        start, end = edges[face]
        t = (end - start) / np.linalg.norm(end - start)
        n = np.array([-t[1], t[0]])
        low, high = np.sort([t @ start, t @ end])
        strip = Polygon([low * t - 50 * n, high * t - 50 * n, high * t + 50 * n, low * t + 50 * n])
        region = strip if region is None else region.intersection(strip)
    return region


def section_5_facts(vertices: np.ndarray, order: tuple[int, ...]) -> list[tuple[str, float]]:
    """The §3.2 outcomes of Section 5 as (name, margin): satisfied iff margin > 0.

    Rejected: {2,4,6}, {3,4,6}, {4,5,6} (edges #4 and #6 disjoint along #6) and
    {3,5,6} (no common point of the strips of #3, #5, #6). Accepted (Table 2):
    the simple sets' thumb overlaps its partner, {1,4,6}'s hull of the fingers
    overlaps the thumb, the non-parallel sets' strips meet.
    """
    edges = edge_map(vertices, order)

    def along(face: int) -> np.ndarray:
        start, end = edges[face]
        return (end - start) / np.linalg.norm(end - start)

    def overlap(i: np.ndarray, j: np.ndarray) -> float:
        return min(i[1], j[1]) - max(i[0], j[0])

    facts = [
        (
            "{x,4,6}: #4, #6 disjoint along #6",
            -overlap(*(interval(edges, f, along(6)) for f in (4, 6))),
        ),
    ]
    region = strips(edges, (3, 5, 6))
    facts.append(("{3,5,6}: strips empty", 1e3 if region.is_empty else -np.sqrt(region.area)))
    for triple in ((1, 2, 5), (1, 3, 5), (1, 3, 7), (3, 6, 7)):
        region = strips(edges, triple)
        facts.append(
            (f"{set(triple)}: strips meet", -1.0 if region.is_empty else np.sqrt(region.area))
        )
    for triple, partner, thumb in (
        ((1, 2, 4), 4, 1), ((1, 3, 4), 4, 1), ((1, 4, 5), 4, 1), ((1, 4, 7), 1, 4),
        ((1, 2, 7), 7, 2), ((2, 3, 7), 2, 7), ((2, 4, 7), 2, 7),
    ):  # fmt: skip
        t = along(thumb)
        facts.append(
            (
                f"{set(triple)}: A3 meets partner",
                overlap(interval(edges, partner, t), interval(edges, thumb, t)),
            )
        )
    t = along(4)
    i1, i6 = interval(edges, 1, t), interval(edges, 6, t)
    hull = np.array([min(i1[0], i6[0]), max(i1[1], i6[1])])
    facts.append(("{1,4,6}: U meets A3", overlap(hull, interval(edges, 4, t))))
    return facts


def widths(vertices: np.ndarray, order: tuple[int, ...]) -> dict[int, float]:
    """The outline's extent along each edge direction (U_ob^s = height x this)."""
    edges = edge_map(vertices, order)
    result = {}
    for face, (start, end) in edges.items():
        t = (end - start) / np.linalg.norm(end - start)
        result[face] = float(np.ptp(vertices @ t))
    return result


def fit_height(width: dict[int, float]) -> tuple[float, float]:
    """Least-squares height (cm) for Table 2's U_ob^s, and the rms relative error."""
    w = np.array([width[k] for k in U_OB_S])
    u = np.array(list(U_OB_S.values()))
    h = float((w * u / u**2).sum() / (w**2 / u**2).sum())
    return h, float(np.sqrt(np.mean((h * w / u - 1) ** 2)))


# ----------------------------------------------------------------------------- stages 2 and 3
def stage_order(theta: np.ndarray, samples: int = 40, seed: int = 2) -> tuple[int, ...]:
    """Stage 2: the cyclic edge order (face #4 first) with the fewest Table 1 mismatches."""
    rng = np.random.default_rng(seed)
    rows = angle_table(theta)
    direction = np.arctan2(*tangents(theta).T[::-1])
    best = (np.inf, None)
    for rest in itertools.permutations((1, 2, 3, 5, 6, 7)):
        order = (4, *rest)
        a = direction[np.array(order) - 1]
        turns = (np.diff(np.r_[a, a[0]]) + np.pi) % (2 * np.pi) - np.pi
        if abs(turns.sum() - 2 * np.pi) > 1e-6:
            continue
        for lengths in rng.uniform(0.1, 1.0, (samples, 7)):
            vertices = polygon(theta, lengths, order)
            if vertices is None:
                continue
            count = len(mismatches(classify(vertices, order, rows)[0]))
            if count < best[0]:
                best = (count, order)
    return best[1]


def objective(theta: np.ndarray, lengths: np.ndarray, order: tuple[int, ...]) -> float:
    """Lower is better: 100 per Table 1 mismatch, 10 per failed fact, then margins and fit."""
    vertices = polygon(theta, lengths, order)
    if vertices is None:
        return 1e6
    size = np.sqrt(Polygon(vertices).area)
    rows = angle_table(theta)
    kept, length_margin = classify(vertices, order, rows)
    facts = section_5_facts(vertices, order)
    angle_margin = min(row[6] for row in rows)
    fact_margin = min(abs(value) for _, value in facts)
    robust = min(
        np.degrees(angle_margin) / 3.0, length_margin / size / 0.04, fact_margin / size / 0.04
    )
    _, fit = fit_height(widths(vertices, order))
    return (
        100 * len(mismatches(kept))
        + 10 * sum(value <= 0 for _, value in facts)
        + 50 * len(top_face_pairs(theta))
        - min(robust, 1.0)
        + 0.5 * fit
    )


def stage_refine(theta: np.ndarray, order: tuple[int, ...], seed: int = 3) -> tuple:
    """Stage 3: seeded annealing of angles and lengths with the order fixed."""
    rng = np.random.default_rng(seed)
    best = (np.inf, None, None)
    for _ in range(6):
        x, lengths = theta.copy(), rng.uniform(0.2, 1.0, 7)
        score, temperature = objective(x, lengths, order), 20.0
        for _ in range(2500):
            y, m = x.copy(), lengths.copy()
            if rng.random() < 0.4:
                y[rng.integers(7)] += rng.normal(0, 0.03)
                y[3] = 0.0
            else:
                m[rng.integers(7)] *= np.exp(rng.normal(0, 0.15))
            trial = objective(y, m, order)
            if trial <= score or rng.random() < np.exp((score - trial) / temperature):
                x, lengths, score = y, m, trial
            temperature = max(temperature * 0.995, 0.02)
        if score < best[0]:
            best = (score, x.copy(), lengths.copy())
    return best


def finish(theta: np.ndarray, lengths: np.ndarray, order: tuple[int, ...]) -> tuple:
    """Scale to 32 cm², centre on the centroid, round to 0.01 mm; the fitted height in cm."""
    vertices = polygon(theta, lengths, order)
    shape = Polygon(vertices)
    vertices = (vertices - np.array(shape.centroid.coords[0])) * np.sqrt(AREA_CM2 / shape.area)
    vertices = np.round(vertices, 3)  # cm, i.e. 0.01 mm
    height, fit = fit_height(widths(vertices, order))
    return vertices, round(float(np.clip(height, 3.0, 12.0)), 2), fit  # a hand's range


def report(vertices: np.ndarray, order: tuple[int, ...], height: float) -> None:
    """Print the outline and the Table 1 comparison through the project's own code."""
    from fcgrasp.paper_example import compare_with_table_1, paper_example_mesh

    print("order (paper numbers, counter-clockwise):", order)
    print("outline (cm), vertex i starts edge order[i]:")
    for vertex in vertices:
        print(f"    [{vertex[0]:.3f}, {vertex[1]:.3f}],")
    print(f"height: {height} cm")
    for name, value in section_5_facts(vertices, order):
        print(f"  {'ok ' if value > 0 else 'NO '} {name} (margin {value:.3f} cm)")
    w = widths(vertices, order)
    for thumb, area in U_OB_S.items():
        print(f"  U_ob^s thumb #{thumb}: paper {area:.2f} cm², ours {height * w[thumb]:.2f} cm²")
    mesh = paper_example_mesh(vertices / 100, order, height / 100)
    print("Table 1 through fcgrasp.orientation (+ nesting exclusion):")
    for line in compare_with_table_1(mesh):
        print("   ", line)


def plot(vertices: np.ndarray, order: tuple[int, ...], path: str) -> None:
    """Draw the heptagon (cm) with each side's paper number and inward normal."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(figsize=(6, 6))
    closed = np.vstack([vertices, vertices[:1]])
    axes.fill(closed[:, 0], closed[:, 1], color="#dde8f4")
    axes.plot(closed[:, 0], closed[:, 1], color="#1f4e79", lw=2)
    for face, (start, end) in edge_map(vertices, order).items():
        t = (end - start) / np.linalg.norm(end - start)
        n = np.array([-t[1], t[0]])
        middle = (start + end) / 2
        axes.annotate("", middle + 1.0 * n, middle, arrowprops={"arrowstyle": "->", "color": "C3"})
        axes.text(*(middle - 0.45 * n), f"#{face}", ha="center", va="center", fontsize=12)
    axes.set_aspect("equal")
    axes.set_xlabel("x (cm)")
    axes.set_ylabel("y (cm)")
    axes.set_title("Section 5 object: heptagon (32 cm²), side faces #1-#7, inward normals")
    axes.grid(alpha=0.3)
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--full", action="store_true", help="rerun stages 1 and 2 (minutes)")
    parser.add_argument("--seed", type=int, default=3, help="seed of stage 3")
    parser.add_argument("--png", help="also draw the outline into this PNG file")
    args = parser.parse_args(argv)
    theta = np.radians(RECORDED_ANGLES_DEG)
    order = RECORDED_ORDER
    if args.full:
        theta = stage_angles()
        print("stage 1 angles (deg):", np.round(np.degrees(theta), 2).tolist())
        order = stage_order(theta)
        print("stage 2 order:", order)
    score, theta, lengths = stage_refine(theta, order, args.seed)
    print(f"stage 3 objective {score:.4f}; angles (deg):", np.round(np.degrees(theta), 2).tolist())
    vertices, height, _ = finish(theta, lengths, order)
    report(vertices, order, height)
    if args.png:
        plot(vertices, order, args.png)
    return 0


if __name__ == "__main__":
    sys.exit(main())
