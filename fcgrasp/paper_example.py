"""The 9-face object of the paper's Section 5, fitted to its Tables 1, 2 and 3.

The paper does not give the object's vertices: a prism on a heptagon whose
section's convex hull is 32 cm² (U_ob^p of Table 2), face #8 the bottom, #9 the
top, #1-#7 the sides, μ = 0.36. The outline below is convex (its area is then
the hull's, 32 cm², as the paper's must be). It was found in two steps
(docs/paper_example.md): the normal angles give every Table 1 row its type and
thumb (``scenarios/objects/design_paper_example.py``), and the edge lengths,
the angles and the height were fitted to Table 2's measures, computed by the
project's own §3.3 code, with Table 3's first two sets ({1,3,5}, {1,4,6})
ranked first (``scenarios/objects/fit_paper_example.py``).

Every Table 1 row is reproduced. A convex outline cannot exclude all the
triples that Table 1 leaves out (the search's evidence is in the docs): six of
them pass §3.1 here (EXTRA_SETS), and so do five with the top face #9 (three
of them for any prism, against the paper's word). The known typo {1,3,5} (marked simple in
Table 1, non-parallel in the text and by Table 1's own other rows) is read as
non-parallel.

Face ids are the paper's numbers minus one: the side faces #1-#7 are ids 0-6
although they are not in that order around the heptagon (:data:`ORDER`).
"""

from __future__ import annotations

import numpy as np
import trimesh
from shapely.geometry import Polygon

from fcgrasp import shapes

MU = 0.36
"""The friction coefficient of Section 5."""

ORDER = (4, 3, 2, 6, 1, 7, 5)
"""Paper numbers of the side faces in counter-clockwise order around the outline."""

_OUTLINE_CM = np.array(
    [
        [-2.825, 2.390],
        [-2.825, -1.328],
        [-1.042, -3.024],
        [1.976, -4.094],
        [2.153, -3.302],
        [2.616, 2.986],
        [0.021, 3.445],
    ]
)
"""The outline printed by the fit script (cm, rounded to 0.01 mm), centred on its centroid."""

OUTLINE = _OUTLINE_CM / 100 * np.sqrt(32.0 / Polygon(_OUTLINE_CM).convex_hull.area)
"""Heptagon vertices (metres); vertex i starts the edge of paper face ORDER[i]. Hull 32 cm²."""

HEIGHT = 0.0341
"""Prism height (metres), fitted to Table 2 with the outline."""

CENTER_OF_MASS = np.r_[np.asarray(Polygon(OUTLINE).centroid.coords[0]), HEIGHT / 2]
"""The centre of mass (metres): the uniform solid's (a fitted one gained 2 of 108 numbers)."""

NON_PARALLEL, DOUBLE, SIMPLE = (
    "non-parallel",
    "double-opposite-parallel",
    "simple-opposite-parallel",
)

TABLE_1: tuple[tuple[tuple[int, int, int], str, int], ...] = (
    ((1, 2, 4), SIMPLE, 1),
    ((1, 2, 5), NON_PARALLEL, 5),
    ((1, 2, 7), SIMPLE, 2),
    ((1, 3, 4), SIMPLE, 1),
    ((1, 3, 5), SIMPLE, 3),
    ((1, 3, 7), NON_PARALLEL, 3),
    ((1, 4, 5), SIMPLE, 1),
    ((1, 4, 6), DOUBLE, 4),
    ((1, 4, 7), SIMPLE, 4),
    ((2, 3, 7), SIMPLE, 7),
    ((2, 4, 6), SIMPLE, 6),
    ((2, 4, 7), SIMPLE, 7),
    ((3, 4, 6), SIMPLE, 6),
    ((3, 5, 6), NON_PARALLEL, 6),
    ((3, 6, 7), NON_PARALLEL, 3),
    ((4, 5, 6), SIMPLE, 6),
)
"""Table 1 as printed: (faces as paper numbers, type, thumb A3)."""

TABLE_1_TYPOS = {(1, 3, 5): NON_PARALLEL}
"""Rows whose printed type contradicts the paper: the type we expect instead."""

TABLE_2 = {
    (1, 2, 4): (2.5, 2.7, 8.7, 9.2, 4.0, 10, 7.5, 21, 26.25),
    (1, 2, 5): (3.4, 3.6, 5, 7, 2.5, 8.8, 12, 15, 21.75),
    (1, 2, 7): (None, None, None, None, 1.5, 3.8, 10, 4.8, 16.80),
    (1, 3, 4): (1.4, 2.5, 6.8, 9, 3.3, 8.0, 28, 20.40, 26.25),
    (1, 3, 5): (0.4, 0.42, 7.0, 7.8, 1.5, 8.1, 30, 26.25, 26.25),
    (1, 3, 7): (4.0, 3.0, 4.2, 4, 0.8, 5.0, 9.5, 15, 25.50),
    (1, 4, 5): (2.6, 2.6, 6.8, 6.5, 1.8, 6.5, 28, 19.5, 26.25),
    (1, 4, 6): (0.15, 0.5, 8.8, 7.0, 1.2, 6.6, 25, 25.95, 25.95),
    (1, 4, 7): (2.1, 2.2, 5.8, 6.4, 3.8, 8.7, 8.0, 15.75, 25.95),
    (2, 3, 7): (1.9, 2.6, 6.2, 4, 4.2, 9.5, 9.5, 15.75, 19.35),
    (2, 4, 7): (0.3, 0.9, 7.2, 7.2, 4.4, 10, 7.5, 20.75, 20.75),
    (3, 6, 7): (0.1, 1.5, 2, 7.7, 6.8, 15, 4.0, 5.7, 24.3),
}
"""Table 2 with its columns decoded (READING-NOTES.md): d1^s, d1^p, d2^s, d2^p, d3^p, d4^p,
area(P^p), area(F^s), area(U_ob^s), in cm and cm²; None: "-" (c_m outside F, q1 = 0)."""

U_OB_P = 32.0
"""Table 2's area(U_ob^p), cm², the same for every set: the convex hull of the object's
section, not its area (A_ov^s = 0 throughout)."""

EXTRA_SETS = {
    (2, 5, 6): (NON_PARALLEL, 5),
    (2, 5, 7): (SIMPLE, 2),
    (2, 6, 7): (SIMPLE, 2),
    (3, 4, 7): (NON_PARALLEL, 7),
    (3, 5, 7): (NON_PARALLEL, 3),
    (4, 6, 7): (SIMPLE, 4),
    (1, 4, 9): (SIMPLE, 1),
    (2, 5, 9): (NON_PARALLEL, 2),
    (2, 7, 9): (SIMPLE, 2),
    (3, 7, 9): (NON_PARALLEL, 7),
    (4, 6, 9): (SIMPLE, 4),
}
"""Sets our object passes through §3.1 that Table 1 does not list.

Side faces: {2,5,7}, {2,6,7}, {4,6,7} hold an opposite-parallel pair that Table 1
itself requires, so they pass on angles for any outline; with {2,5,6}, only nesting
could remove them on a convex outline, and no convex outline nests them all while
keeping Table 1's rows (docs/paper_example.md). {3,4,7} and {3,5,7} span with
friction. §3.2 rejects {3,4,7}, {3,5,7} and {4,6,7}; {2,5,6}, {2,5,7} and {2,6,7}
are accepted and rank last (Q = 0). The sets with the top face #9: the paper says
#9 passes with no two faces, but with a vertical n9 and an opposite-parallel pair
the tip plane passes within sin α of the origin for any prism (φ < α).
"""


def paper_example_mesh(
    outline: np.ndarray = OUTLINE, order: tuple[int, ...] = ORDER, height: float = HEIGHT
) -> trimesh.Trimesh:
    """The prism with face ids = paper numbers − 1: sides #1-#7, bottom #8, top #9.

    ``outline`` is counter-clockwise, its edge i being paper face ``order[i]``;
    the side triangles of :func:`fcgrasp.shapes.prism` are put in paper order.
    """
    mesh = shapes.prism(outline, height)
    n = len(outline)
    sides = mesh.faces[: 2 * n].reshape(n, 2, 3)
    by_number = [sides[order.index(k)] for k in range(1, n + 1)]
    triangles = np.vstack([np.concatenate(by_number), mesh.faces[2 * n :]])
    return trimesh.Trimesh(mesh.vertices, triangles, process=False)


def table_1_of(
    mesh: trimesh.Trimesh, mu: float = MU
) -> dict[tuple[int, int, int], tuple[str, int]]:
    """§3.1 on ``mesh`` with the project's code: paper triple -> (type, thumb).

    :func:`fcgrasp.orientation.select_by_orientation` (φ, types, thumb,
    half-space), then the nested-projection exclusion of §3.1
    (:func:`fcgrasp.nesting.fingers_nested`) for non-parallel and simple sets.
    """
    from fcgrasp.loading import polyhedron_from_arrays
    from fcgrasp.nesting import fingers_nested
    from fcgrasp.orientation import TYPE_NAMES, in_front_matrix, select_by_orientation
    from fcgrasp.selection import HALF_SPACE_TOLERANCE, object_size
    from fcgrasp.tolerances import Tolerances

    poly = polyhedron_from_arrays(mesh.vertices, mesh.faces)
    faces = poly.contactable_faces
    size = object_size(poly)
    selection = select_by_orientation(
        faces, mu, in_front_matrix(faces, HALF_SPACE_TOLERANCE * size)
    )
    tolerances = Tolerances.for_size(size)
    result = {}
    for f1, f2, thumb, kind in zip(
        selection.finger1, selection.finger2, selection.thumb, selection.kind, strict=True
    ):
        trio = (faces[f1], faces[f2], faces[thumb])
        name = TYPE_NAMES[kind]
        if name != DOUBLE and fingers_nested(trio, tolerances) is not None:
            continue
        triple = tuple(sorted(face.id + 1 for face in trio))
        result[triple] = (name, faces[thumb].id + 1)
    return result


def compare_with_table_1(mesh: trimesh.Trimesh, mu: float = MU) -> list[str]:
    """One line per Table 1 row and per extra set: paper vs. ours, and the verdict."""
    ours = table_1_of(mesh, mu)
    lines = []
    for triple, kind, thumb in TABLE_1:
        got = ours.get(triple)
        expected = (TABLE_1_TYPOS.get(triple, kind), thumb)
        verdict = "match" if got == expected else "DIFFERENT"
        if got == expected and triple in TABLE_1_TYPOS:
            verdict = f"match (paper prints {kind}: typo)"
        shown = f"{got[0]}, thumb {got[1]}" if got else "absent"
        lines.append(f"{_name(triple)}: paper {kind}, thumb {thumb}; ours {shown}: {verdict}")
    for triple in sorted(set(ours) - {row[0] for row in TABLE_1}):
        kind, thumb = ours[triple]
        lines.append(f"{_name(triple)}: paper absent; ours {kind}, thumb {thumb}: EXTRA")
    return lines


def _name(triple: tuple[int, ...]) -> str:
    return "{" + ",".join(str(k) for k in triple) + "}"
