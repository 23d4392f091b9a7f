"""Face outlines lose their zero-width parts (fcgrasp.outlines), and nothing else."""

from __future__ import annotations

import numpy as np

from fcgrasp.outlines import without_slits
from fcgrasp.polyhedron import Face

TIE = 1e-5


def _face(outline, holes=()) -> Face:
    """A face in the plane z = 0 (inward normal +z), corners given in 2-D."""

    def lift(points):
        return np.column_stack([np.asarray(points, dtype=float), np.zeros(len(points))])

    return Face(
        id=0,
        vertices=lift(outline),
        holes=tuple(lift(hole) for hole in holes),
        normal=np.array([0.0, 0.0, 1.0]),
        area=1.0,
        centroid=np.zeros(3),
        offset=0.0,
        triangles=np.zeros((0, 3, 3)),
    )


def _corners(face: Face) -> set[tuple[float, float]]:
    """The outline's corners (x, y), rounded."""
    return {(round(x, 9), round(y, 9)) for x, y, _ in face.vertices.tolist()}


def test_a_hair_and_a_slit_hole_are_removed_and_a_thin_hole_is_kept():
    square = [(0, 0), (1, 0), (1, 1), (0, 1)]
    # A hair from the top edge into the face and back (to within 1e-9), then on along the edge.
    hair = [(0, 0), (1, 0), (1, 1), (0.5, 1), (0.5, 0.7), (0.5, 1 + 1e-9), (0, 1)]
    slit = [(0.2, 0.2), (0.6, 0.2), (0.6, 0.2)]  # two corners at one point: no area
    thin = [(0.2, 0.5), (0.2, 0.51), (0.6, 0.51), (0.6, 0.5)]  # 1 cm wide: a real hole
    face = _face(hair, holes=[slit, thin])
    (cleaned,) = without_slits((face,), TIE)
    assert len(cleaned.vertices) == 5  # the hair's tip and its repeated foot are gone
    assert _corners(cleaned) == _corners(_face(square)) | {(0.5, 1.0)}
    assert len(cleaned.holes) == 1
    np.testing.assert_array_equal(cleaned.holes[0], face.holes[1])


def test_faces_without_zero_width_parts_are_returned_as_they_are():
    notch = [(0, 0), (1, 0), (1, 1), (0.5, 1), (0.5, 0.7), (0.49, 1), (0, 1)]  # 1 cm wide
    faces = (_face(notch), _face([(0, 0), (1, 0), (0, 1)]))
    assert all(a is b for a, b in zip(without_slits(faces, TIE), faces, strict=True))
