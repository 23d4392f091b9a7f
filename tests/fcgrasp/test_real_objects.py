"""Objects as users have them: URDFs, touching pieces, tessellated surfaces, contactable faces."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
import shapely.geometry
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from fcgrasp.closure import check_force_closure
from fcgrasp.contactable import contactable_polyhedron, tip_clear_height
from fcgrasp.errors import FcgraspWarning, MeshError
from fcgrasp.loading import load_polyhedron, polyhedron_from_arrays
from fcgrasp.patches import DEFAULT_PATCH_ANGLE, reduced_mu, surface_contact
from fcgrasp.pieces import JOIN_GAP
from fcgrasp.planner import plan
from fcgrasp.urdf import read_urdf

BOX = trimesh.creation.box(extents=(0.04, 0.04, 0.04))


def _write_urdf(tmp_path, body: str, name: str = "object.urdf"):
    path = tmp_path / name
    path.write_text(f'<robot name="r">{body}</robot>')
    return path


def _mesh_link(scale="1 1 1", origin='xyz="0 0 0" rpy="0 0 0"', inertial=""):
    return (
        f'<link name="l">{inertial}<collision><origin {origin}/><geometry>'
        f'<mesh filename="box.obj" scale="{scale}"/></geometry></collision></link>'
    )


# --- URDF --------------------------------------------------------------------------------------


def test_a_urdf_gives_its_mesh_scaled_and_placed_and_its_inertial_origin(tmp_path):
    BOX.export(tmp_path / "box.obj")
    inertial = '<inertial><origin xyz="0.1 0 0.001"/><mass value="0.25"/></inertial>'
    origin = 'xyz="0.1 0 0" rpy="0 0 1.5707963267948966"'
    path = _write_urdf(tmp_path, _mesh_link("2 1 1", origin, inertial))
    urdf = read_urdf(path)
    assert urdf.mass == 0.25 and urdf.geometry == "collision"
    polyhedron = load_polyhedron(path)
    # x scaled by 2 (8 cm), then turned a quarter about z: 8 cm along y, moved 10 cm along x.
    lo, hi = polyhedron.bounds
    np.testing.assert_allclose(hi - lo, [0.04, 0.08, 0.04], atol=1e-9)
    np.testing.assert_allclose((hi + lo) / 2, [0.1, 0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(polyhedron.center_of_mass, [0.1, 0.0, 0.001])
    assert len(polyhedron.faces) == 6


def test_a_centre_of_mass_outside_the_solid_but_inside_its_hull_is_kept_with_a_warning(tmp_path):
    # An L of two 2 cm cubes and a third beside the first: the hull's corner (3, 3, 1) cm
    # is not in the solid, yet a mass distribution over the L can have it as its centre.
    corners = [(0.01, 0.01, 0.01), (0.03, 0.01, 0.01), (0.01, 0.03, 0.01)]
    cubes = [trimesh.creation.box(extents=(0.02,) * 3).apply_translation(c) for c in corners]
    ell = trimesh.boolean.union(cubes)
    ell.export(tmp_path / "ell.obj")
    inertial = '<inertial><origin xyz="0.028 0.028 0.01"/><mass value="0.1"/></inertial>'
    body = _mesh_link(inertial=inertial).replace("box.obj", "ell.obj")
    with pytest.warns(FcgraspWarning, match="lies outside the solid \\(inside its convex hull"):
        polyhedron = load_polyhedron(_write_urdf(tmp_path, body))
    np.testing.assert_allclose(polyhedron.center_of_mass, [0.028, 0.028, 0.01])


@settings(max_examples=30, deadline=None)
@given(weights=st.lists(st.floats(0.0, 1.0), min_size=8, max_size=8), push=st.floats(1e-4, 0.1))
def test_hull_contains_the_mixtures_of_the_vertices_and_not_points_beyond_a_face(weights, push):
    # Any mixture of the box's 8 corners is a possible centre of mass; a point pushed
    # out past the +x face by `push` m is not.
    polyhedron = polyhedron_from_arrays(*_arrays(BOX))
    corners = np.asarray(BOX.vertices)
    mixture = (np.array(weights) + 1e-9) @ corners / (sum(weights) + 8e-9)
    assert polyhedron.hull_contains(mixture)
    assert not polyhedron.hull_contains(mixture * [0, 1, 1] + [corners[:, 0].max() + push, 0, 0])


@pytest.mark.parametrize(
    "body, message",
    [
        ('<link name="a"/><link name="b"/>', "the URDF has 2 links; an object URDF has exactly"),
        ('<link name="a"><visual><geometry><box size="1 1 1"/></geometry></visual></link>',
         "the link's visual geometry is a box, not a mesh"),
        ('<link name="a"/>', "the link has no collision or visual mesh"),
        (_mesh_link(scale="1 0 1"), "the collision mesh scale must be positive"),
        (_mesh_link(inertial='<inertial><origin xyz="1 0 0"/></inertial>'),
         "the <inertial> origin [1.0, 0.0, 0.0] m lies outside the object's convex hull"),
    ],
)  # fmt: skip
def test_urdf_errors_say_what_is_wrong(tmp_path, body, message):
    BOX.export(tmp_path / "box.obj")
    with pytest.raises(MeshError, match=message.replace("[", r"\[").replace("]", r"\]")):
        load_polyhedron(_write_urdf(tmp_path, body))


# --- pieces ------------------------------------------------------------------------------------


def _two_cubes(gap: float) -> trimesh.Trimesh:
    first = trimesh.creation.box(extents=(0.05, 0.05, 0.05))
    second = first.copy()
    second.apply_translation([0.05 + gap, 0.0, 0.0])
    return trimesh.util.concatenate([first, second])


def test_two_cubes_touching_face_to_face_are_one_box():
    # A 10 x 5 x 5 cm box in two pieces 1 um apart: after the join, its 6 faces.
    joined = polyhedron_from_arrays(*_arrays(_two_cubes(1e-6)))
    assert joined.pieces == 2 and len(joined.faces) == 6
    assert joined.volume == pytest.approx(0.1 * 0.05 * 0.05, rel=2e-3)


@settings(max_examples=15, deadline=None)
@given(gap=st.floats(1e-7, 0.9 * JOIN_GAP))
def test_pieces_closer_than_the_join_gap_are_joined(gap):
    size = 0.1 + gap * 0.1
    joined = polyhedron_from_arrays(*_arrays(_two_cubes(gap * size)))
    assert joined.pieces == 2 and len(joined.faces) == 6


@pytest.mark.parametrize("degrees", [0.0, 30.0])
def test_the_join_gap_is_of_the_diameter_however_the_pieces_are_turned(degrees):
    # Two 5 cm cubes 13 um apart: 1.3 JOIN_GAP of their 10 cm length, beyond the 1.2 that
    # the pieces' growth closes when the size is that length, within it of their 12.2 cm
    # diameter. Measured by the bounding box, they joined turned 30 deg (11.2 cm) only.
    mesh = _two_cubes(1.3 * JOIN_GAP * 0.1)
    mesh.apply_transform(trimesh.transformations.rotation_matrix(math.radians(degrees), [0, 0, 1]))
    joined = polyhedron_from_arrays(*_arrays(mesh))
    assert joined.pieces == 2 and len(joined.faces) == 6


def test_pieces_sharing_vertices_with_other_triangulations_are_a_clear_error():
    # Exactly touching cubes: merged, their wall's corners are shared, its diagonals differ.
    with pytest.raises(MeshError, match="pieces touch along edges that more than two triangles"):
        polyhedron_from_arrays(*_arrays(_two_cubes(0.0)))


def test_convex_pieces_are_kept_for_the_simulator_and_their_hulls_are_the_solid():
    joined = polyhedron_from_arrays(*_arrays(_two_cubes(1e-6)))
    assert len(joined.convex_parts) == 2
    for part, x_min in zip(sorted(joined.convex_parts, key=lambda v: v[:, 0].min()),
                           (-0.025, 0.025 + 1e-6), strict=True):  # fmt: skip
        assert len(part) == 8  # the cube's own corners, not the grown ones
        assert part[:, 0].min() == pytest.approx(x_min, abs=1e-12)
        assert np.ptp(part, axis=0) == pytest.approx([0.05] * 3, abs=1e-12)


def test_a_concave_piece_keeps_no_parts():
    # An L of two boxes as one piece (concave), touching a cube: the simulator must
    # decompose the solid itself.
    ell = trimesh.creation.box(extents=(0.06, 0.02, 0.02)).union(
        trimesh.creation.box(extents=(0.02, 0.02, 0.06)).apply_translation([-0.02, 0, 0.02])
    )
    cube = trimesh.creation.box(extents=(0.02, 0.02, 0.02)).apply_translation([0.04 + 1e-6, 0, 0])
    joined = polyhedron_from_arrays(*_arrays(trimesh.util.concatenate([ell, cube])))
    assert joined.pieces == 2 and joined.convex_parts == ()


def test_pieces_apart_are_an_error_naming_the_gap():
    with pytest.raises(MeshError, match=r"2 pieces that do not join .* lie 1 mm from the others"):
        polyhedron_from_arrays(*_arrays(_two_cubes(0.001)))


# --- planar patches ----------------------------------------------------------------------------


def test_reduced_mu_by_hand():
    # atan 0.5 = 26.565 deg; less 10 deg: tan 16.565 deg = 0.29745.
    assert reduced_mu(0.5, math.radians(10)) == pytest.approx(0.297449, abs=1e-6)
    assert reduced_mu(0.5, 0.0) == 0.5
    assert reduced_mu(0.1, math.radians(10)) == 0.0  # atan 0.1 = 5.7 deg: no cone left


def test_a_tessellated_cylinder_becomes_patches_within_the_angle():
    # 96 sections, 3.75 deg apart: at 10 deg a patch takes at most 5 sections (its normals
    # within 7.5 deg of its middle one), so 96 / 5 -> at least 20 side patches.
    cylinder = trimesh.creation.cylinder(radius=0.04, height=0.08, sections=96)
    polyhedron = polyhedron_from_arrays(*_arrays(cylinder))
    assert polyhedron.patch_angle == DEFAULT_PATCH_ANGLE
    sides = [face for face in polyhedron.faces if abs(face.normal[2]) < 0.5]
    assert 20 <= len(sides) <= 48
    for face in polyhedron.faces:
        normals = -trimesh.triangles.normals(face.triangles)[0]
        assert (normals @ face.normal).min() >= math.cos(DEFAULT_PATCH_ANGLE) - 1e-12
        offsets = face.triangles.reshape(-1, 3) @ face.normal - face.offset
        assert np.abs(offsets).max() <= polyhedron.patch_distance + 1e-12
    exact = polyhedron_from_arrays(*_arrays(cylinder), patch_angle=0.0)
    assert len(exact.faces) == 98


def test_a_few_face_polyhedron_keeps_its_exact_faces():
    prism = trimesh.creation.cylinder(radius=0.04, height=0.08, sections=12)
    assert len(polyhedron_from_arrays(*_arrays(prism)).faces) == 14  # 12 sides + 2 caps


def test_surface_contact_moves_along_the_patch_normal_onto_its_triangle():
    # Two triangles folded 10 deg about the y axis; patch normal +z (inward), point at x = 0.5.
    tilt = math.radians(10)
    flat = [[0, 0, 0], [-1, 0, 0], [0, 1, 0]]  # winding: outward normal -z
    up = [[0, 0, 0], [0, 1, 0], [math.cos(tilt), 0, math.sin(tilt)]]
    triangles = np.array([flat, up], dtype=float)
    point, normal = surface_contact(triangles, np.array([0.0, 0.0, 1.0]), np.array([0.5, 0.2, 0.0]))
    np.testing.assert_allclose(point, [0.5, 0.2, 0.5 * math.tan(tilt)], atol=1e-12)
    np.testing.assert_allclose(normal, [-math.sin(tilt), 0.0, math.cos(tilt)], atol=1e-12)


def test_the_unreduced_mu_claims_closure_that_the_true_normals_deny():
    # Three contacts round a triangle's sides in a plane, each patch normal pointing at the
    # centre: force-closure at mu = 0.2 with the patch normals. The true normals lean 12 deg
    # the same way round (a twist of the surface under each patch): the cones, 11.3 deg wide,
    # no longer hold the torque about z. The reduced mu' = tan(11.3 - 12 deg) = 0 claims nothing.
    mu, lean = 0.2, math.radians(12)
    angles = np.radians([90, 210, 330])
    points = 0.03 * np.column_stack([np.cos(angles), np.sin(angles), np.zeros(3)])
    patch = -points / np.linalg.norm(points, axis=1, keepdims=True)
    turn = np.array([[math.cos(lean), -math.sin(lean), 0], [math.sin(lean), math.cos(lean), 0],
                     [0, 0, 1]])  # fmt: skip
    true = patch @ turn.T
    centre = np.zeros(3)
    points3 = np.vstack([points, [[0, 0, 0.01], [0, 0, -0.01]]])
    normals_patch = np.vstack([patch, [[0, 0, -1], [0, 0, 1]]])
    normals_true = np.vstack([true, [[0, 0, -1], [0, 0, 1]]])
    claimed = check_force_closure(points3, normals_patch, mu, centre, 0.03)
    actual = check_force_closure(points3, normals_true, mu, centre, 0.03)
    assert claimed.force_closure and not actual.force_closure
    assert reduced_mu(mu, lean) == 0.0


# --- contactable faces and the fingertip radius --------------------------------------------------


def test_no_contact_lower_than_the_fingertip_radius_above_the_table():
    # A 10 x 6 x 2.4 cm slab lying flat: with a 1 cm fingertip its sides keep z >= 1 cm.
    slab = trimesh.creation.box(extents=(0.10, 0.06, 0.024))
    slab.apply_translation([0, 0, 0.012])
    polyhedron = polyhedron_from_arrays(*_arrays(slab))
    result = plan(polyhedron, 0.5, security_distance=0.002, tip_radius=0.01)
    assert result.grasps
    assert result.grasps[0].points[:, 2].min() >= 0.01 + 0.002 - 1e-9
    low = plan(polyhedron, 0.5, security_distance=0.002, tip_radius=0.03)
    assert not low.grasps
    assert "too low above the table for the fingertip (radius 30 mm)" in low.reason


@pytest.mark.parametrize(
    ("outward_up", "height"),
    [
        (0.0, 0.01),  # a wall: the radius
        (-1.0, 0.02),  # under an overhang: the diameter
        (1.0, 0.0),  # a face turned up
        (math.cos(math.radians(45)), 0.01 * (1 - math.sqrt(0.5))),
        (-math.cos(math.radians(60)), 0.015),
    ],
)
def test_the_height_a_fingertip_needs_to_clear_the_table_by_hand(outward_up, height):
    assert tip_clear_height(0.01, outward_up) == pytest.approx(height, abs=1e-12)


def _faceted_prism():
    """A 36-sided prism (axis y, radius 5 cm) lying on an edge, its facets' outward
    normals at 5 + 10 k deg from +x in the xz plane, merged into patches of at most
    16 deg with h = 1 cm."""
    prism = trimesh.creation.cylinder(radius=0.05, height=0.08, sections=36)
    prism.apply_transform(trimesh.transformations.rotation_matrix(math.pi / 2, [1, 0, 0]))
    return polyhedron_from_arrays(
        *_arrays(prism), patch_angle=math.radians(16), patch_distance=0.01
    )


def _patch(polyhedron, degrees):
    """The id of the patch whose outward normal is ``degrees`` from +x in the xz plane."""
    outward = np.array([math.cos(math.radians(degrees)), 0.0, math.sin(math.radians(degrees))])
    (face,) = [f for f in polyhedron.faces if -f.normal @ outward > 1 - 1e-9]
    assert face.spread == pytest.approx(math.radians(15)) and len(face.triangles) == 8
    return face.id


def test_patches_far_from_the_table_stay_whole_and_those_low_down_are_dropped():
    polyhedron = _faceted_prism()
    contactable = contactable_polyhedron(polyhedron, 0.002, 0.01)
    # Facets at 15..45 deg, 50 mm and more above the lowest edge: nothing is cut.
    top = _patch(polyhedron, 30)
    assert contactable.faces[top] is polyhedron.faces[top]
    # Facets at -85..-55 deg lie at most r (1 - sin 50 deg) = 11.7 mm up, each needs
    # 1 cm (1 + sin 55 deg) = 18.2 mm or more: a fingertip there meets the table.
    assert "too low" in contactable.uncontactable[_patch(polyhedron, -70)]


@settings(max_examples=10, deadline=None)
@given(tilt=st.floats(0.0, 0.6), azimuth=st.floats(0.0, 2 * math.pi))
def test_every_point_left_on_a_cut_patch_clears_the_table_on_its_true_triangle(tilt, azimuth):
    polyhedron = _faceted_prism()
    up = np.array([math.sin(tilt) * math.cos(azimuth), math.sin(tilt) * math.sin(azimuth)])
    up = np.append(up, math.cos(tilt))
    contactable = contactable_polyhedron(polyhedron, 0.0, 0.01, up)
    table = float((polyhedron.vertices @ up).min())
    rng = np.random.default_rng(0)
    cut = [f for f in contactable.faces if f is not polyhedron.faces[f.id] and f.spread > 0]
    for face in cut:
        outline = shapely.geometry.Polygon(face.to_2d(face.vertices))
        low, high = np.array(outline.bounds[:2]), np.array(outline.bounds[2:])
        samples = low + rng.random((400, 2)) * (high - low)
        inside = [q for q in samples if outline.contains(shapely.geometry.Point(q))]
        for point in face.to_3d(np.array(inside)):
            true_point, normal = surface_contact(polyhedron.faces[face.id].triangles, face.normal,
                                                 point)  # fmt: skip
            assert (true_point - 0.01 * normal) @ up - 0.01 >= table - 1e-9


@settings(max_examples=15, deadline=None)
@given(
    corners=st.lists(
        st.tuples(*[st.floats(-0.05, 0.05, allow_nan=False)] * 3), min_size=8, max_size=10
    ),
    up=st.tuples(*[st.floats(-1, 1, allow_nan=False)] * 3).filter(lambda v: math.hypot(*v) > 0.5),
)
def test_no_fingertip_of_a_planned_contact_meets_the_table(corners, up):
    # Any convex object, any table normal: the sphere r out along each contact's true
    # outward normal stays above the plane through the lowest point along up.
    hull = trimesh.Trimesh(np.array(corners)).convex_hull
    if hull.volume < 1e-5 or not hull.is_volume:
        return
    up = np.array(up) / np.linalg.norm(up)
    polyhedron = polyhedron_from_arrays(*_arrays(hull))
    result = plan(polyhedron, 0.8, security_distance=0.002, tip_radius=0.025, up=up)
    table = float((polyhedron.vertices @ up).min())
    for grasp in result.grasps:
        centres = grasp.points - 0.025 * grasp.normals  # inward normals
        assert (centres @ up - 0.025 >= table - 1e-9).all()


def test_an_overhanging_face_keeps_only_its_part_high_enough_for_the_fingertip():
    # A prism whose trapezoid section widens from 4 cm at z = 0 to 8 cm at z = 2 cm: its
    # two slanted sides overhang at 45 deg, so a 1 cm fingertip needs
    # 1 cm (1 + sin 45 deg) = 17.07 mm; a wall needs 1 cm.
    section = [(-0.02, 0.0), (0.02, 0.0), (0.04, 0.02), (-0.04, 0.02)]
    prism = trimesh.creation.extrude_polygon(shapely.geometry.Polygon(section), 0.06)
    prism.apply_transform(trimesh.transformations.rotation_matrix(math.pi / 2, [1, 0, 0]))
    polyhedron = polyhedron_from_arrays(*_arrays(prism))
    assert np.ptp(polyhedron.vertices[:, 2]) == pytest.approx(0.02)
    contactable = contactable_polyhedron(polyhedron, 0.0, 0.01)
    slanted = [f for f in contactable.faces if abs(abs(f.normal[0]) - math.sqrt(0.5)) < 1e-9]
    assert len(slanted) == 2
    for face in slanted:
        assert face.vertices[:, 2].min() == pytest.approx(0.01 * (1 + math.sqrt(0.5)))
    walls = [f for f in contactable.faces if abs(abs(f.normal[1]) - 1) < 1e-9]
    assert len(walls) == 2
    for face in walls:
        assert face.vertices[:, 2].min() == pytest.approx(0.01)


def test_random_urdfs_objects_plan_with_grasps_verified_on_the_true_mesh():
    pybullet_data = pytest.importorskip("pybullet_data")
    for name in ("009", "023", "100"):
        path = os.path.join(pybullet_data.getDataPath(), "random_urdfs", name, f"{name}.urdf")
        polyhedron = load_polyhedron(path)
        result = plan(polyhedron, 0.5, tip_radius=0.01)
        assert result.grasps, (name, result.reason)
        grasp = result.grasps[0]
        _, distance, _ = trimesh.proximity.closest_point(polyhedron.mesh, grasp.points)
        assert distance.max() < 1e-7
        closure = check_force_closure(
            grasp.points, grasp.normals, 0.5, polyhedron.center_of_mass, polyhedron.torque_scale
        )
        assert closure.force_closure


def _arrays(mesh):
    return np.asarray(mesh.vertices), np.asarray(mesh.faces)


def test_a_face_bent_within_the_coplanarity_tolerance_is_planned_on_its_true_triangles():
    # A 5 cm cube whose top corner (+,+,+) is raised 3 um: the top's two triangles meet at
    # 0.005 deg, within the 0.01 deg tolerance, so they stay one face, with that spread.
    cube = trimesh.creation.box(extents=(0.05, 0.05, 0.05))
    vertices = np.array(cube.vertices)
    corner = np.flatnonzero((vertices > 0).all(axis=1))[0]
    vertices[corner, 2] += 3e-6
    polyhedron = polyhedron_from_arrays(vertices, np.asarray(cube.faces))
    (top,) = [face for face in polyhedron.faces if face.normal[2] < -0.999]
    assert len(polyhedron.faces) == 6
    assert 0 < top.spread < math.radians(0.01)
    flat = [face for face in polyhedron.faces if face.id != top.id and face.normal[0] > 0.999]
    assert flat[0].spread == 0.0  # the -x side did not move
    result = plan(polyhedron.with_support_faces([]), 0.5, top_k=10)
    on_top = [g for g in result.grasps if top in g.face_set.faces]
    assert on_top
    for grasp in on_top:
        k = list(grasp.face_set.faces).index(top)
        triangles = top.triangles
        cross = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
        inward = -cross / np.linalg.norm(cross, axis=1, keepdims=True)
        assert np.min(np.linalg.norm(inward - grasp.normals[k], axis=1)) < 1e-12
