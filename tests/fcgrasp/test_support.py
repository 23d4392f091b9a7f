"""Support faces (the table plane z = min z) and the most stable resting pose."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh

from fcgrasp import shapes
from fcgrasp.errors import InputError
from fcgrasp.loading import load_polyhedron, polyhedron_from_arrays
from fcgrasp.polyhedron import Polyhedron
from fcgrasp.support import resting_pose, stable_resting_rotation

OBJECTS = Path(__file__).resolve().parents[2] / "scenarios" / "objects"

# The face lying on z = 0 of each shipped object (ids as in test_faces.py): prisms number
# their sides first, then the bottom; the wedge's first side is its bottom; the tetrahedron's
# triangle 0 is its base.
SUPPORT = {
    "cube.stl": 4,
    "box.obj": 4,
    "triangular_prism.ply": 3,
    "wedge.off": 0,
    "tetrahedron.stl": 0,
    "l_extrusion.obj": 6,
}


def from_mesh(mesh: trimesh.Trimesh, rotation: np.ndarray | None = None) -> Polyhedron:
    """The polyhedron of a mesh, optionally turned by ``rotation`` (3x3)."""
    vertices = mesh.vertices if rotation is None else mesh.vertices @ rotation.T
    return polyhedron_from_arrays(vertices, mesh.faces)


def placed(polyhedron: Polyhedron, transform: np.ndarray) -> Polyhedron:
    """The polyhedron moved by a 4x4 transform, rebuilt (and so its support faces recomputed)."""
    vertices = polyhedron.vertices @ transform[:3, :3].T + transform[:3, 3]
    return polyhedron_from_arrays(vertices, polyhedron.triangles)


def rotation_about(axis, degrees: float) -> np.ndarray:
    return trimesh.transformations.rotation_matrix(np.radians(degrees), axis)[:3, :3]


def assert_proper_pose(transform: np.ndarray) -> None:
    rotation = transform[:3, :3]
    np.testing.assert_allclose(rotation @ rotation.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(rotation) == pytest.approx(1.0)
    np.testing.assert_array_equal(transform[3], [0, 0, 0, 1])


# --- support faces ----------------------------------------------------------------------------


@pytest.mark.parametrize("name", sorted(SUPPORT))
def test_shipped_objects_stand_on_their_bottom_face(name):
    polyhedron = load_polyhedron(OBJECTS / name)
    assert polyhedron.support_faces == (SUPPORT[name],)
    face = polyhedron.faces[SUPPORT[name]]
    np.testing.assert_allclose(face.normal, [0, 0, 1], atol=1e-7)
    np.testing.assert_allclose(face.vertices[:, 2], polyhedron.bounds[0, 2], atol=1e-9)
    assert polyhedron.bounds[0, 2] == pytest.approx(0.0, abs=1e-9)
    assert face not in polyhedron.contactable_faces
    assert len(polyhedron.contactable_faces) == len(polyhedron.faces) - 1


def test_table_is_the_lowest_z_wherever_it_is():
    # The box lifted to z in [0.5, 0.54]: its bottom is still the support face.
    mesh = shapes.box(0.10, 0.06, 0.04)
    polyhedron = polyhedron_from_arrays(mesh.vertices + np.array([0.1, 0.2, 0.5]), mesh.faces)
    assert polyhedron.support_faces == (4,)


def test_upside_down_box_stands_on_its_old_top():
    # Turned half a turn about x: the old top (face 5, now at z = -0.04) is on the table.
    polyhedron = from_mesh(shapes.box(0.10, 0.06, 0.04), rotation_about([1, 0, 0], 180))
    assert polyhedron.support_faces == (5,)
    np.testing.assert_allclose(polyhedron.faces[5].normal, [0, 0, 1], atol=1e-12)


def test_two_feet_give_two_support_faces():
    # An arch: the U outline (0,0) (3,0) (3,3) (2,3) (2,1) (1,1) (1,3) (0,3) cm extruded 1 cm,
    # turned so the U opens downwards (z = -y): both leg ends lie at z = -0.03.
    outline = 0.01 * np.array([[0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]])
    turn = np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0]], dtype=float)
    polyhedron = from_mesh(shapes.prism(outline, 0.01), turn)
    # Sides 2 and 6 join outline vertices (3,3)-(2,3) and (1,3)-(0,3): the two leg ends.
    assert polyhedron.support_faces == (2, 6)
    for face_id in polyhedron.support_faces:
        assert polyhedron.faces[face_id].area == pytest.approx(1e-4)  # 1 x 1 cm
    assert len(polyhedron.contactable_faces) == 8


def test_a_tipped_object_has_no_support_face():
    # Turned 30 degrees about x, the box touches the table along an edge only.
    polyhedron = from_mesh(shapes.box(0.10, 0.06, 0.04), rotation_about([1, 0, 0], 30))
    assert polyhedron.support_faces == ()
    assert len(polyhedron.contactable_faces) == 6


def test_support_face_normal_tolerance_is_half_a_degree():
    # Tilted by 0.4 deg a face is still at most 0.4 deg from +z but no longer at one height,
    # so it is not a support face; the height test is 1e-6 of the size.
    box = shapes.box(0.10, 0.06, 0.04)
    assert from_mesh(box, rotation_about([1, 0, 0], 0.4)).support_faces == ()
    assert from_mesh(box, rotation_about([1, 0, 0], 1e-7)).support_faces == (4,)


# --- Polyhedron.with_support_faces -----------------------------------------------------------


@pytest.fixture(scope="module")
def box() -> Polyhedron:
    return load_polyhedron(OBJECTS / "box.obj")


def test_with_support_faces_replaces_sorts_and_deduplicates(box):
    changed = box.with_support_faces([5, 1, 5, np.int64(1)])
    assert changed.support_faces == (1, 5)
    assert [face.id for face in changed.contactable_faces] == [0, 2, 3, 4]
    assert box.support_faces == (4,)  # the original is unchanged
    assert changed.faces is box.faces


def test_a_copy_keeps_the_mesh_caches_only_while_the_mesh_stays():
    box = load_polyhedron(OBJECTS / "box.obj")
    size, facets = box.size, box.hull_facets
    kept = box.with_support_faces(())
    assert kept.__dict__["size"] is size and kept.__dict__["hull_facets"] is facets
    moved = box.replace(vertices=2.0 * box.vertices)
    assert "size" not in moved.__dict__ and moved.size == pytest.approx(2.0 * size)


def test_with_no_support_faces_every_face_is_contactable(box):
    assert len(box.with_support_faces(()).contactable_faces) == 6


@pytest.mark.parametrize("bad, message", [(6, "support face 6"), (-1, "support face -1")])
def test_with_support_faces_rejects_unknown_ids(box, bad, message):
    with pytest.raises(InputError, match=rf"{message} does not exist \(faces are 0\.\.5\)"):
        box.with_support_faces([0, bad])


@pytest.mark.parametrize("bad", [1.5, 2.0, "2", True])
def test_with_support_faces_rejects_non_integers(box, bad):
    with pytest.raises(InputError, match="support face ids must be integers"):
        box.with_support_faces([bad])


# --- resting pose -----------------------------------------------------------------------------


def test_box_standing_on_end_comes_to_rest_on_its_largest_face():
    # The 10 x 6 x 4 cm box stood on its 6 x 4 end (x turned to z). Resting heights of the
    # centre of mass: 0.02 on a 10 x 6 face, 0.03 on a 10 x 4, 0.05 on a 6 x 4: the lowest wins.
    polyhedron = from_mesh(shapes.box(0.10, 0.06, 0.04), rotation_about([0, 1, 0], 90))
    assert np.ptp(polyhedron.vertices[:, 2]) == pytest.approx(0.10)
    transform = resting_pose(polyhedron)
    assert_proper_pose(transform)
    rested = placed(polyhedron, transform)
    np.testing.assert_allclose(np.ptp(rested.vertices, axis=0)[2], 0.04, atol=1e-12)
    assert rested.bounds[0, 2] == pytest.approx(0.0, abs=1e-12)
    assert rested.center_of_mass[2] == pytest.approx(0.02)
    (support,) = rested.support_faces
    assert rested.faces[support].area == pytest.approx(0.006)


def test_box_on_its_largest_face_stays_put():
    polyhedron = from_mesh(shapes.box(0.10, 0.06, 0.04))
    rested = placed(polyhedron, resting_pose(polyhedron))
    assert rested.center_of_mass[2] == pytest.approx(0.02)
    assert rested.faces[rested.support_faces[0]].area == pytest.approx(0.006)


def test_tipped_tetrahedron_comes_back_to_rest_on_a_face():
    # Regular tetrahedron, edge 8 cm, turned by 40 deg about a skew axis: it stands on a vertex.
    tetrahedron = shapes.regular_tetrahedron(0.08)
    polyhedron = from_mesh(tetrahedron, rotation_about([1, 0.3, 0.2], 40))
    assert polyhedron.support_faces == ()
    transform = resting_pose(polyhedron)
    assert_proper_pose(transform)
    rested = placed(polyhedron, transform)
    # On a face: area sqrt(3)/4 a^2, centre of mass at a quarter of the height a sqrt(2/3).
    (support,) = rested.support_faces
    assert rested.faces[support].area == pytest.approx(np.sqrt(3) / 4 * 0.08**2)
    assert rested.center_of_mass[2] == pytest.approx(0.08 * np.sqrt(2 / 3) / 4)
    assert rested.bounds[0, 2] == pytest.approx(0.0, abs=1e-12)


def test_wedge_rests_on_its_slope():
    # Wedge 8 x 6 x 4 cm: the centre of mass (0.08/3, 0, 0.04/3) is 0.04/3 = 0.013333 above the
    # bottom, 0.08/3 above the back, and a third of the profile's altitude above the slope:
    # (1/3) * 0.08 * 0.04 / sqrt(0.08^2 + 0.04^2) = 0.011926, the lowest. Its foot on the slope,
    # (0.032, 0.024) in x-z, lies inside the slope (60 % of the way from (0.08, 0) to (0, 0.04)).
    polyhedron = load_polyhedron(OBJECTS / "wedge.off")
    rested = placed(polyhedron, resting_pose(polyhedron))
    assert rested.center_of_mass[2] == pytest.approx(0.08 * 0.04 / np.hypot(0.08, 0.04) / 3)
    (support,) = rested.support_faces
    assert support == 1  # face ids do not depend on the pose
    assert rested.faces[support].area == pytest.approx(np.hypot(0.08, 0.04) * 0.06, rel=1e-6)


def test_l_extrusion_rests_on_a_cap():
    # Heights of its centre of mass: 0.02 above either cap, 0.0304 above the x = 0 and y = 0
    # sides, (0.11 - 2 * 0.0304) / sqrt(2) = 0.0348 above the hull facet bridging the notch.
    polyhedron = load_polyhedron(OBJECTS / "l_extrusion.obj")
    rested = placed(polyhedron, resting_pose(polyhedron))
    assert rested.center_of_mass[2] == pytest.approx(0.02)
    assert np.ptp(rested.vertices[:, 2]) == pytest.approx(0.04)


def test_resting_pose_is_deterministic():
    tetrahedron = shapes.regular_tetrahedron(0.08)
    rotation = rotation_about([1, 0.3, 0.2], 40)
    first = resting_pose(from_mesh(tetrahedron, rotation))
    second = resting_pose(from_mesh(tetrahedron, rotation))
    np.testing.assert_array_equal(first, second)
    np.testing.assert_array_equal(
        stable_resting_rotation(from_mesh(tetrahedron, rotation)), first[:3, :3]
    )


def test_pose_on_face_turns_the_face_down_and_rests_it_on_the_table():
    # The triangular prism stands on its end (face 3, z = 0); face 2 is a side whose
    # inward normal (0.866, -0.5, 0) must become +z, the side then lying in z = 0.
    from fcgrasp.support import pose_on_face

    prism = load_polyhedron(OBJECTS / "triangular_prism.ply")
    pose = pose_on_face(prism, 2)
    rotation = pose[:3, :3]
    assert rotation @ prism.faces[2].normal == pytest.approx([0.0, 0.0, 1.0], abs=1e-12)
    assert np.linalg.det(rotation) == pytest.approx(1.0)
    on_table = prism.faces[2].vertices @ rotation.T + pose[:3, 3]
    assert on_table[:, 2] == pytest.approx(0.0, abs=1e-12)
    world = prism.vertices @ rotation.T + pose[:3, 3]
    assert world[:, 2].min() == pytest.approx(0.0, abs=1e-12)
    # The face it stands on as given keeps the mesh's frame exactly.
    assert np.array_equal(pose_on_face(prism, 3)[:3, :3], np.eye(3))


def test_pose_on_a_face_looking_down_turns_the_object_over():
    # The cube's top face has inward normal -z: the half turn, then the top on z = 0.
    from fcgrasp.support import pose_on_face

    cube = load_polyhedron(OBJECTS / "cube.stl")
    top = next(face.id for face in cube.faces if face.normal[2] < -0.99)
    pose = pose_on_face(cube, top)
    assert pose[:3, :3] @ cube.faces[top].normal == pytest.approx([0.0, 0.0, 1.0], abs=1e-12)
    assert np.linalg.det(pose[:3, :3]) == pytest.approx(1.0)
    on_table = cube.faces[top].vertices @ pose[:3, :3].T + pose[:3, 3]
    assert on_table[:, 2] == pytest.approx(0.0, abs=1e-12)


def test_a_noisy_bottom_merged_by_the_angle_tolerance_is_the_support_face():
    # A scanned box: its bottom's vertices stand up to 60 um off z = min z. Merged into one
    # face at 1 deg, the bottom was not a support face (1e-6 of the size is 0.08 um), so
    # the planner let a finger touch it.
    box = trimesh.creation.box(extents=(0.08, 0.06, 0.04)).subdivide().subdivide().subdivide()
    vertices = box.vertices.copy()
    bottom = np.isclose(vertices[:, 2], vertices[:, 2].min())
    noise = np.random.default_rng(7).uniform(0.0, 6e-5, size=int(bottom.sum()))
    vertices[bottom, 2] += noise
    noisy = polyhedron_from_arrays(
        vertices, box.faces, angle_tolerance=np.radians(1.0), patch_angle=0.0
    )
    assert len(noisy.faces) == 6
    (support,) = noisy.support_faces
    assert noisy.faces[support].normal[2] > 0.9999
    exact = polyhedron_from_arrays(vertices, box.faces, angle_tolerance=0.0, patch_angle=0.0)
    assert len(exact.faces) > 6  # at 0 deg the noisy bottom stays many faces


@pytest.mark.parametrize("extents", [(0.08, 0.05, 0.03), (0.1, 0.08, 0.002), (0.5, 0.4, 0.3)])
def test_a_box_standing_on_its_bottom_is_not_turned_onto_its_equally_stable_top(tmp_path, extents):
    # Top and bottom tie, and facet order chose the top: a half turn, R = diag(-1, 1, -1),
    # for a box that stood on its bottom already (trimesh's box saved as STL).
    box = trimesh.creation.box(extents=extents)
    box.apply_translation([0.0, 0.0, extents[2] / 2])
    box.export(tmp_path / "box.stl")
    polyhedron = load_polyhedron(tmp_path / "box.stl")
    assert np.array_equal(stable_resting_rotation(polyhedron), np.eye(3))
