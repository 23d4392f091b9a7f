"""Fit the Section 5 object to the paper's Table 2 through the project's own §3.3 code.

Run ``python scenarios/objects/fit_paper_example.py [--fit STEPS] [--convex] [--markdown]``.

``design_paper_example.py`` finds outlines that give Table 1 (§3.1). This script
takes the outline (seven normal angles, seven edge lengths, the boundary order of
the shipped object), the prism's height and the centre of mass as parameters, runs
the unmodified planner on the prism (faces #8 and #9 excluded, 1 mm security
distance: the command of docs/paper_example.md) and compares the measures of
§3.3 with Table 2's 108 numbers (READING-NOTES.md decodes the columns):
d1^s, d1^p, d2^s, d2^p, d3^p, d4^p, area(P^p), area(F^s), area(U_ob^s).

* ``--fit STEPS``: a seeded annealing from the shipped object (``--seed``);
  objective: Table 1 rows (30 each), the ranking of Table 3's first two sets
  ({1,3,5}, {1,4,6}), then the numbers (a capped squared log-ratio each, minus
  half a point per number within 15 %). Prints the parameters found.
* ``--convex``: the evidence that no convex heptagon gives Table 1 under the
  project's §3.1 readings, for either non-parallel test (the frictional one the
  planner uses, and the paper's literal "origin inside the tip triangle"): seeded
  samples of normal angles satisfying Table 1 on angles alone, then, for each, a
  mixed-integer LP over the convex outline's edge lengths that asks the absent
  triples to be nested along their thumb and Table 1's rows not to be.
* ``--markdown``: the per-number table and the ranking for docs/paper_example.md.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import sys

import numpy as np
from design_paper_example import ALPHA, DOUBLE, NP, TABLE_1, angle_table, classify, polygon
from shapely.geometry import Point, Polygon

from fcgrasp.paper_example import TABLE_2, U_OB_P

COLUMNS = ("d1_s", "d1_p", "d2_s", "d2_p", "d3_p", "d4_p", "area_p", "area_f_s", "area_u_ob_s")
HEADS = ("d1^s", "d1^p", "d2^s", "d2^p", "d3^p", "d4^p", "P^p", "F^s", "U_ob^s")
AREAS = {"area_p", "area_f_s", "area_u_ob_s"}

TABLE_3_Q = {
    (1, 2, 4): 0.2202, (1, 2, 5): 0.1535, (1, 2, 7): 0.0, (1, 3, 4): 0.3679,
    (1, 3, 5): 0.7456, (1, 3, 7): 0.0552, (1, 4, 5): 0.3561, (1, 4, 6): 0.6965,
    (1, 4, 7): 0.1562, (2, 3, 7): 0.1617, (2, 4, 7): 0.3168, (3, 6, 7): 0.0863,
}  # fmt: skip
"""Table 3's Q."""

PREVIOUS_ANGLES_DEG = (176.1967, 65.5430, 44.5541, 0.0, 289.3056, 162.2351, 262.1165)
"""Normal angles of #1-#7 of the previous (non-convex) reconstruction: the fit's start."""

PREVIOUS_ORDER = (4, 5, 3, 2, 1, 6, 7)
"""Its counter-clockwise order of the sides."""

CONVEX_ORDER = (4, 3, 2, 6, 1, 7, 5)
"""The counter-clockwise order of the sides of a convex outline with Table 1's normals."""

WITHIN = 0.15
"""The issue's tolerance on a number: 15 % of the paper's."""

SECURITY_DISTANCE = 0.001
"""The docs command's --security-distance (m)."""


@dataclasses.dataclass(frozen=True)
class Candidate:
    """An object: normal angles (deg, #1-#7), edge lengths, boundary order, height, c_m offset.

    The outline is scaled so that its convex hull, U_ob^p, is Table 2's 32 cm², and
    centred on its centroid; ``com`` (cm) is the
    centre of mass relative to the centroid at half height.
    """

    angles: tuple[float, ...]
    lengths: tuple[float, ...]
    order: tuple[int, ...]
    height: float
    com: tuple[float, float, float]

    def outline(self) -> np.ndarray | None:
        """The outline (cm, counter-clockwise, centred), or None if it does not close simply."""
        by_edge = np.asarray(self.lengths)[np.array(self.order) - 1]  # polygon() takes edge order
        vertices = polygon(np.radians(self.angles), by_edge, self.order)
        if vertices is None:
            return None
        shape = Polygon(vertices)
        centre = np.array(shape.centroid.coords[0])
        return (vertices - centre) * np.sqrt(U_OB_P / shape.convex_hull.area)

    def center_of_mass(self) -> np.ndarray:
        """c_m in cm, in the prism's frame (bottom at z = 0)."""
        return np.array([self.com[0], self.com[1], self.height / 2 + self.com[2]])


def polyhedron_of(outline_cm: np.ndarray, order, height_cm: float, com_cm: np.ndarray):
    """The prism (faces numbered as the paper's) with the given centre of mass, in metres."""
    from fcgrasp.loading import polyhedron_from_arrays
    from fcgrasp.paper_example import paper_example_mesh

    mesh = paper_example_mesh(outline_cm / 100, tuple(order), height_cm / 100)
    poly = polyhedron_from_arrays(mesh.vertices, mesh.faces)
    return dataclasses.replace(poly, center_of_mass=np.asarray(com_cm, dtype=float) / 100)


def planner_table(poly) -> tuple[dict, list, dict]:
    """The planner's Table 2 (cm, cm²; None outside F), its ranking and its qualities."""
    from fcgrasp.paper_example import MU
    from fcgrasp.planner import plan

    result = plan(poly.with_support_faces([7, 8]), MU, security_distance=SECURITY_DISTANCE)
    table, ranking, quality = {}, [], {}
    for ranked in result.ranking:
        key = tuple(sorted(i + 1 for i in ranked.face_set.ids))
        if ranked.quality is None:
            continue
        measures = ranked.quality.measures
        values = [getattr(measures, column) for column in COLUMNS]
        table[key] = [
            None if v is None else float(v) * (1e4 if c in AREAS else 100)
            for v, c in zip(values, COLUMNS, strict=True)
        ]
        ranking.append(key)
        quality[key] = ranked.quality
    return table, ranking, quality


def comparison(table: dict) -> list[tuple[tuple, int, float | None, float | None, bool]]:
    """Per number: (set, column, paper, ours, within 15 %); a "-" matches a "-"."""
    rows = []
    for key, paper in TABLE_2.items():
        ours = table.get(key)
        for column, value in enumerate(paper):
            got = None if ours is None else ours[column]
            if value is None:
                ok = ours is not None and got is None
            else:
                ok = got is not None and abs(got - value) <= WITHIN * value
            rows.append((key, column, value, got, ok))
    return rows


def table_1_mismatches(candidate: Candidate, outline: np.ndarray) -> tuple[int, int]:
    """(Table 1 rows wrong, absent triples present) by the 2-D §3.1 rules of the design."""
    kept, _ = classify(outline, candidate.order, angle_table(np.radians(candidate.angles)))
    wrong = sum(kept.get(triple) != value for triple, value in TABLE_1.items())
    return wrong, len(set(kept) - set(TABLE_1))


def objective(candidate: Candidate) -> float:
    """Lower is better (module docstring)."""
    outline = candidate.outline()
    if outline is None or not 0.8 <= candidate.height <= 12:
        return 1e6
    com = candidate.center_of_mass()
    hull = Polygon(outline).convex_hull.buffer(-0.05)
    if not hull.contains(Point(com[0], com[1])) or abs(candidate.com[2]) > 0.45 * candidate.height:
        return 1e6
    wrong, extra = table_1_mismatches(candidate, outline)
    table, ranking, quality = planner_table(
        polyhedron_of(outline, candidate.order, candidate.height, com)
    )
    ranking = [key for key in ranking if 9 not in key]
    total = 30.0 * wrong + 2.0 * extra + 5.0 * len(set(TABLE_2) - set(ranking))
    total += 3.0 * len(set(ranking) - set(TABLE_2))  # accepted sets Table 2 does not list
    total += ranking_penalty(ranking, {key: q.total for key, q in quality.items()})
    for _, _, paper, ours, ok in comparison(table):
        if paper is None or ours is None or ours <= 0:
            total += 0.0 if ok else 1.0
        else:
            total += min((np.log(ours / paper) / np.log(1 + WITHIN)) ** 2, 4.0) / 4.0
        total -= 0.5 * ok
    return total


def ranking_penalty(ranking: list, q: dict) -> float:
    """0 when {1,3,5} is first and {1,4,6} second by a clear Q margin (0.02), both Q > 0."""
    rest = max((q[key] for key in ranking if key not in ((1, 3, 5), (1, 4, 6))), default=0.0)
    first, second = q.get((1, 3, 5), 0.0), q.get((1, 4, 6), 0.0)
    gaps = (first - second - 0.02, second - rest - 0.02, second - 0.05)
    return sum(20.0 * max(-gap, 0.0) + 3.0 * (gap < 0) for gap in gaps)


def anneal(
    start: Candidate, seed: int, steps: int, uniform: bool = False
) -> tuple[float, Candidate]:
    """Seeded annealing of angles (#4 fixed at 0°), log lengths, height and c_m.

    ``uniform``: c_m stays the uniform solid's (the centroid at half height).
    """
    rng = np.random.default_rng(seed)
    vector = np.r_[start.angles, np.log(start.lengths), start.height, start.com]
    sigma = np.r_[
        np.full(7, 1.0), np.full(7, 0.1), 0.08, np.array([0.1, 0.1, 0.05]) * (not uniform)
    ]

    def candidate(x: np.ndarray) -> Candidate:
        return Candidate(
            tuple(x[:7]), tuple(np.exp(x[7:14])), start.order, float(x[14]), tuple(x[15:18])
        )

    score = objective(candidate(vector))
    best, temperature = (score, vector.copy()), 1.0
    for _ in range(steps):
        trial = vector.copy()
        for k in rng.choice(18, size=rng.integers(1, 3), replace=False):
            trial[k] += rng.normal() * sigma[k] * (k != 3)
        value = objective(candidate(trial))
        if value <= score or rng.random() < np.exp((score - value) / temperature):
            vector, score = trial, value
            if score < best[0]:
                best = (score, vector.copy())
        temperature = max(temperature * 0.998, 0.03)
    return best[0], candidate(best[1])


# ----------------------------------------------------------------------------- convexity
TRIPLES_0 = [tuple(k - 1 for k in t) for t in itertools.combinations(range(1, 8), 3)]
TABLE_1_0 = {tuple(k - 1 for k in t): (kind, thumb - 1) for t, (kind, thumb) in TABLE_1.items()}


def classify_angles(theta: np.ndarray, rule: str) -> dict:
    """§3.1 on angles for a batch (N, 7): triple -> (passes, kind, thumb, finger a, finger b).

    ``rule`` "friction": the planner's frictional spanning test of non-parallel sets;
    "literal": the paper's words, the origin inside the tip triangle (normals span).
    """
    out = {}
    for triple in TRIPLES_0:
        pairs = list(itertools.combinations(triple, 2))
        angle = np.stack(
            [np.abs((theta[:, a] - theta[:, b] + np.pi) % (2 * np.pi) - np.pi) for a, b in pairs],
            axis=1,
        )
        count = (np.pi - angle < ALPHA).sum(axis=1)
        kind = np.where(count == 0, NP, np.where(count == 1, 2, DOUBLE))
        closest = np.array(pairs)[angle.argmin(axis=1)]
        thumb = sum(triple) - closest.sum(axis=1)
        directions = np.sort(theta[:, list(triple)] % (2 * np.pi), axis=1)
        gaps = np.diff(np.c_[directions, directions[:, :1] + 2 * np.pi], axis=1)
        slack = 2 * ALPHA if rule == "friction" else 0.0
        passes = np.where(kind == NP, gaps.max(axis=1) - slack < np.pi, True)
        out[triple] = (passes, kind, thumb, closest[:, 0], closest[:, 1])
    return out


def table_1_angles(count: int, rule: str, rng) -> list[tuple[np.ndarray, list, list]]:
    """Angle samples giving every Table 1 row on angles, with the triples to nest and to keep.

    #4 at 0°; #1, #6 within α of 180°; #7 within α of #2 + 180°; #2 in (0°, 180°) (the
    mirror image covers the rest); #3, #5 anywhere. Absent double sets are refused (the
    nesting rule does not apply to them).
    """
    theta = np.zeros((count, 7))
    theta[:, 0] = np.pi + rng.uniform(-ALPHA, ALPHA, count)
    theta[:, 5] = np.pi + rng.uniform(-ALPHA, ALPHA, count)
    theta[:, 1] = rng.uniform(0, np.pi, count)
    theta[:, 6] = theta[:, 1] + np.pi + rng.uniform(-ALPHA, ALPHA, count)
    theta[:, 2] = rng.uniform(0, 2 * np.pi, count)
    theta[:, 4] = rng.uniform(0, 2 * np.pi, count)
    theta %= 2 * np.pi
    rows = classify_angles(theta, rule)
    ok = np.ones(count, dtype=bool)
    for triple, (kind, thumb) in TABLE_1_0.items():
        passes, kinds, thumbs, _, _ = rows[triple]
        ok &= passes & (kinds == kind) & (thumbs == thumb)
    for triple in set(TRIPLES_0) - set(TABLE_1_0):
        ok &= ~(rows[triple][0] & (rows[triple][1] == DOUBLE))
    samples = []
    for i in np.flatnonzero(ok):

        def entry(triple, i=i):
            return (triple, *(int(column[i]) for column in rows[triple][2:]))

        nest = [entry(t) for t in TRIPLES_0 if t not in TABLE_1_0 and rows[t][0][i]]
        keep = [entry(t) for t in TABLE_1_0 if TABLE_1_0[t][0] != DOUBLE]
        samples.append((theta[i], nest, keep))
    return samples


def convex_margin(theta: np.ndarray, nest: list, keep: list) -> float | None:
    """The best nesting margin (fraction of the perimeter) of a convex outline, by MILP.

    Edge lengths L (the convex order sorts the normals), closure, sum L = 1, each L >= 1 %.
    Each triple of ``nest``: one finger's interval along the thumb inside the other's by m;
    each of ``keep``: neither inside the other, by m. Binary choices with big-M.
    """
    from scipy.optimize import Bounds, LinearConstraint, milp

    order = list(np.argsort(theta))
    tangent = np.column_stack([np.sin(theta), -np.cos(theta)])

    def interval(face: int, thumb: int) -> tuple[np.ndarray, np.ndarray]:
        u = tangent[thumb]
        start = np.zeros(7)
        position = order.index(face)
        start[:position] = [tangent[order[j]] @ u for j in range(position)]
        end = start.copy()
        end[position] = tangent[face] @ u
        return (start, end) if tangent[face] @ u >= 0 else (end, start)

    binaries = len(nest) + 2 * len(keep)
    size = 8 + binaries
    rows, lower, upper = [], [], []

    def either(first: np.ndarray, second: np.ndarray, index: int) -> None:
        """first >= m when b = 1, second >= m when b = 0 (the b-th binary)."""
        for linear, sign in ((first, 1.0), (second, -1.0)):
            row = np.zeros(size)
            row[:7], row[7], row[8 + index] = linear, -1.0, -10.0 * sign
            rows.append(row)
            lower.append(-10.0 if sign > 0 else 0.0)
            upper.append(np.inf)

    tangents = np.array([tangent[f] for f in order]).T
    for linear, value in ((tangents[0], 0.0), (tangents[1], 0.0), (np.ones(7), 1.0)):
        rows.append(np.r_[linear, np.zeros(size - 7)])
        lower.append(value)
        upper.append(value)
    index = 0
    for _, thumb, a, b in nest:  # a in b (both ends, b = 1) or b in a (b = 0)
        (la, ha), (lb, hb) = interval(a, thumb), interval(b, thumb)
        for first, second in ((la - lb, lb - la), (hb - ha, ha - hb)):
            either(first, second, index)
        index += 1
    for _, thumb, a, b in keep:  # not a in b, and not b in a
        (la, ha), (lb, hb) = interval(a, thumb), interval(b, thumb)
        either(lb - la, ha - hb, index)
        either(la - lb, hb - ha, index + 1)
        index += 2
    cost = np.zeros(size)
    cost[7] = -1.0
    matrix = np.array(rows)
    result = milp(
        cost,
        constraints=LinearConstraint(matrix, lower, upper),
        integrality=np.r_[np.zeros(8), np.ones(binaries)],
        bounds=Bounds(
            np.r_[np.full(7, 0.01), -1.0, np.zeros(binaries)], np.r_[np.ones(8), np.ones(binaries)]
        ),
    )
    return float(result.x[7]) if result.status == 0 else None


def convex_evidence(seed: int = 4, draws: int = 2_000_000, tried: int = 40) -> None:
    """Print, per non-parallel rule, the best convex margins: all nestings, all but one, one.

    A margin <= 0 means no convex outline with those angles does it (the MILP's optimum).
    """
    for rule in ("friction", "literal"):
        rng = np.random.default_rng(seed)
        samples = table_1_angles(draws, rule, rng)
        print(f"{rule}: {len(samples)} of {draws:,} angle draws give Table 1 on angles", flush=True)
        best: dict[str, float] = {}
        for theta, nest, keep in samples[:tried]:
            names = [tuple(k + 1 for k in t[0]) for t in nest]
            cases = {"all of them": nest, "none": []}
            for i, name in enumerate(names):
                cases[f"all but {name}"] = nest[:i] + nest[i + 1 :]
                cases[f"only {name}"] = [nest[i]]
            cases = {
                f"{key} (of {sorted(names)})" if key == "all of them" else key: value
                for key, value in cases.items()
            }
            for key, subset in cases.items():
                margin = convex_margin(theta, subset, keep)
                best[key] = max(best.get(key, -1.0), -1.0 if margin is None else margin)
        for key, margin in sorted(best.items()):
            verdict = "feasible" if margin > 0 else "infeasible"
            print(f"  nest {key}: best margin {margin:+.4f} ({verdict})", flush=True)


# ----------------------------------------------------------------------------- report
def candidate_of(outline_cm: np.ndarray, order, height_cm: float, com_cm) -> Candidate:
    """The candidate of an outline (vertex i starts the edge of paper face order[i])."""
    edges = np.roll(outline_cm, -1, axis=0) - outline_cm
    lengths = np.linalg.norm(edges, axis=1)
    normals = np.degrees(np.arctan2(edges[:, 0], -edges[:, 1]))  # inward: t rotated +90°
    angles, by_face = np.zeros(7), np.zeros(7)
    for i, face in enumerate(order):
        angles[face - 1], by_face[face - 1] = normals[i], lengths[i]
    angles = (angles - angles[3]) % 360.0
    centroid = np.array(Polygon(outline_cm).centroid.coords[0])
    offset = np.asarray(com_cm, dtype=float) - np.r_[centroid, height_cm / 2]
    return Candidate(tuple(angles), tuple(by_face), tuple(order), float(height_cm), tuple(offset))


def shipped() -> Candidate:
    """The shipped object (fcgrasp.paper_example) as a candidate."""
    from fcgrasp import paper_example as pe

    return candidate_of(pe.OUTLINE * 100, pe.ORDER, pe.HEIGHT * 100, pe.CENTER_OF_MASS * 100)


def markdown(candidate: Candidate) -> None:
    """The per-number table and the ranking against Table 3."""
    outline = candidate.outline()
    com = candidate.center_of_mass()
    table, ranking, quality = planner_table(
        polyhedron_of(outline, candidate.order, candidate.height, com)
    )
    rows = comparison(table)
    hits = sum(row[4] for row in rows)
    print(f"{hits} of {len(rows)} numbers within 15 %\n")
    print("| set | " + " | ".join(HEADS) + " |")
    print("|---" * (len(HEADS) + 1) + "|")
    for key in TABLE_2:
        cells = []
        for _, _, paper, ours, ok in (r for r in rows if r[0] == key):
            if paper is None:
                cells.append(
                    ("– / –" if ours is None else f"– / {ours:.2f}") + (" ✓" if ok else "")
                )
                continue
            shown = "–" if ours is None else f"{ours:.2f}"
            error = "" if ours is None else f" ({(ours - paper) / paper:+.0%})"
            cells.append(f"{paper:g} / {shown}{error}{' ✓' if ok else ''}")
        print(f"| {{{','.join(map(str, key))}}} | " + " | ".join(cells) + " |")
    print("\n| rank | set | q1 | q2 | q3 | Q | Table 3 Q (rank) |")
    print("|---|---|---|---|---|---|---|")
    paper_rank = sorted(TABLE_3_Q, key=lambda k: -TABLE_3_Q[k])
    for place, key in enumerate(ranking, 1):
        q = quality[key]
        name = "{" + ",".join(map(str, key)) + "}"
        paper = f"{TABLE_3_Q[key]:.4f} ({paper_rank.index(key) + 1})" if key in TABLE_3_Q else "—"
        print(
            f"| {place} | {name} | {q.q1:.4f} | {q.q2:.4f} | {q.q3:.4f} | {q.total:.4f} | {paper} |"
        )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fit", type=int, default=0, metavar="STEPS", help="anneal this long")
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--uniform", action="store_true", help="keep the uniform solid's c_m")
    parser.add_argument("--start", choices=("shipped", "stick", "triangle"), default="shipped")
    parser.add_argument("--convex", action="store_true", help="the convexity evidence (minutes)")
    parser.add_argument("--markdown", action="store_true", help="the tables of the docs page")
    args = parser.parse_args(argv)
    candidate = shipped()
    if args.start == "stick":  # edges #1, #4, #6 (the opposite-parallel pairs) long, h 1.4 cm
        lengths = (9.17, 2.06, 2.16, 13.89, 0.66, 9.49, 1.72)
        candidate = Candidate(PREVIOUS_ANGLES_DEG, lengths, PREVIOUS_ORDER, 1.4, (0.0, 0.0, 0.0))
    if args.start == "triangle":  # convex: #1, #3, #5 a triangle, #4 cutting a corner
        lengths = (7.05, 1.92, 4.58, 4.85, 5.25, 0.81, 1.71)
        candidate = Candidate(PREVIOUS_ANGLES_DEG, lengths, CONVEX_ORDER, 2.5, (0.0, 0.0, 0.0))
    if args.fit:
        if args.uniform:
            candidate = dataclasses.replace(candidate, com=(0.0, 0.0, 0.0))
        score, candidate = anneal(candidate, args.seed, args.fit, args.uniform)
        print(f"objective {score:.3f}")
        print("angles (deg):", np.round(candidate.angles, 4).tolist())
        print("lengths:", np.round(candidate.lengths, 5).tolist())
        print(
            f"height (cm): {candidate.height:.4f}; c_m offset (cm):",
            np.round(candidate.com, 4).tolist(),
        )
        print("outline (cm):", np.round(candidate.outline(), 3).tolist())
    if args.markdown or args.fit:
        markdown(candidate)
    if args.convex:
        convex_evidence()
    return 0


if __name__ == "__main__":
    sys.exit(main())
