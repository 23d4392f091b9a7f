"""Hertel–Mehlhorn convex pieces of a triangulated face: hand-computed cases and properties."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon
from shapely.ops import unary_union

from fcgrasp.convex_partition import convex_partition


def _triangles(polygon: Polygon) -> np.ndarray:
    vertices, faces = trimesh.creation.triangulate_polygon(polygon)
    return np.asarray(vertices, dtype=float)[faces]


def _turns(ring):
    points = np.array(ring)
    following, after = np.roll(points, -1, axis=0), np.roll(points, -2, axis=0)
    edge, step = following - points, after - following
    return edge[:, 0] * step[:, 1] - edge[:, 1] * step[:, 0]


def test_a_square_in_two_triangles_is_one_piece():
    square = np.array([[[0, 0], [1, 0], [1, 1]], [[0, 0], [1, 1], [0, 1]]], dtype=float)
    (piece,) = convex_partition(square)
    assert sorted(piece) == [(0.0, 0.0), (0.0, 1.0), (1.0, 0.0), (1.0, 1.0)]
    assert Polygon(piece).area == pytest.approx(1.0) and np.all(_turns(piece) > 0)


def test_an_l_is_two_pieces():
    # The L of three unit squares: its reflex corner (1, 1) needs one cut, no fewer.
    ell = Polygon([(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)])
    pieces = convex_partition(_triangles(ell))
    assert len(pieces) == 2
    assert sum(Polygon(p).area for p in pieces) == pytest.approx(3.0)


def test_a_triangle_of_no_area_stays_a_piece_of_its_own():
    triangles = np.array([[[0, 0], [1, 0], [1, 1]], [[0, 0], [1, 1], [2, 2]]], dtype=float)
    assert len(convex_partition(triangles)) == 2


@st.composite
def _star_polygons(draw):
    """A simple polygon: a star of 5 to 24 corners with random radii, maybe with a hole."""
    count = draw(st.integers(5, 24))
    radii = draw(st.lists(st.floats(0.3, 1.0), min_size=count, max_size=count))
    angles = np.linspace(0.0, 2 * np.pi, count, endpoint=False)
    outline = np.c_[np.cos(angles), np.sin(angles)] * np.array(radii)[:, None]
    hole = None
    if draw(st.booleans()):
        hole = 0.1 * np.c_[np.cos(angles[::-1]), np.sin(angles[::-1])]
    return Polygon(outline, None if hole is None else [hole])


@settings(max_examples=60, deadline=None)
@given(polygon=_star_polygons())
def test_the_pieces_are_convex_and_tile_the_polygon(polygon):
    triangles = _triangles(polygon)
    pieces = convex_partition(triangles)
    assert len(pieces) <= len(triangles)
    corners = {tuple(point) for point in triangles.reshape(-1, 2).tolist()}
    for piece in pieces:
        assert set(piece) <= corners  # vertex for vertex, no new points
        assert np.all(_turns(piece) > 0) or Polygon(piece).area == 0.0
    areas = sum(Polygon(piece).area for piece in pieces)
    assert areas == pytest.approx(polygon.area, rel=1e-9)
    union = unary_union([Polygon(piece) for piece in pieces])
    assert union.symmetric_difference(polygon).area <= 1e-9 * polygon.area


@settings(max_examples=20, deadline=None)
@given(polygon=_star_polygons())
def test_the_partition_is_the_same_for_the_same_triangles(polygon):
    triangles = _triangles(polygon)
    assert convex_partition(triangles) == convex_partition(triangles.copy())
