"""Planar faces of the shipped objects against hand-computed values; properties of the grouping."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np
import pytest
import trimesh
from hypothesis import example, given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon

from fcgrasp import shapes
from fcgrasp.errors import FcgraspWarning
from fcgrasp.faces import DEFAULT_ANGLE_TOLERANCE, build_faces, group_faces
from fcgrasp.loading import load_polyhedron, polyhedron_from_arrays
from fcgrasp.polyhedron import Face, Polyhedron

OBJECTS = Path(__file__).resolve().parents[2] / "scenarios" / "objects"

S3 = np.sqrt(3.0)
SQ5 = np.sqrt(5.0)

# Each expected face: (inward normal, centroid in m, area in m^2, number of polygon vertices).
# Prisms (shapes.prism) number their faces: the sides in outline order, then bottom, then top.

# cube.stl: 5 cm cube centred on the z axis standing on z = 0; sides 0.05 x 0.05 = 0.0025 m^2.
# Volume 0.05^3 = 1.25e-4 m^3, centre of mass (0, 0, 0.025).
CUBE = [
    ([0, 1, 0], [0, -0.025, 0.025], 0.0025, 4),  # y = -0.025
    ([-1, 0, 0], [0.025, 0, 0.025], 0.0025, 4),  # x = +0.025
    ([0, -1, 0], [0, 0.025, 0.025], 0.0025, 4),  # y = +0.025
    ([1, 0, 0], [-0.025, 0, 0.025], 0.0025, 4),  # x = -0.025
    ([0, 0, 1], [0, 0, 0], 0.0025, 4),  # bottom
    ([0, 0, -1], [0, 0, 0.05], 0.0025, 4),  # top
]

# box.obj: 10 x 6 x 4 cm. Long sides 0.10 x 0.04 = 0.004, short sides 0.06 x 0.04 = 0.0024,
# caps 0.10 x 0.06 = 0.006. Volume 0.10 * 0.06 * 0.04 = 2.4e-4, centre of mass (0, 0, 0.02).
BOX = [
    ([0, 1, 0], [0, -0.03, 0.02], 0.004, 4),
    ([-1, 0, 0], [0.05, 0, 0.02], 0.0024, 4),
    ([0, -1, 0], [0, 0.03, 0.02], 0.004, 4),
    ([1, 0, 0], [-0.05, 0, 0.02], 0.0024, 4),
    ([0, 0, 1], [0, 0, 0], 0.006, 4),
    ([0, 0, -1], [0, 0, 0.04], 0.006, 4),
]

# triangular_prism.ply: equilateral triangle of circumradius R = 0.04 (vertices at -150, -30
# and 90 degrees, so the first edge lies at y = -R/2 = -0.02), extruded 0.06.
# Side length R*sqrt(3) = 0.069282, side faces 0.069282 * 0.06 = 0.0041569; the side over the
# edge whose midpoint is at angle 30 deg has outward normal (cos 30, sin 30, 0), centroid
# (R/2)(cos 30, sin 30) = (0.017321, 0.01). Caps (3 sqrt(3)/4) R^2 = 0.0020785.
# Volume 0.0020785 * 0.06 = 1.24708e-4, centre of mass (0, 0, 0.03).
PRISM_SIDE, PRISM_CAP = 0.04 * S3 * 0.06, 3 * S3 / 4 * 0.04**2
PRISM = [
    ([0, 1, 0], [0, -0.02, 0.03], PRISM_SIDE, 4),
    ([-S3 / 2, -0.5, 0], [0.01 * S3, 0.01, 0.03], PRISM_SIDE, 4),
    ([S3 / 2, -0.5, 0], [-0.01 * S3, 0.01, 0.03], PRISM_SIDE, 4),
    ([0, 0, 1], [0, 0, 0], PRISM_CAP, 3),
    ([0, 0, -1], [0, 0, 0.06], PRISM_CAP, 3),
]

# wedge.off: 8 cm long (x), 6 cm deep (y, centred), 4 cm high at x = 0; profile in x-z is the
# right triangle (0,0), (0.08,0), (0,0.04). Bottom 0.08 x 0.06 = 0.0048; slope
# sqrt(0.08^2 + 0.04^2) x 0.06 = 0.0894427 x 0.06 = 0.0053666 with outward normal along
# (0.04, 0, 0.08), i.e. (1, 0, 2)/sqrt(5); back x = 0: 0.04 x 0.06 = 0.0024; the triangular ends
# 0.08 x 0.04 / 2 = 0.0016 with centroid (0.08/3, +-0.03, 0.04/3).
# Volume 0.0016 * 0.06 = 9.6e-5, centre of mass (0.08/3, 0, 0.04/3) = (0.026667, 0, 0.013333).
WEDGE = [
    ([0, 0, 1], [0.04, 0, 0], 0.0048, 4),
    ([-1 / SQ5, 0, -2 / SQ5], [0.04, 0, 0.02], np.hypot(0.08, 0.04) * 0.06, 4),
    ([1, 0, 0], [0, 0, 0.02], 0.0024, 4),
    ([0, 1, 0], [0.08 / 3, -0.03, 0.04 / 3], 0.0016, 3),
    ([0, -1, 0], [0.08 / 3, 0.03, 0.04 / 3], 0.0016, 3),
]

# tetrahedron.stl: regular, edge a = 0.08, base circumradius a/sqrt(3), inradius r = a/(2 sqrt(3))
# = 0.023094, apex height h = a sqrt(2/3) = 0.065320. A side over the base edge at y = -r has
# outward normal (0, -h, r)/(slant a sqrt(3)/2) = (0, -2 sqrt(2)/3, 1/3); the other two are that
# turned by +-120 deg. Face centroid = mean of its corners: (0, -2r/3, h/3). Areas sqrt(3)/4 a^2
# = 0.0027713. Volume a^3/(6 sqrt(2)) = 6.03398e-5, centre of mass (0, 0, h/4) = (0, 0, 0.016330).
A, R_IN, H_TET = 0.08, 0.08 / (2 * S3), 0.08 * np.sqrt(2 / 3)
T_AREA, T_XY, T_Z = S3 / 4 * A**2, 2 * np.sqrt(2) / 3, 1 / 3


def _turned(degrees: float) -> tuple[list, list]:
    """Inward normal and centroid of the side face whose base edge midpoint is at ``degrees``."""
    c, s = np.cos(np.radians(degrees)), np.sin(np.radians(degrees))
    normal = [-T_XY * c, -T_XY * s, -T_Z]
    centroid = [2 * R_IN / 3 * c, 2 * R_IN / 3 * s, H_TET / 3]
    return normal, centroid


TETRAHEDRON = [
    ([0, 0, 1], [0, 0, 0], T_AREA, 3),
    (*_turned(-90), T_AREA, 3),
    (*_turned(30), T_AREA, 3),
    (*_turned(150), T_AREA, 3),
]

# l_extrusion.obj: the L outline (0,0) (8,0) (8,3) (3,3) (3,8) (0,8) cm extruded 4 cm.
# Side areas: 8x4 = 32, 3x4 = 12, 5x4 = 20, 5x4 = 20, 3x4 = 12, 8x4 = 32 cm^2.
# Caps: an 8x3 rectangle (24 cm^2, centroid (4, 1.5)) plus a 3x5 one (15 cm^2, centroid
# (1.5, 5.5)) = 39 cm^2 with centroid x = (24*4 + 15*1.5)/39 = 3.03846 cm, y the same by symmetry.
# Volume 39 * 4 = 156 cm^3 = 1.56e-4 m^3, centre of mass (0.0303846, 0.0303846, 0.02).
L_BAR = (24 * 4 + 15 * 1.5) / 39 / 100
L_SHAPE = [
    ([0, 1, 0], [0.04, 0, 0.02], 0.0032, 4),
    ([-1, 0, 0], [0.08, 0.015, 0.02], 0.0012, 4),
    ([0, -1, 0], [0.055, 0.03, 0.02], 0.0020, 4),
    ([-1, 0, 0], [0.03, 0.055, 0.02], 0.0020, 4),
    ([0, -1, 0], [0.015, 0.08, 0.02], 0.0012, 4),
    ([1, 0, 0], [0, 0.04, 0.02], 0.0032, 4),
    ([0, 0, 1], [L_BAR, L_BAR, 0], 0.0039, 6),
    ([0, 0, -1], [L_BAR, L_BAR, 0.04], 0.0039, 6),
]

# Binary STL and PLY store float32 coordinates (relative error ~6e-8), hence the tolerances below.
REL, ATOL = 1e-6, 1e-7

SHIPPED = {
    "cube.stl": (CUBE, 1.25e-4, [0, 0, 0.025]),
    "box.obj": (BOX, 2.4e-4, [0, 0, 0.02]),
    "triangular_prism.ply": (PRISM, PRISM_CAP * 0.06, [0, 0, 0.03]),
    "wedge.off": (WEDGE, 9.6e-5, [0.08 / 3, 0, 0.04 / 3]),
    "tetrahedron.stl": (TETRAHEDRON, A**3 / (6 * np.sqrt(2)), [0, 0, H_TET / 4]),
    "l_extrusion.obj": (L_SHAPE, 1.56e-4, [L_BAR, L_BAR, 0.02]),
}


def newell_area_vector(loop: np.ndarray) -> np.ndarray:
    """Twice the vector area of a closed 3-D polygon (Newell): along the side it turns CCW about."""
    return np.cross(loop, np.roll(loop, -1, axis=0)).sum(axis=0)


def assert_face_is_consistent(face: Face) -> None:
    """Unit normal, vertices on the plane, outer loop CCW seen from outside, holes CW."""
    assert np.linalg.norm(face.normal) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(face.vertices @ face.normal, face.offset, atol=1e-12)
    outward = -face.normal
    outer = newell_area_vector(face.vertices) @ outward / 2
    holes = sum(newell_area_vector(hole) @ outward / 2 for hole in face.holes)
    assert outer > 0  # counter-clockwise seen from outside
    assert all(newell_area_vector(hole) @ outward < 0 for hole in face.holes)
    assert outer + holes == pytest.approx(face.area, rel=1e-9)
    assert Polygon(face.to_2d(face.vertices)).exterior.is_ccw
    np.testing.assert_allclose(face.to_3d(face.to_2d(face.vertices)), face.vertices, atol=1e-12)


@pytest.fixture(scope="module", params=sorted(SHIPPED))
def shipped(request) -> tuple[str, Polyhedron]:
    return request.param, load_polyhedron(OBJECTS / request.param)


def test_shipped_object_faces_match_hand_computed_values(shipped):
    name, polyhedron = shipped
    expected, _, _ = SHIPPED[name]
    assert len(polyhedron.faces) == len(expected)
    for face, (normal, centroid, area, corners) in zip(polyhedron.faces, expected, strict=True):
        np.testing.assert_allclose(face.normal, normal, atol=ATOL, err_msg=f"{name} {face.id}")
        np.testing.assert_allclose(face.centroid, centroid, atol=ATOL, err_msg=f"{name} {face.id}")
        assert face.area == pytest.approx(area, rel=REL)
        assert len(face.vertices) == corners and face.holes == ()


def test_shipped_object_volume_and_centre_of_mass(shipped):
    name, polyhedron = shipped
    _, volume, center_of_mass = SHIPPED[name]
    assert polyhedron.volume == pytest.approx(volume, rel=REL)
    np.testing.assert_allclose(polyhedron.center_of_mass, center_of_mass, atol=ATOL)


def test_shipped_object_faces_are_ccw_from_outside_and_planar(shipped):
    _, polyhedron = shipped
    for face in polyhedron.faces:
        assert_face_is_consistent(face)
        assert face.id == polyhedron.faces.index(face)
    assert sum(face.area for face in polyhedron.faces) == pytest.approx(polyhedron.mesh.area)


def test_face_triangles_cover_the_face():
    polyhedron = load_polyhedron(OBJECTS / "l_extrusion.obj")
    assert sum(len(face.triangles) for face in polyhedron.faces) == len(polyhedron.triangles)
    cap = polyhedron.faces[6]
    # The L cap is triangulated into 6 - 2 = 4 triangles, all in the plane z = 0.
    assert cap.triangles.shape == (4, 3, 3)
    np.testing.assert_allclose(cap.triangles[:, :, 2], 0.0)


def test_box_face_corners():
    polyhedron = load_polyhedron(OBJECTS / "box.obj")
    bottom = polyhedron.faces[4]
    corners = {tuple(v) for v in np.round(bottom.vertices, 9)}
    assert corners == {(x, y, 0.0) for x in (-0.05, 0.05) for y in (-0.03, 0.03)}
    # Seen from below (outside the bottom face), counter-clockwise means clockwise seen from
    # above: the signed x-y area of the loop is negative.
    assert newell_area_vector(bottom.vertices)[2] == pytest.approx(-2 * 0.006)


def test_l_extrusion_caps_are_non_convex_hexagons():
    polyhedron = load_polyhedron(OBJECTS / "l_extrusion.obj")
    for face in polyhedron.faces[6:]:
        outline = Polygon(face.to_2d(face.vertices))
        assert len(face.vertices) == 6 and outline.is_valid
        assert outline.area == pytest.approx(0.0039)
        # The convex hull adds the triangle (8,3) (3,3) (3,8) of 5 x 5 / 2 = 12.5 cm^2: 51.5 cm^2.
        assert outline.convex_hull.area == pytest.approx(0.00515)
        corners = {tuple(v[:2]) for v in np.round(face.vertices, 9)}
        assert corners == {(0, 0), (0.08, 0), (0.08, 0.03), (0.03, 0.03), (0.03, 0.08), (0, 0.08)}


def test_finely_triangulated_box_groups_into_six_faces():
    # A 10 x 6 x 4 cm box, each of its 12 triangles split 4**3 = 64 times: 768 triangles.
    mesh = trimesh.creation.box((0.10, 0.06, 0.04))
    vertices, triangles = mesh.vertices, mesh.faces
    for _ in range(3):
        vertices, triangles = trimesh.remesh.subdivide(vertices, triangles)
    assert len(triangles) == 768
    polyhedron = polyhedron_from_arrays(vertices, triangles)
    assert len(polyhedron.faces) == 6
    areas = sorted(face.area for face in polyhedron.faces)
    assert areas == pytest.approx([0.0024, 0.0024, 0.004, 0.004, 0.006, 0.006])
    for face in polyhedron.faces:
        assert len(face.vertices) == 4  # the points subdividing the edges are dropped
        assert len(face.triangles) == 128
        assert_face_is_consistent(face)


def bent_prism(fold_degrees: float) -> trimesh.Trimesh:
    """A prism whose y = 0.04 side is folded along its middle by ``fold_degrees``.

    Outline (0,0) (0.08,0) (0.08,0.04) (0.04,0.04+d) (0,0.04) with d = 0.04 tan(fold/2): the
    two halves of the side each tilt by fold/2, so their normals are ``fold_degrees`` apart.
    """
    rise = 0.04 * np.tan(np.radians(fold_degrees) / 2)
    outline = np.array([[0, 0], [0.08, 0], [0.08, 0.04], [0.04, 0.04 + rise], [0, 0.04]])
    return shapes.prism(outline, 0.03)


@pytest.mark.parametrize(
    "tolerance_degrees, count", [(None, 7), (0.1, 7), (0.4, 7), (0.6, 6), (2.0, 6)]
)
def test_angle_tolerance_groups_a_face_folded_by_half_a_degree(tolerance_degrees, count):
    mesh = bent_prism(0.5)
    tolerance = (
        DEFAULT_ANGLE_TOLERANCE if tolerance_degrees is None else np.radians(tolerance_degrees)
    )
    polyhedron = polyhedron_from_arrays(
        mesh.vertices, mesh.faces, angle_tolerance=tolerance, patch_angle=0.0
    )
    assert len(polyhedron.faces) == count
    if count == 6:
        # The two halves (sides 2 and 3) become one face of 6 corners; both halves have area
        # 0.03 * 0.04 / cos(0.25 deg), and the area-weighted normal is -y exactly.
        merged = polyhedron.faces[2]
        assert len(merged.vertices) == 6
        assert merged.area == pytest.approx(2 * 0.0012 / np.cos(np.radians(0.25)))
        np.testing.assert_allclose(merged.normal, [0, -1, 0], atol=1e-12)
    else:
        tilt = np.degrees(np.arccos(polyhedron.faces[2].normal @ polyhedron.faces[3].normal))
        assert tilt == pytest.approx(0.5)


def test_face_with_a_hole():
    # A 6 x 6 cm square with a 2 x 2 cm square hole in the middle, extruded 3 cm: the caps have
    # one hole each and area 36 - 4 = 32 cm^2; 4 outer and 4 inner sides. Volume 32 * 3 = 96 cm^3.
    frame = Polygon([(0, 0), (6, 0), (6, 6), (0, 6)], [[(2, 2), (4, 2), (4, 4), (2, 4)]])
    mesh = trimesh.creation.extrude_polygon(frame, 3.0)
    polyhedron = polyhedron_from_arrays(mesh.vertices * 0.01, mesh.faces)
    assert len(polyhedron.faces) == 10
    assert polyhedron.volume == pytest.approx(9.6e-5)
    caps = [face for face in polyhedron.faces if abs(face.normal[2]) > 0.5]
    assert len(caps) == 2
    for cap in caps:
        assert cap.area == pytest.approx(0.0032)
        assert len(cap.vertices) == 4 and len(cap.holes) == 1 and len(cap.holes[0]) == 4
        assert_face_is_consistent(cap)
        hole = {tuple(v[:2]) for v in np.round(cap.holes[0], 9)}
        assert hole == {(x, y) for x in (0.02, 0.04) for y in (0.02, 0.04)}


def test_face_ids_are_stable_for_the_same_file():
    first = load_polyhedron(OBJECTS / "wedge.off")
    second = load_polyhedron(OBJECTS / "wedge.off")
    for a, b in zip(first.faces, second.faces, strict=True):
        assert a.id == b.id
        np.testing.assert_array_equal(a.normal, b.normal)
        np.testing.assert_array_equal(a.centroid, b.centroid)
        np.testing.assert_array_equal(a.vertices, b.vertices)


def test_face_ids_follow_the_first_triangle_of_each_face():
    mesh = shapes.box(0.10, 0.06, 0.04)
    labels = group_faces(mesh, DEFAULT_ANGLE_TOLERANCE)
    _, first = np.unique(labels, return_index=True)
    assert np.all(np.diff(first) > 0)  # face k's first triangle comes before face k+1's
    # Reordered triangles renumber the faces: the old top (triangles 10, 11) now comes first.
    order = np.r_[10, 11, 0:10]
    reordered = polyhedron_from_arrays(mesh.vertices, mesh.faces[order])
    np.testing.assert_allclose(reordered.faces[0].normal, [0, 0, -1])
    np.testing.assert_allclose(reordered.faces[1].normal, [0, 1, 0])


# --- property test: random convex polyhedra ---------------------------------------------------


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), count=st.integers(5, 40))
@example(seed=262562, count=37)  # two hull triangles 0.0099 deg apart: one bent face
def test_random_convex_polyhedra(seed, count):
    rng = np.random.default_rng(seed)
    hull = trimesh.convex.convex_hull(rng.uniform(-0.05, 0.05, size=(count, 3)))
    polyhedron = polyhedron_from_arrays(hull.vertices, hull.faces, patch_angle=0.0)
    faces = polyhedron.faces
    assert sum(face.area for face in faces) == pytest.approx(hull.area, rel=1e-9)
    assert polyhedron.volume == pytest.approx(hull.volume, rel=1e-9)
    edges: dict[tuple[int, int], int] = {}
    corners: set[int] = set()
    index = {tuple(v): i for i, v in enumerate(polyhedron.vertices)}
    for face in faces:
        assert np.linalg.norm(face.normal) == pytest.approx(1.0, abs=1e-12)
        # Inward: the centre of mass, and indeed the whole convex solid, is on the inner side.
        assert (polyhedron.center_of_mass - face.centroid) @ face.normal > 0
        # Triangles within the angle tolerance (0.01 deg) may merge into a slightly bent face;
        # its vertices then leave its mean plane by up to sin(0.01 deg) x diameter = 3e-6 m.
        slack = np.sin(DEFAULT_ANGLE_TOLERANCE) * 0.1 * np.sqrt(3) + 1e-12
        assert (polyhedron.vertices @ face.normal >= face.offset - slack).all()
        assert newell_area_vector(face.vertices) @ -face.normal > 0
        loop = [index[tuple(v)] for v in face.vertices]
        corners.update(loop)
        for a, b in zip(loop, np.roll(loop, -1), strict=True):
            key = (min(a, int(b)), max(a, int(b)))
            edges[key] = edges.get(key, 0) + 1
    assert set(edges.values()) == {2}  # every polygon edge borders exactly two faces
    assert len(corners) - len(edges) + len(faces) == 2  # Euler: V - E + F = 2


# --- faces that the angle tolerance could bend round a curved surface -------------------------


def assert_faces_within_tolerance_of_their_first_triangle(mesh, labels, tolerance):
    """Every face's triangles within the tolerance of its first; every face connected."""
    normals = np.asarray(mesh.face_normals)
    for label in np.unique(labels):
        members = np.flatnonzero(labels == label)
        assert (normals[members] @ normals[members[0]] > np.cos(tolerance) - 1e-12).all()
        inside = np.isin(mesh.face_adjacency, members).all(axis=1)
        pieces = trimesh.graph.connected_components(
            mesh.face_adjacency[inside], nodes=members, min_len=1
        )
        assert len(pieces) == 1


@pytest.mark.parametrize("sections, tolerance_degrees", [(32, 6), (32, 12), (64, 6), (16, 30)])
def test_a_tessellated_cylinder_wall_is_not_one_face(sections, tolerance_degrees):
    # Neighbouring wall facets are 360 / sections degrees apart (11.25 for 32): joined
    # transitively they would make the whole wall one "planar" face with a hole and a noise
    # normal. The wall now splits into faces spanning at most the tolerance from their first
    # triangle, the caps stay whole; below the step nothing joins (2 caps + one face a facet).
    mesh = trimesh.creation.cylinder(radius=0.04, height=0.08, sections=sections)
    tolerance = np.radians(tolerance_degrees)
    labels = group_faces(mesh, tolerance)
    assert_faces_within_tolerance_of_their_first_triangle(mesh, labels, tolerance)
    step = 360 / sections
    count = len(np.unique(labels))
    if tolerance_degrees < step:
        assert count == sections + 2
    else:
        assert 2 + sections / (1 + tolerance_degrees // step) <= count < sections + 2


def test_a_closed_surface_merged_at_a_large_tolerance_loads():
    # An icosphere at 20 degrees once merged into a face with no boundary (KeyError).
    mesh = trimesh.creation.icosphere(subdivisions=2, radius=0.03)
    with pytest.warns(FcgraspWarning, match=r"face\(s\) bend off their planes by up to"):
        polyhedron = polyhedron_from_arrays(
            mesh.vertices, mesh.faces, "ico", angle_tolerance=np.radians(20)
        )
    assert 8 < len(polyhedron.faces) < len(mesh.faces)
    assert sum(face.area for face in polyhedron.faces) == pytest.approx(mesh.area, rel=1e-9)


def test_bent_faces_are_reported_with_their_depth():
    # Facets 11.25 deg apart, each w = 2 r sin(5.625 deg) = 15.7 mm wide (r = 8 cm, 32
    # sections), merged at 12 deg: a face of two facets has its fold and outer edges
    # (w / 2) sin(5.625 deg) = 0.77 mm off its mean plane, one of three more. Both exceed the
    # report level, 2e-3 of the size (0.32 mm); exact faces (the shipped box) report nothing.
    mesh = trimesh.creation.cylinder(radius=0.08, height=0.04, sections=32)
    with pytest.warns(FcgraspWarning, match="bend off their planes") as caught:
        polyhedron_from_arrays(mesh.vertices, mesh.faces, "cyl", angle_tolerance=np.radians(12))
    depth = float(re.search(r"by up to ([0-9.]+) mm", str(caught[0].message)).group(1))
    assert depth > 0.77
    # A face of three facets has its outer ones 11.25 deg off its mean normal: its spread,
    # by which the friction cone is reduced (its contacts go onto the true facets).
    spread = float(re.search(r"normals by up to ([0-9.]+) deg", str(caught[0].message)).group(1))
    assert spread == pytest.approx(11.25, abs=0.1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_polyhedron(OBJECTS / "box.obj")


@settings(max_examples=30, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    count=st.integers(6, 60),
    tolerance_degrees=st.floats(0, 60),
)
def test_random_hulls_at_any_tolerance_give_bounded_connected_faces(seed, count, tolerance_degrees):
    rng = np.random.default_rng(seed)
    hull = trimesh.convex.convex_hull(rng.normal(size=(count, 3)))
    tolerance = np.radians(tolerance_degrees)
    labels = group_faces(hull, tolerance)
    assert_faces_within_tolerance_of_their_first_triangle(hull, labels, tolerance)
    _, first = np.unique(labels, return_index=True)
    assert np.all(np.diff(first) > 0)


def test_a_triangle_too_small_for_a_normal_is_a_face_of_no_area():
    # A join of touching pieces can leave triangles whose edges are a few 1e-7 m (random_urdfs
    # 829: two of 0.3-0.6 µm): trimesh gives them no normal (cross product below 1e-12), and
    # their face's normal was NaN, which broke `fcgrasp plan --json`. Here the top of a unit
    # cube is fanned round two interior points 1e-7 m from a corner, so that the triangle of
    # that corner and the two points has a cross product of 3e-14.
    a, b, c, d = (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)
    p1, p2 = (2e-7, 1e-7, 1), (1e-7, 2e-7, 1)
    bottom = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
    vertices = np.array([a, b, c, d, p1, p2, *bottom], dtype=float)
    top = [(0, 1, 4), (0, 4, 5), (0, 5, 3), (2, 3, 5), (2, 5, 4), (2, 4, 1)]
    sides = [(6, 8, 7), (6, 9, 8), (6, 7, 1), (6, 1, 0), (7, 8, 2), (7, 2, 1)]
    sides += [(8, 9, 3), (8, 3, 2), (9, 6, 0), (9, 0, 3)]
    mesh = trimesh.Trimesh(vertices, top + sides, process=False)
    assert mesh.is_watertight and mesh.volume == pytest.approx(1.0)
    assert np.linalg.norm(mesh.face_normals[1]) == 0.0  # trimesh gives the tiny one none
    faces = build_faces(mesh, group_faces(mesh, DEFAULT_ANGLE_TOLERANCE))
    tiny = [face for face in faces if face.area == 0.0]
    assert len(tiny) == 1 and len(faces) == 7
    np.testing.assert_allclose(tiny[0].normal, [0.0, 0.0, -1.0], atol=1e-9)  # inward
    assert all(np.isfinite(face.normal).all() for face in faces)
    assert np.isclose(sum(face.area for face in faces), 6.0)
