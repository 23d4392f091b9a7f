"""The object's size is its diameter, the same however it is turned; nesting allows noise only."""

from __future__ import annotations

import types

import numpy as np
import pytest
from scipy.spatial.distance import pdist
from scipy.spatial.transform import Rotation

from fcgrasp.frames import FaceMap, projected_box
from fcgrasp.nesting import nested_stage
from fcgrasp.tolerances import Tolerances, object_diameter


@pytest.mark.parametrize("seed", range(5))
def test_the_diameter_is_the_farthest_pair_and_does_not_turn(seed):
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(300, 3)) * [0.05, 0.03, 0.01]
    assert object_diameter(points) == pytest.approx(pdist(points).max(), rel=1e-12)
    rotation = Rotation.random(random_state=rng).as_matrix()
    moved = points @ rotation.T + rng.uniform(-0.5, 0.5, 3)
    assert object_diameter(moved) == pytest.approx(object_diameter(points), rel=1e-12)


def test_the_diameter_of_a_cube_and_of_degenerate_points():
    cube = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float)
    assert object_diameter(cube * 0.1) == pytest.approx(0.1 * np.sqrt(3))  # the box's: 0.1
    flat = np.column_stack([np.random.default_rng(0).uniform(size=(50, 2)), np.zeros(50)])
    assert object_diameter(flat) == pytest.approx(pdist(flat).max())
    line = np.outer(np.linspace(0, 1, 20), [1.0, 2.0, 2.0])
    assert object_diameter(line) == pytest.approx(3.0)
    assert object_diameter(np.ones((6, 3))) == 0.0
    assert object_diameter(cube * 1e-300) == pytest.approx(np.sqrt(3) * 1e-300)


def _kite(poke: float):
    """A convex kite with one corner ``poke`` beyond the hypotenuse x + y = 1 (across it)."""
    tip = 0.5 + poke / np.sqrt(2) / 2
    return [(0.1, 0.1), (0.85, 0.1), (tip, tip), (0.1, 0.85)]


@pytest.mark.parametrize("poke, inside", [(0.0, True), (5e-4, True), (7e-3, False)])
def test_a_projection_is_inside_another_only_up_to_the_tie(poke, inside):
    """Size 100 (tie 1e-3): a corner half the tie across the other's border is noise, one 7
    times the tie is not, though its area is far below a tie-wide sliver along the border."""
    tol = Tolerances.for_size(100.0)
    triangle = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)]
    faces = tuple(
        types.SimpleNamespace(area=1.0, convex_pieces=(piece,), piece_vertices=tuple(piece))
        for piece in (_kite(2 * poke), triangle, triangle)
    )
    same = FaceMap(1.0, 0.0, 0.0, 1.0, 0.0, 0.0)  # the faces' own coordinates are the plane's
    boxes = [projected_box(face, same) for face in faces]
    verdict = nested_stage(faces, None, (same,) * 3, boxes, tol)
    assert verdict == ("3.1: A^s_1 inside A^s_2" if inside else None)
