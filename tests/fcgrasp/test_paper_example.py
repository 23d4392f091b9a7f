"""The Section 5 object (fcgrasp.paper_example): its geometry and its Table 1 through §3.1."""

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


def test_nine_faces_heptagon_of_32_cm2(poly):
    assert len(poly.faces) == 9
    assert Polygon(paper_example.OUTLINE).area == pytest.approx(32e-4, rel=1e-6)
    assert poly.faces[7].area == pytest.approx(32e-4, rel=1e-6)
    assert poly.faces[8].area == pytest.approx(32e-4, rel=1e-6)
    assert 0.03 <= paper_example.HEIGHT <= 0.12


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


def test_the_outline_is_not_convex():
    polygon = Polygon(paper_example.OUTLINE)
    assert polygon.convex_hull.area > polygon.area + 1e-8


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


def test_section_5_position_verdicts(poly):
    """§3.2 keeps Table 2's twelve sets and rejects {2,4,6}, {3,4,6}, {4,5,6}, {3,5,6}."""
    verdict = {
        tuple(sorted(i + 1 for i in face_set.ids)): face_set.stage
        for face_set in select_face_sets(poly, paper_example.MU)
    }
    rejected = {(2, 4, 6), (3, 4, 6), (4, 5, 6), (3, 5, 6)}
    table_2 = {row[0] for row in paper_example.TABLE_1} - rejected
    accepted = {triple for triple, stage in verdict.items() if stage == "accepted"}
    # Side faces only: Table 2 exactly. The top face's sets (EXTRA_SETS) pass too.
    assert {triple for triple in accepted if 9 not in triple} == table_2
    assert {triple for triple in accepted if 9 in triple} == {
        (1, 4, 9),
        (2, 7, 9),
        (3, 7, 9),
        (4, 6, 9),
    }
    for triple in ((2, 4, 6), (3, 4, 6), (4, 5, 6), (4, 6, 7)):
        assert verdict[triple] != "accepted"
    assert verdict[(3, 5, 6)] != "accepted"


def test_ranking_against_table_3(poly):
    # The paper's setting: #8 carries the object and #9 "does not fulfil the condition" (for a
    # prism it cannot be excluded by §3.1, docs/paper_example.md), so both are left out; a
    # 1 mm security distance keeps the 3.2 mm chamfer #6 usable.
    from fcgrasp.planner import plan

    result = plan(poly.with_support_faces([7, 8]), paper_example.MU, security_distance=0.001)
    ranked = [tuple(sorted(i + 1 for i in r.face_set.ids)) for r in result.ranking if r.quality]
    accepted_side_sets = {
        (1, 2, 4),
        (1, 2, 5),
        (1, 2, 7),
        (1, 3, 4),
        (1, 3, 5),
        (1, 3, 7),
        (1, 4, 5),
        (1, 4, 6),
        (1, 4, 7),
        (2, 3, 7),
        (2, 4, 7),
        (3, 6, 7),
    }
    assert set(ranked) == accepted_side_sets  # Table 2's sets, all ranked
    quality = {tuple(sorted(i + 1 for i in r.face_set.ids)): r.quality for r in result.ranking}
    # Table 3 ranks {1,3,5} first and {1,4,6} second. On this reconstruction the region
    # P^p where the three force lines can meet covers 0.8 cm² of {1,3,5}'s Π_p (the paper's
    # object: 30 cm²), c_m^p lies outside it and q1 = 0 (eq. 2): {1,3,5} ranks last. The
    # difference is the object's, whose vertices the paper does not give (docs/paper_example.md).
    assert quality[(1, 3, 5)].q1 == 0.0
    assert ranked[0] == (1, 3, 7)
    assert ranked.index((1, 4, 6)) < ranked.index((1, 3, 5))
    assert result.grasps and tuple(sorted(i + 1 for i in result.grasps[0].face_set.ids)) == (
        1,
        3,
        7,
    )
