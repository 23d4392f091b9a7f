"""The Section 5 object (fcgrasp.paper_example): its geometry, Table 1 through §3.1, Table 2's
measures and Table 3's ranking through §3.2-§3.3."""

from __future__ import annotations

import numpy as np
import pytest
from shapely.geometry import Polygon

from fcgrasp import paper_example
from fcgrasp.loading import polyhedron_from_arrays
from fcgrasp.orientation import TYPE_NAMES, in_front_matrix, select_by_orientation
from fcgrasp.selection import select_face_sets


@pytest.fixture(scope="module")
def mesh():
    return paper_example.paper_example_mesh()


@pytest.fixture(scope="module")
def poly(mesh):
    return polyhedron_from_arrays(mesh.vertices, mesh.faces)


def test_nine_faces_convex_heptagon_of_32_cm2(poly):
    # Table 2: U_ob^p = 32 cm², the hull of the section; the outline is convex, so its area too.
    outline = Polygon(paper_example.OUTLINE)
    assert len(poly.faces) == 9
    assert outline.convex_hull.area == pytest.approx(32e-4, rel=1e-6)
    assert outline.area == pytest.approx(32e-4, rel=1e-6)
    assert poly.faces[7].area == pytest.approx(32e-4, rel=1e-6)
    assert poly.faces[8].area == pytest.approx(32e-4, rel=1e-6)
    assert np.allclose(poly.center_of_mass, paper_example.CENTER_OF_MASS, atol=1e-12)


def test_support_face_is_id_7_and_top_is_id_8(poly):
    assert list(poly.support_faces) == [7]
    assert np.allclose(poly.faces[7].normal, [0, 0, 1])
    assert np.allclose(poly.faces[8].normal, [0, 0, -1])
    assert 7 not in [face.id for face in poly.contactable_faces]


def test_side_faces_are_horizontal_and_numbered_as_the_paper(poly):
    normals = np.array([poly.faces[i].normal for i in range(7)])
    assert np.allclose(normals[:, 2], 0, atol=1e-12)
    # Face id k-1 is the edge of paper face k, wherever it lies around the outline.
    outline = paper_example.OUTLINE
    for i, number in enumerate(paper_example.ORDER):
        start, end = outline[i], outline[(i + 1) % 7]
        tangent = (end - start) / np.linalg.norm(end - start)
        inward = np.array([-tangent[1], tangent[0]])
        assert np.allclose(normals[number - 1, :2], inward, atol=1e-9)


def test_the_outline_is_convex_and_its_order_sorts_the_normals():
    polygon = Polygon(paper_example.OUTLINE)
    assert polygon.convex_hull.area == pytest.approx(polygon.area, rel=1e-12)
    edges = np.roll(paper_example.OUTLINE, -1, axis=0) - paper_example.OUTLINE
    following = np.roll(edges, -1, axis=0)
    turns = edges[:, 0] * following[:, 1] - edges[:, 1] * following[:, 0]
    assert (turns > 0).all()  # every vertex turns left: convex, counter-clockwise


def test_orientation_selection_reproduces_table_1(mesh):
    ours = paper_example.table_1_of(mesh)
    expected = {
        triple: (paper_example.TABLE_1_TYPOS.get(triple, kind), thumb)
        for triple, kind, thumb in paper_example.TABLE_1
    }
    # The one known difference: {4,6,7} passes §3.1 here (documented in the module
    # and docs/paper_example.md); §3.2 rejects it, see the next test.
    expected.update(paper_example.EXTRA_SETS)
    assert ours == expected


def test_raw_selection_before_nesting_contains_table_1(poly):
    faces = poly.contactable_faces
    chosen = select_by_orientation(faces, paper_example.MU, in_front_matrix(faces, 1e-9))
    raw = {
        tuple(sorted(faces[k].id + 1 for k in (a, b, t))): (TYPE_NAMES[kind], faces[t].id + 1)
        for a, b, t, kind in zip(
            chosen.finger1, chosen.finger2, chosen.thumb, chosen.kind, strict=True
        )
    }
    for triple, kind, thumb in paper_example.TABLE_1:
        assert raw[triple] == (paper_example.TABLE_1_TYPOS.get(triple, kind), thumb)


TABLE_2_SETS = {
    (1, 2, 4), (1, 2, 5), (1, 2, 7), (1, 3, 4), (1, 3, 5), (1, 3, 7),
    (1, 4, 5), (1, 4, 6), (1, 4, 7), (2, 3, 7), (2, 4, 7), (3, 6, 7),
}  # fmt: skip


def test_section_5_position_verdicts(poly):
    """§3.2 keeps Table 2's twelve sets and rejects {2,4,6}, {3,4,6}, {4,5,6} (#4 and #6 do not
    overlap along #6). {3,5,6} passes §3.2 here but has no P^p in §3.3 (next test)."""
    verdict = {
        tuple(sorted(i + 1 for i in face_set.ids)): face_set.stage
        for face_set in select_face_sets(poly, paper_example.MU)
    }
    accepted = {triple for triple, stage in verdict.items() if stage == "accepted"}
    for triple in ((2, 4, 6), (3, 4, 6), (4, 5, 6), (4, 6, 7)):
        assert verdict[triple] == "3.2 simple step 1: A^s_13 empty"
    for triple in ((3, 4, 7), (3, 5, 7)):
        assert verdict[triple].startswith("3.2 non-parallel")
    # Side faces: Table 2's twelve, {3,5,6}, and the three extra sets a convex outline keeps.
    side = {triple for triple in accepted if 9 not in triple}
    assert side == TABLE_2_SETS | {(3, 5, 6), (2, 5, 6), (2, 5, 7), (2, 6, 7)}
    assert {triple for triple in accepted if 9 in triple} == {
        (1, 4, 9),
        (2, 5, 9),
        (2, 7, 9),
        (3, 7, 9),
    }


@pytest.fixture(scope="module")
def paper_plan(poly):
    """The planner in the paper's setting: #8 carries the object and #9 is left out (a prism's
    top passes §3.1 with every opposite-parallel pair, docs/paper_example.md); 1 mm security
    distance. The command of docs/paper_example.md."""
    from fcgrasp.planner import plan

    return plan(poly.with_support_faces([7, 8]), paper_example.MU, security_distance=0.001)


def _by_set(result):
    return {tuple(sorted(i + 1 for i in r.face_set.ids)): r for r in result.ranking if r.quality}


def _extent(points: np.ndarray, direction: np.ndarray) -> float:
    values = points @ direction
    return float(values.max() - values.min())


def _tangent(number: int) -> np.ndarray:
    """The direction of paper face ``number``'s edge of the outline."""
    i = paper_example.ORDER.index(number)
    edge = paper_example.OUTLINE[(i + 1) % 7] - paper_example.OUTLINE[i]
    return edge / np.linalg.norm(edge)


def _edge(number: int) -> np.ndarray:
    i = paper_example.ORDER.index(number)
    return paper_example.OUTLINE[[i, (i + 1) % 7]]


def test_table_2_areas_are_the_prisms_by_hand(paper_plan):
    """U_ob^p is the section's hull (32 cm², as Table 2 says for every set); U_ob^s is the
    height times the outline's width along the thumb's edge; F^s, the hull of the faces'
    projections (full-height bands on a prism), is the height times the extent along the
    thumb's edge of the three edges (of A1 ∩ A3 and A2 for a simple set, §3.2); A_ov^s = 0
    (Table 2: for every set)."""
    ranked = _by_set(paper_plan)
    for triple, entry in ranked.items():
        m = entry.quality.measures
        thumb = entry.face_set.faces[2].id + 1
        along = _tangent(thumb)
        finger1, finger2, _ = (face.id + 1 for face in entry.face_set.faces)
        if entry.face_set.kind == "simple-opposite-parallel":
            (a, b), (c, e) = (np.sort(_edge(k) @ along) for k in (finger1, thumb))
            overlap = np.array([max(a, c), min(b, e)])
            edges = np.r_[overlap, _edge(finger2) @ along][:, None] * along
        else:
            edges = np.vstack([_edge(k) for k in triple])
        assert m.area_u_ob_p == pytest.approx(32e-4, rel=1e-9)
        assert m.area_u_ob_s == pytest.approx(
            paper_example.HEIGHT * _extent(paper_example.OUTLINE, along), rel=1e-9
        )
        assert m.area_f_s == pytest.approx(paper_example.HEIGHT * _extent(edges, along), rel=1e-6)
        assert m.area_ov_s == pytest.approx(0.0, abs=1e-12)


def test_ranking_against_table_3(paper_plan):
    """Table 3 ranks {1,3,5}, {1,4,6}, {1,3,4}, {1,4,5} first: so does the planner here. The
    other sets of Table 2 are all ranked; {3,5,6} has no P^p (the paper: rejected by §3.2)."""
    ranked = [tuple(sorted(i + 1 for i in r.face_set.ids)) for r in paper_plan.ranking]
    quality = _by_set(paper_plan)
    assert ranked[:4] == [(1, 3, 5), (1, 4, 6), (1, 3, 4), (1, 4, 5)]
    assert quality[(1, 3, 5)].quality.total > quality[(1, 4, 6)].quality.total + 0.05
    assert quality[(1, 4, 6)].quality.total > quality[(1, 3, 4)].quality.total + 0.05
    assert set(quality) >= TABLE_2_SETS
    assert (3, 5, 6) not in quality
    assert "P^p empty" in next(r.reason for r in paper_plan.ranking if r.quality is None)
    # The three extra sets a convex outline keeps rank last, with Q = 0.
    for triple in ((2, 5, 6), (2, 5, 7), (2, 6, 7)):
        assert quality[triple].quality.total == 0.0
    grasp = paper_plan.grasps[0]
    assert tuple(sorted(i + 1 for i in grasp.face_set.ids)) == (1, 3, 5)
    assert grasp.face_set.kind == "non-parallel"  # as §5's text says (Table 1 prints simple)
    assert grasp.closure.force_closure
