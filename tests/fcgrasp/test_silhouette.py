"""The object's projected area U_ob (Cauchy's formula) against hand values and 2-D hulls."""

import math

import numpy as np
import pytest
import trimesh
from hypothesis import given
from hypothesis import strategies as st

from fcgrasp import convex
from fcgrasp.frames import frame_from_x
from fcgrasp.loading import polyhedron_from_arrays
from fcgrasp.shapes import prism


def _cube(size: float):
    box = trimesh.creation.box(extents=(size, size, size))
    return polyhedron_from_arrays(box.vertices, box.faces)


@pytest.mark.parametrize(
    ("normal", "expected"),
    [
        ((0.0, 0.0, 1.0), 4.0),  # a face: the 2 m square
        ((1.0, 1.0, 0.0), 4.0 * math.sqrt(2.0)),  # along a face diagonal: 2 x 2√2
        ((1.0, 1.0, 1.0), 4.0 * math.sqrt(3.0)),  # along the body diagonal: a hexagon
    ],
)
def test_cube_silhouettes_by_hand(normal, expected):
    unit = np.asarray(normal) / np.linalg.norm(normal)
    assert _cube(2.0).silhouette_area(unit) == pytest.approx(expected, rel=1e-12)


def _hull_area_2d(polyhedron, normal: np.ndarray) -> float:
    frame = frame_from_x(np.eye(3)[int(np.argmin(np.abs(normal)))], normal)
    return convex.area(convex.hull(convex.from_array(frame.project(polyhedron.vertices))))


@given(
    seed=st.integers(0, 2**32 - 1),
    count=st.integers(5, 40),
    direction=st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda v: np.linalg.norm(v) > 0.1),
)
def test_silhouette_is_the_hull_of_the_projected_vertices(seed, count, direction):
    points = np.random.default_rng(seed).normal(size=(count, 3)) * 0.05
    hull = trimesh.convex.convex_hull(points)
    polyhedron = polyhedron_from_arrays(hull.vertices, hull.faces)
    normal = np.asarray(direction) / np.linalg.norm(direction)
    expected = _hull_area_2d(polyhedron, normal)
    assert polyhedron.silhouette_area(normal) == pytest.approx(expected, rel=1e-9)


@given(direction=st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda v: np.linalg.norm(v) > 0.1))
def test_a_concave_object_projects_as_its_hull(direction):
    notched = [[0.0, 0.0], [0.08, 0.0], [0.08, 0.03], [0.03, 0.03], [0.03, 0.08], [0.0, 0.08]]
    mesh = prism(np.array(notched), 0.04)  # an L: the shipped paper example is convex now
    polyhedron = polyhedron_from_arrays(mesh.vertices, mesh.faces)
    normal = np.asarray(direction) / np.linalg.norm(direction)
    expected = _hull_area_2d(polyhedron, normal)
    assert polyhedron.silhouette_area(normal) == pytest.approx(expected, rel=1e-9)


def test_flat_vertices_have_no_hull_and_say_so():
    import dataclasses

    from fcgrasp.errors import MeshError

    cube = _cube(2.0)
    flat = dataclasses.replace(cube, vertices=cube.vertices * [1.0, 1.0, 0.0])
    with pytest.raises(MeshError, match="no convex hull"):
        flat.silhouette_area(np.array([0.0, 0.0, 1.0]))
