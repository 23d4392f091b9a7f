"""The object's exact convex pieces: concave shapes whose cuts leave several bodies on a side.

A U, a cup and a square tube: one side of a cut through a reflex edge can be two or more
disconnected bodies (both arms of a U, opposite walls of a tube). Taken as one piece, Bullet
made one hull of them and the channel, the cup's inside, the tube's hole were solid.
"""

from __future__ import annotations

import hashlib

import numpy as np
import pytest
import trimesh
from pybullet_probe import PROBE_RADIUS, probed
from trimesh.creation import box

from executor.sim import object_body as sim_object
from executor.sim.object_body import (
    EXACT_VERSION,
    _is_convex,
    _mesh_key,
    convex_pieces,
    exact_parts,
)


def u_extrusion() -> trimesh.Trimesh:
    """A U 80 x 60 x 40 mm: a 20 mm base, two 20 mm arms, a 40 x 40 mm channel between them."""
    base = box(bounds=[(-0.04, -0.03, 0.0), (0.04, -0.01, 0.04)])
    left = box(bounds=[(-0.04, -0.03, 0.0), (-0.02, 0.03, 0.04)])
    right = box(bounds=[(0.02, -0.03, 0.0), (0.04, 0.03, 0.04)])
    return base.union(left, engine="manifold").union(right, engine="manifold")


def cup() -> trimesh.Trimesh:
    """A 60 x 60 x 40 mm box with a 40 x 40 x 30 mm cavity open at the top (10 mm walls)."""
    outside = box(bounds=[(-0.03, -0.03, 0.0), (0.03, 0.03, 0.04)])
    return outside.difference(box(bounds=[(-0.02, -0.02, 0.01), (0.02, 0.02, 0.05)]), "manifold")


def square_tube() -> trimesh.Trimesh:
    """A 60 x 60 x 40 mm box with a 40 x 40 mm square hole through it along z."""
    outside = box(bounds=[(-0.03, -0.03, 0.0), (0.03, 0.03, 0.04)])
    return outside.difference(box(bounds=[(-0.02, -0.02, -0.01), (0.02, 0.02, 0.05)]), "manifold")


def grid(low, high, n=5) -> np.ndarray:
    """n^3 points of the box [low, high]."""
    axes = [np.linspace(a, b, n) for a, b in zip(low, high, strict=True)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)


# mesh, pieces, the empty space (a box 1 mm inside the channel / cavity / hole), its centre
SHAPES = {
    "u": (u_extrusion, 3, ((-0.019, -0.009, 0.001), (0.019, 0.029, 0.039)), (0.0, 0.01, 0.02)),
    "cup": (cup, 5, ((-0.019, -0.019, 0.011), (0.019, 0.019, 0.039)), (0.0, 0.0, 0.025)),
    "tube": (square_tube, 4, ((-0.019, -0.019, 0.001), (0.019, 0.019, 0.039)), (0.0, 0.0, 0.02)),
}


@pytest.mark.parametrize("name", SHAPES)
def test_every_piece_is_convex_and_the_pieces_are_the_object(name):
    make, count, _, _ = SHAPES[name]
    mesh = make()
    pieces = convex_pieces(mesh)
    assert pieces is not None and len(pieces) == count
    for piece in pieces:
        assert piece.body_count == 1
        assert piece.convex_hull.volume == pytest.approx(piece.volume, rel=1e-6)
    assert sum(piece.volume for piece in pieces) == pytest.approx(mesh.volume, rel=1e-9)
    points = np.random.default_rng(0).uniform(*mesh.bounds, size=(2000, 3))
    inside = np.any([piece.contains(points) for piece in pieces], axis=0)
    assert np.mean(inside == mesh.contains(points)) > 0.999


@pytest.mark.parametrize("name", SHAPES)
def test_no_piece_fills_the_empty_space(name):
    """Bullet takes each piece's convex hull: no hull may reach into the channel/cavity/hole."""
    make, _, (low, high), centre = SHAPES[name]
    empty = np.vstack([grid(low, high), centre])
    assert not make().contains(empty).any()  # the points are outside the object itself
    for piece in convex_pieces(make()):
        assert not piece.convex_hull.contains(empty).any()


def test_disconnected_bodies_are_pieces_of_their_own():
    """Two boxes apart (no reflex edge at all) are two pieces, not one hull over both."""
    mesh = trimesh.util.concatenate(
        [
            box(bounds=[(0, 0, 0), (0.01, 0.01, 0.01)]),
            box(bounds=[(0.03, 0, 0), (0.04, 0.01, 0.01)]),
        ]
    )
    pieces = convex_pieces(mesh)
    assert len(pieces) == 2 and all(_is_convex(piece) for piece in pieces)


def test_a_piece_that_is_not_convex_falls_back(monkeypatch):
    """A piece without reflex edges whose hull is not itself (a degenerate cut): no exact
    decomposition, so create_object_body falls back to V-HACD."""
    monkeypatch.setattr(sim_object, "_is_convex", lambda mesh: False)
    assert convex_pieces(u_extrusion()) is None


def test_the_cache_key_has_the_algorithms_version(tmp_path, monkeypatch):
    mesh = u_extrusion()
    vertices, faces = mesh.vertices, mesh.faces
    assert _mesh_key(vertices, faces, EXACT_VERSION) != _mesh_key(vertices, faces, "exact-1")
    assert _mesh_key(vertices, faces, EXACT_VERSION) == _mesh_key(vertices, faces, EXACT_VERSION)
    # a decomposition cached by the old key (no version: both arms one piece) is not served
    old_key = hashlib.sha256(
        np.round(vertices, 9).tobytes() + np.asarray(faces, np.int64).tobytes()
    ).hexdigest()[:16]
    stale = tmp_path / f"convex_{old_key}.obj"
    stale.write_text("stale\n")
    out = exact_parts(vertices, faces, tmp_path)
    assert out != stale and out.read_text().count("o piece_") == 3
    # a new version, a new file
    monkeypatch.setattr(sim_object, "EXACT_VERSION", "exact-test")
    assert exact_parts(vertices, faces, tmp_path) != out


def test_pybullet_sees_the_u_channel(tmp_path):
    """A probe in the channel is clear of the object in PyBullet (it was inside the hull)."""
    with probed(u_extrusion(), tmp_path) as (distance, shape):
        assert shape == "exact convex pieces"
        # 20 mm to the arms and to the base, less the probe's radius
        assert distance([0.0, 0.01, 0.02]) == pytest.approx(0.02 - PROBE_RADIUS, abs=1e-5)


def test_a_solid_joined_from_convex_pieces_collides_as_those_pieces(tmp_path):
    """The U as three boxes 1 um apart (a convex decomposition's pieces, as random_urdfs
    are): Bullet's shape is the pieces, so the channel is empty and the walls are where
    the planner's joined solid has them."""
    from fcgrasp.loading import polyhedron_from_arrays

    gap = 1e-6
    pieces = [
        box(bounds=[(-0.02 + gap, -0.03, 0.0), (0.02 - gap, -0.01, 0.04)]),
        box(bounds=[(-0.04, -0.03, 0.0), (-0.02, 0.03, 0.04)]),
        box(bounds=[(0.02, -0.03, 0.0), (0.04, 0.03, 0.04)]),
    ]
    joined = trimesh.util.concatenate(pieces)
    polyhedron = polyhedron_from_arrays(joined.vertices, joined.faces)
    assert polyhedron.pieces == 3 and len(polyhedron.convex_parts) == 3
    with probed(polyhedron.mesh, tmp_path, polyhedron.convex_parts) as (distance, shape):
        assert shape == "source convex pieces"
        assert distance([0.0, 0.01, 0.02]) == pytest.approx(0.02 - PROBE_RADIUS, abs=1e-5)
        assert distance([0.0, -0.04, 0.02]) == pytest.approx(0.01 - PROBE_RADIUS, abs=1e-5)
        assert distance([0.05, 0.0, 0.02]) == pytest.approx(0.01 - PROBE_RADIUS, abs=1e-5)
