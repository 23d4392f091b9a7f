"""The convex-polygon kernel against hand-worked cases and against shapely on random polygons."""

import math

import numpy as np
import pytest
import shapely
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Point, Polygon

from fcgrasp import convex, planar

SQUARE = [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)]


def test_clip_square_by_half_plane():
    half = convex.clip(SQUARE, 1.0, 0.0, 1.0)  # x <= 1
    assert convex.area(half) == pytest.approx(2.0)
    assert convex.centroid(half) == pytest.approx((0.5, 1.0))
    assert convex.clip(SQUARE, 1.0, 0.0, -1.0) == []
    assert convex.clip(SQUARE, 1.0, 0.0, 5.0) == SQUARE


def test_clip_through_a_vertex_adds_no_duplicate():
    triangle = convex.clip(SQUARE, 1.0, 1.0, 2.0)  # x + y <= 2: the lower-left triangle
    assert len(triangle) == 3
    assert convex.area(triangle) == pytest.approx(2.0)


def test_band_and_strip():
    band = convex.clip_band(SQUARE, (0.0, 2.0), 1.0, 2.0)  # 0.5 <= y <= 1
    assert convex.area(band) == pytest.approx(1.0)
    axis, lo, hi = convex.strip([(0, 0), (1, 3)], (0.0, 1.0))  # swept vertically
    assert axis == pytest.approx((-1.0, 0.0)) and (lo, hi) == pytest.approx((-1.0, 0.0))
    assert convex.strip([(0, 0), (0, 3)], (0.0, 1.0)) is None  # no width


def test_hull_drops_interior_and_collinear_points():
    points = [*SQUARE, (1.0, 1.0), (1.0, 0.0), (2.0, 2.0)]
    hull = convex.hull(points)
    assert sorted(hull) == sorted(SQUARE)
    assert convex.signed_area(hull) == pytest.approx(4.0)  # counter-clockwise
    assert convex.hull([(0, 0), (1, 1), (2, 2)]) == [(0, 0), (2, 2)]


def test_chord_exit_distance_and_contains():
    assert convex.chord(SQUARE, (1.0, 1.0), (1.0, 0.0)) == pytest.approx((-1.0, 1.0))
    assert convex.chord(SQUARE, (1.0, 5.0), (1.0, 0.0)) is None
    assert convex.exit_distance(SQUARE, (1.0, 1.0), (1.0, 1.5)) == pytest.approx(1.0)
    assert convex.exit_distance(SQUARE, (-1.0, 1.0), (0.5, 1.0)) == pytest.approx(1.0)
    assert convex.contains(SQUARE, (1.0, 1.0), 0.0)
    assert convex.contains(SQUARE, (2.0 + 1e-9, 1.0), 1e-8)
    assert not convex.contains(SQUARE, (3.0, 3.0), 1.0)  # 1.41 from the corner
    segment = [(0.0, 0.0), (2.0, 0.0)]
    assert convex.contains(segment, (1.0, 0.5), 0.5) and not convex.contains(segment, (1, 1), 0.5)
    assert convex.chord(segment, (0.0, 0.0), (1.0, 0.0)) == pytest.approx((0.0, 2.0))


def test_inset_of_a_square():
    inner = convex.inset(SQUARE, 0.5)
    assert convex.area(inner) == pytest.approx(1.0)
    assert convex.inset(SQUARE, 1.5) == []


def test_line_pieces_of_a_polygon_with_a_hole():
    outer = Polygon([(0, 0), (4, 0), (4, 4), (0, 4)], [[(1, 1), (3, 1), (3, 3), (1, 3)]])
    rings = [list(outer.exterior.coords), list(outer.interiors[0].coords)]
    pieces = planar.line_pieces(rings, (0.0, 2.0), (1.0, 0.0))
    assert np.allclose(pieces, [(0.0, 1.0), (3.0, 4.0)])
    assert planar.line_pieces(rings, (0.0, 5.0), (1.0, 0.0)) == []


def along_an_edge(rings, direction) -> bool:
    """Is the direction within rounding (1e-9 rad) of an edge of the closed rings?"""
    edges = np.concatenate([np.diff(np.array(ring), axis=0) for ring in rings])
    edges = edges[np.linalg.norm(edges, axis=1) > 0]
    sines = np.abs(edges @ [-direction[1], direction[0]]) / np.linalg.norm(edges, axis=1)
    return bool(sines.min() <= 1e-9)


def random_convex(data, draw_label: str):
    values = data.draw(
        st.lists(st.tuples(st.floats(-1, 1), st.floats(-1, 1)), min_size=3, max_size=9),
        label=draw_label,
    )
    hull = convex.hull(values)
    assume(len(hull) >= 3 and convex.area(hull) > 1e-3)
    return hull


@settings(max_examples=150, deadline=None)
@given(st.data())
def test_intersection_matches_shapely(data):
    first, second = random_convex(data, "first"), random_convex(data, "second")
    ours = convex.intersect(first, second)
    theirs = Polygon(first).intersection(Polygon(second))
    assert (convex.area(ours) if ours else 0.0) == pytest.approx(theirs.area, abs=1e-9)
    if theirs.area > 1e-6:
        assert convex.centroid(ours) == pytest.approx(theirs.centroid.coords[0], abs=1e-7)
        assert planar.from_convex(ours).symmetric_difference(theirs).area < 1e-9


@settings(max_examples=150, deadline=None)
@given(st.data(), st.floats(0, math.pi), st.floats(-1, 1), st.floats(0, 1))
def test_band_hull_and_extent_match_shapely(data, angle, lo, width):
    polygon = random_convex(data, "polygon")
    axis = (math.cos(angle), math.sin(angle))
    ours = convex.clip_band(polygon, axis, lo, lo + width)
    theirs = Polygon(polygon).intersection(planar.band(lo, lo + width, np.array(axis), (0, 0), 9))
    assert (convex.area(ours) if ours else 0.0) == pytest.approx(theirs.area, abs=1e-9)
    assert convex.area(convex.hull(polygon)) == pytest.approx(Polygon(polygon).area)
    assert convex.extent([polygon], axis) == pytest.approx(planar.extent(Polygon(polygon), axis))


@settings(max_examples=150, deadline=None)
@given(st.data(), st.tuples(st.floats(-2, 2), st.floats(-2, 2)), st.floats(0, 2 * math.pi))
def test_chord_contains_and_exit_match_shapely(data, point, angle):
    polygon = random_convex(data, "polygon")
    direction = (math.cos(angle), math.sin(angle))
    # A line within rounding of an edge's direction is cut differently by shapely's rounded ends.
    assume(not along_an_edge([[*polygon, polygon[0]]], direction))
    region = Polygon(polygon)
    line = LineString(
        [np.subtract(point, np.multiply(direction, 9)), np.add(point, np.multiply(direction, 9))]
    )
    crossing = region.intersection(line)
    span = convex.chord(polygon, point, direction)
    if crossing.length > 1e-9:
        assert span is not None and span[1] - span[0] == pytest.approx(crossing.length, abs=1e-9)
    distance = region.distance(Point(point))
    assert (
        convex.contains(polygon, point, 0.05) == (distance <= 0.05) or abs(distance - 0.05) < 1e-9
    )
    if region.contains(Point(point)) and region.boundary.distance(Point(point)) > 1e-9:
        ray = LineString([point, np.add(point, np.multiply(direction, 9))])
        hits = shapely.get_coordinates(ray.intersection(region.boundary))
        expected = np.linalg.norm(hits - np.array(point), axis=1).min()
        through = np.add(point, direction)
        assert convex.exit_distance(polygon, point, through) == pytest.approx(expected, abs=1e-9)


@settings(max_examples=100, deadline=None)
@given(st.data(), st.floats(1e-6, 0.6))
def test_inset_is_the_set_at_least_the_distance_inside(data, distance):
    """Inside {dist to boundary >= d} (checked at its vertices: that set is convex), and
    holding shapely's mitred buffer (GEOS simplifies the offset curve, so it may be smaller)."""
    polygon = random_convex(data, "polygon")
    ours = convex.inset(polygon, distance)
    theirs = Polygon(polygon).buffer(-distance, join_style="mitre")
    boundary = Polygon(polygon).boundary
    assert all(boundary.distance(Point(p)) >= distance - 1e-9 for p in ours)
    corners = shapely.get_coordinates(theirs)  # GEOS's difference of two equal polygons can fail
    assert all(convex.contains(ours, corner, 1e-9) for corner in corners)


@settings(max_examples=100, deadline=None)
@given(st.data(), st.tuples(st.floats(-1, 1), st.floats(-1, 1)), st.floats(0, math.pi))
def test_line_pieces_match_shapely_on_non_convex_polygons(data, point, angle):
    values = data.draw(
        st.lists(st.tuples(st.floats(-1, 1), st.floats(-1, 1)), min_size=3, max_size=9)
    )
    region = shapely.make_valid(Polygon(values)) if len(set(values)) >= 3 else Polygon()
    polygons = [
        g for g in getattr(region, "geoms", [region]) if isinstance(g, Polygon) and g.area > 1e-6
    ]
    assume(polygons)  # shapely cuts a sliver of area 1e-212 as if the whole line were inside
    rings = [list(r.coords) for p in polygons for r in (p.exterior, *p.interiors)]
    direction = (math.cos(angle), math.sin(angle))
    # Along an edge, shapely counts the edge and the even-odd rule counts it on one side only.
    assume(not along_an_edge(rings, direction))
    total = sum(hi - lo for lo, hi in planar.line_pieces(rings, point, direction))
    far = np.multiply(direction, 9)
    line = LineString([np.subtract(point, far), np.add(point, far)])
    assert total == pytest.approx(shapely.union_all(polygons).intersection(line).length, abs=1e-9)


def test_pairwise_intersections_skip_pairs_apart_and_keep_the_order():
    unit = convex.square((0.5, 0.5), 0.5)
    far = convex.translate(unit, 3.0, 0.0)
    shifted = convex.translate(unit, 0.5, 0.0)
    parts = list(convex.pairwise_intersections([unit, far], [far, shifted]))
    # unit ∩ far is empty; unit ∩ shifted is [0.5, 1] x [0, 1]; far ∩ far is far itself.
    assert [convex.area(part) for part in parts] == pytest.approx([0.5, 1.0])
    assert convex.centroid(parts[0]) == pytest.approx((0.75, 0.5))
    assert convex.centroid(parts[1]) == pytest.approx((3.5, 0.5))


@settings(max_examples=100, deadline=None)
@given(st.data())
def test_pairwise_intersections_are_the_non_empty_intersections(data):
    polygons = [random_convex(data, f"polygon {k}") for k in range(3)]
    convexes = [random_convex(data, f"convex {k}") for k in range(3)]
    everything = [c for p in polygons for q in convexes if (c := convex.intersect(p, q))]
    assert list(convex.pairwise_intersections(polygons, convexes)) == everything
