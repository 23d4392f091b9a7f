"""§3.1: selection of face triples by their orientations, vectorised over all triples.

For a triple of inward normals (n1, n2, n3) the paper asks φ_i < α = atan μ,
φ_i being the angle between n_i and the plane through the tips of the three
normals. As the tips lie on the unit sphere, that angle is the same for the
three normals: sin φ = d, the distance from the origin to the tip plane.

Decisions where the paper is silent or ambiguous (docs/planner.md):

* Thumb (A3): the face whose normal is not in the pair of closest normals
  (largest dot product); ties go to the larger face, then the lower id.
  Finger 1 is the finger more opposed to the thumb (the thumb's
  opposite-parallel partner in a simple set, as §3.2 assumes), ties to the
  lower id.
* Tips on a line (two faces with the same normal): the plane through the tips
  closest to the origin contains that line, so d = distance from the origin
  to the line.
* The non-parallel test "projection of the origin inside the tip triangle" is
  the frictionless case of the condition it stands for: there are forces in
  the three cones, parallel to the tip plane, that positively span it. We
  test that frictional condition: in the tip plane each cone leaves an arc of
  half-width β = acos(cos α / cos φ) around the projected normal, and the
  arcs positively span the plane iff the largest angular gap g between
  consecutive projected normals satisfies g − β_a − β_b < π. It reduces to
  the paper's test as μ → 0, and it stays defined, and continuous in the
  normals, when the normals are coplanar (φ = 0, READING-NOTES point 2).
* Half-space condition: a face lies (partly) on the side of A3's plane that
  n3 points to when one of its vertices is more than a tolerance inside.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fcgrasp.errors import InputError
from fcgrasp.polyhedron import Face
from fcgrasp.tolerances import TIE

NON_PARALLEL, DOUBLE_OPPOSITE_PARALLEL, SIMPLE_OPPOSITE_PARALLEL = 0, 1, 2
TYPE_NAMES = ("non-parallel", "double-opposite-parallel", "simple-opposite-parallel")

COLLINEAR_TIPS = TIE
"""|(n2 − n1) × (n3 − n1)| below this: the three tips lie on a line (two normals equal
within float32 noise, about 1e-6)."""

PHI_MARGIN = TIE
"""sin φ must be below sin α by this much: φ = α is the boundary, not inside, and so is a
φ that noise moved just below it."""


class TooManySets(InputError):
    """More face sets pass §3.1 than the planner will examine (a too finely tessellated mesh)."""


@dataclass(frozen=True)
class OrientationSelection:
    """The triples that pass §3.1, as index arrays into the face list given.

    ``finger1``, ``finger2`` and ``thumb`` are positions in the ``faces``
    sequence passed to :func:`select_by_orientation`; ``kind`` holds
    ``NON_PARALLEL``, ``DOUBLE_OPPOSITE_PARALLEL`` or ``SIMPLE_OPPOSITE_PARALLEL``;
    ``phi`` is φ in radians.
    """

    finger1: np.ndarray
    finger2: np.ndarray
    thumb: np.ndarray
    kind: np.ndarray
    phi: np.ndarray
    triples_tested: int

    def __len__(self) -> int:
        return len(self.thumb)


def all_triples(n: int) -> np.ndarray:
    """The (C(n,3), 3) array of index triples i < j < k, in lexicographic order."""
    blocks = [np.column_stack(block[:3]) for block in _triple_chunks(np.eye(max(n, 1)), 1 << 62)]
    return np.concatenate(blocks) if blocks else np.empty((0, 3), dtype=np.int64)


def _triple_chunks(gram: np.ndarray, chunk: int):
    """Yield (i, j, k, g_ij, g_ik, g_jk) columns of the triples i < j < k, lexicographic.

    The pairs (j, k), j < k, of ``triu_indices`` are ordered by j, so the
    triples starting with i are i with the suffix of those pairs with j > i;
    the dot products come from one row of the Gram matrix, or from the pairs'.
    """
    n = len(gram)
    if n < 3:
        return
    j, k = np.triu_indices(n, 1)
    g_pairs = gram[j, k]
    row_start = np.concatenate([[0], np.cumsum(np.arange(n - 1, 0, -1))])
    blocks, size = [], 0
    for i in range(n - 2):
        start = row_start[i + 1]
        jj, kk = j[start:], k[start:]
        row = gram[i]
        blocks.append((np.full(len(jj), i), jj, kk, row[jj], row[kk], g_pairs[start:]))
        size += len(jj)
        if size >= chunk:
            yield tuple(np.concatenate(column) for column in zip(*blocks, strict=True))
            blocks, size = [], 0
    if blocks:
        yield tuple(np.concatenate(column) for column in zip(*blocks, strict=True))


def in_front_matrix(faces: tuple[Face, ...] | list[Face], tolerance: float) -> np.ndarray:
    """M[a, b]: part of face b lies strictly on the inner side of face a's plane."""
    normals = np.array([f.normal for f in faces])
    offsets = np.array([f.offset for f in faces])
    front = np.zeros((len(faces), len(faces)), dtype=bool)
    for b, face in enumerate(faces):
        heights = face.vertices @ normals.T - offsets  # (vertices of b, planes a)
        front[:, b] = heights.max(axis=0) > tolerance
    return front


def select_by_orientation(
    faces: tuple[Face, ...] | list[Face],
    mu: float,
    in_front: np.ndarray | None = None,
    chunk: int = 1 << 20,
    max_sets: int | None = None,
) -> OrientationSelection:
    """§3.1 over every triple of ``faces``: φ < α, the type, thumb and fingers, half-space.

    The containment exclusion A1^s ⊂ A2^s needs polygons and is applied to
    the survivors by :func:`fcgrasp.selection.select_face_sets`. More than
    ``max_sets`` survivors raise :class:`TooManySets` as soon as a chunk of
    triples reaches them (memory stays bounded by ``chunk``).
    """
    normals = np.array([f.normal for f in faces], dtype=float).reshape(-1, 3)
    areas = np.array([f.area for f in faces], dtype=float)
    areas = areas / max(areas.max(initial=0.0), 1e-300)  # compared to TIE of the largest
    if in_front is None:
        in_front = np.ones((len(faces), len(faces)), dtype=bool)
    gram = normals @ normals.T
    parts, kept = [], 0
    for columns in _triple_chunks(gram, chunk):
        parts.append(_classify(columns, gram, areas, mu, in_front))
        kept += len(parts[-1][0])
        if max_sets is not None and kept > max_sets:
            raise TooManySets(
                f"more than {max_sets:,} face sets of {len(faces)} contactable faces pass the "
                "orientation test (§3.1), the most the planner examines (about 1 ms and 6 kB "
                "each): merge near-coplanar triangles (angle tolerance) or simplify the mesh"
            )
    tested = len(faces) * (len(faces) - 1) * (len(faces) - 2) // 6
    if not parts:
        empty = np.empty(0, dtype=np.int64)
        return OrientationSelection(empty, empty, empty, empty, np.empty(0), tested)
    columns = [np.concatenate(column) for column in zip(*parts, strict=True)]
    return OrientationSelection(*columns, triples_tested=tested)


def _classify(columns, gram, areas, mu, in_front):
    """One chunk of :func:`select_by_orientation`, from the Gram matrix of the normals only.

    With g_ab = n_a · n_b: |det(n1, n2, n3)|² is the Gram determinant, and
    |(n2 − n1) × (n3 − n1)|² = |n2 − n1|² |n3 − n1|² − ((n2 − n1)·(n3 − n1))², so
    d = sin φ needs no 3-vector arithmetic. The cheap φ filter runs first.
    """
    alpha = np.arctan(mu)
    i, j, k, g_ij, g_ik, g_jk = columns
    det2 = 1 + 2 * g_ij * g_ik * g_jk - g_ij**2 - g_ik**2 - g_jk**2
    m2 = (2 - 2 * g_ij) * (2 - 2 * g_ik) - (1 - g_ij - g_ik + g_jk) ** 2
    sin_phi = np.sqrt(np.maximum(det2, 0.0) / np.maximum(m2, 1e-300))
    collinear = m2 < COLLINEAR_TIPS**2
    if collinear.any():
        # Two tips coincide: d is the distance to the line through the distinct
        # tips a, c, i.e. |a + c| / 2, with g_ac the smallest of the three dots.
        g_min = np.minimum(np.minimum(g_ij, g_ik), g_jk)[collinear]
        sin_phi[collinear] = np.sqrt(np.maximum(1 + g_min, 0.0) / 2)
    keep = np.flatnonzero(sin_phi < np.sin(alpha) - PHI_MARGIN)
    i, j, k, g_ij, g_ik, g_jk = (column[keep] for column in (i, j, k, g_ij, g_ik, g_jk))
    sin_phi, collinear = sin_phi[keep], collinear[keep]

    # Thumb: the member not in the closest pair (largest dot); ties -> larger area, lower id.
    # A dot or an area within TIE of the largest is tied with it.
    left_out = np.stack([g_jk, g_ik, g_ij])  # the pair's dot when i, j or k is the thumb
    closest = left_out >= left_out.max(axis=0) - TIE
    score = np.where(closest, np.stack([areas[i], areas[j], areas[k]]), -np.inf)
    choice = np.argmax(score >= score.max(axis=0) - TIE, axis=0)  # the first: i < j < k
    thumb = np.choose(choice, (i, j, k))
    a = np.where(choice == 0, j, i)
    b = np.where(choice == 2, j, k)
    # Finger 1: the finger more opposed to the thumb (smaller dot); ties -> lower id (a < b).
    a_first = gram[a, thumb] <= gram[b, thumb] + TIE
    finger1, finger2 = np.where(a_first, a, b), np.where(a_first, b, a)

    cos_alpha = np.cos(alpha) + TIE  # opposite within noise of the cone's edge: not opposite
    opposite_count = (-g_ij > cos_alpha).astype(np.int8) + (-g_ik > cos_alpha) + (-g_jk > cos_alpha)
    kind = np.full(len(i), NON_PARALLEL)
    kind[opposite_count == 1] = SIMPLE_OPPOSITE_PARALLEL
    kind[opposite_count >= 2] = DOUBLE_OPPOSITE_PARALLEL

    keep = in_front[thumb, finger1] & in_front[thumb, finger2]
    candidates = np.flatnonzero(keep & (kind == NON_PARALLEL))
    keep[candidates] = ~collinear[candidates] & _arcs_span_plane(
        g_ij[candidates], g_ik[candidates], g_jk[candidates], sin_phi[candidates], alpha
    )
    phi = np.arcsin(np.clip(sin_phi[keep], 0.0, 1.0))
    return finger1[keep], finger2[keep], thumb[keep], kind[keep], phi


def _arcs_span_plane(g_ij, g_ik, g_jk, sin_phi, alpha: float) -> np.ndarray:
    """Do the cones' arcs in the tip plane positively span it? (frictional triangle test).

    The projections p_a = n_a − s m̂ of the normals on the plane through the
    origin parallel to the tip plane have |p_a|² = 1 − s² and p_a·p_b = g_ab − s²,
    so their pairwise angles θ come from the dots. The vectors positively span
    iff the largest θ is smaller than the sum of the other two (the gaps are
    then the θ's); otherwise they lie in a half-plane and the widest gap is
    2π − max θ.
    """
    s2 = sin_phi**2
    scale = 1.0 / np.maximum(1 - s2, 1e-300)
    t1, t2, t3 = (np.arccos(np.clip((g - s2) * scale, -1.0, 1.0)) for g in (g_ij, g_ik, g_jk))
    largest = np.maximum(np.maximum(t1, t2), t3)
    rest = t1 + t2 + t3 - largest
    widest_gap = np.where(rest - largest > TIE, largest, 2 * np.pi - largest)
    cos_phi = np.sqrt(np.maximum(1 - s2, 1e-300))
    beta = np.arccos(np.clip(np.cos(alpha) / cos_phi, -1.0, 1.0))
    return widest_gap - 2 * beta < np.pi - TIE
