"""The whole planner: verified grasps on the shipped objects, §4 geometry, and random solids."""

from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
import trimesh
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from shapely.geometry import Point, Polygon

from fcgrasp import shapes
from fcgrasp.closure import check_force_closure
from fcgrasp.errors import FcgraspError, InputError
from fcgrasp.frames import face_polygon
from fcgrasp.loading import load_polyhedron, polyhedron_from_arrays
from fcgrasp.planner import plan

OBJECTS = Path(__file__).resolve().parents[2] / "scenarios" / "objects"
SHIPPED = sorted(p.name for p in OBJECTS.iterdir() if p.suffix in {".stl", ".obj", ".ply", ".off"})
SECURITY = 0.005


@pytest.fixture(scope="module", params=SHIPPED)
def shipped_plan(request):
    polyhedron = load_polyhedron(OBJECTS / request.param)
    return plan(polyhedron, 0.5, top_k=3, security_distance=SECURITY)


def test_every_shipped_object_gets_a_verified_grasp(shipped_plan):
    assert shipped_plan.reason is None
    assert shipped_plan.grasps
    polyhedron = shipped_plan.polyhedron
    for grasp in shipped_plan.grasps:
        # Re-check independently of the planner's own verdict.
        again = check_force_closure(
            grasp.points, grasp.normals, 0.5, polyhedron.center_of_mass, polyhedron.torque_scale
        )
        assert again.force_closure and again.epsilon > 0
        assert grasp.closure.epsilon == pytest.approx(again.epsilon)


def test_grasps_use_different_sets_best_quality_first(shipped_plan):
    ids = [g.face_set.ids for g in shipped_plan.grasps]
    assert len(set(ids)) == len(ids)
    totals = [g.quality.total for g in shipped_plan.grasps]
    assert totals == sorted(totals, reverse=True)


def test_grasp_points_and_normals_are_read_only(shipped_plan):
    grasp = shipped_plan.grasps[0]
    np.testing.assert_array_equal(grasp.points, grasp.construction.points)
    np.testing.assert_array_equal(grasp.normals, [face.normal for face in grasp.face_set.faces])
    for array in (grasp.points, grasp.normals):
        with pytest.raises(ValueError, match="read-only"):
            array[0, 0] = 1.0
    # A copy: changing the construction's array does not move the verified contacts.
    before, original = grasp.points.copy(), grasp.construction.points[0, 0]
    try:
        grasp.construction.points[0, 0] = original + 1.0
        np.testing.assert_array_equal(grasp.points, before)
    finally:  # the plan is the module's fixture
        grasp.construction.points[0, 0] = original


def test_contacts_lie_on_their_faces_inside_the_security_margin(shipped_plan):
    for grasp in shipped_plan.grasps:
        for face, point in zip(grasp.face_set.faces, grasp.points, strict=True):
            assert abs(face.normal @ point - face.offset) < 1e-9
            inner = face_polygon(face).buffer(-SECURITY + 1e-7)
            assert inner.covers(Point(face.to_2d(point[None])[0]))


def test_force_lines_meet_in_the_meeting_point(shipped_plan):
    # §4.1: the lines from each P_i along n_i^p pass through P_I (in Π_p).
    for grasp in shipped_plan.grasps:
        if grasp.face_set.kind == "double-opposite-parallel":
            continue
        plane, meeting = grasp.plane, grasp.construction.meeting_point
        for point, direction in zip(grasp.construction.points_2d, plane.normals, strict=True):
            offset = meeting - point
            cross = offset[0] * direction[1] - offset[1] * direction[0]
            assert abs(cross) < 1e-9 * np.linalg.norm(direction)
            assert offset @ direction >= -1e-12  # P_I is on the inner side of P_i


@pytest.mark.parametrize(
    "mu, cone_edges, message",
    [
        # mu = 1e100 planned "no set of faces allows a force-closure grasp" on a cube.
        (1e100, 8, r"mu must be a positive number up to 1000, got 1e\+100"),
        # The tetrahedron has no set at mu = 0.1, so the closure test never saw cone_edges.
        (0.1, 2, r"cone edges must be an integer >= 3 and <= 64, got 2"),
        (0.5, 256, r"cone edges must be an integer >= 3 and <= 64, got 256"),
    ],
)
def test_bad_parameters_raise_input_error(mu, cone_edges, message):
    polyhedron = load_polyhedron(OBJECTS / "tetrahedron.stl")
    with pytest.raises(InputError, match=message):
        plan(polyhedron, mu, cone_edges=cone_edges)


BOX = shapes.box(0.1, 0.06, 0.04)
CONTACTS = ([[0, 0, 0.02], [0.01, 0, 0.03], [0, 0.01, 0.01]], np.eye(3))


@pytest.mark.parametrize(
    "call, message",
    [
        # A user's script found TypeError, ValueError and AttributeError escaping for these.
        (lambda cube: plan(cube, "0.5"), "mu must be a number, got '0.5'"),
        (lambda cube: plan(cube, True), "mu must be a number, got True"),
        (lambda cube: plan(cube, 0.5, security_distance=None), "security distance must be a"),
        (lambda cube: plan(cube, 0.5, security_distance=True), "security distance must be a"),
        (lambda cube: plan(cube, 0.5, top_k=True), "top_k must be a positive integer"),
        (lambda cube: plan(BOX, 0.5), "plan takes a Polyhedron"),
        (lambda cube: check_force_closure(*CONTACTS, "0.5", [0, 0, 0], 0.1), "mu must be a"),
        (lambda cube: check_force_closure(*CONTACTS, 0.5, [0, 0, 0], "0.1"), "torque scale"),
        (
            lambda cube: check_force_closure([[0, 0], [1, 2, 3]], np.eye(3), 0.5, [0, 0, 0], 0.1),
            "contact points must be numbers",
        ),
        (lambda cube: polyhedron_from_arrays(BOX.vertices, BOX.faces, scale="2"), "scale must"),
        (
            lambda cube: polyhedron_from_arrays(BOX.vertices, BOX.faces, angle_tolerance=None),
            "angle tolerance must be a number",
        ),
        (
            lambda cube: polyhedron_from_arrays(BOX.vertices[:, :2], BOX.faces),
            r"vertices must be rows of three numbers, got shape \(8, 2\)",
        ),
        (
            lambda cube: polyhedron_from_arrays(BOX.vertices, BOX.faces + 0.5),
            "triangle vertex indices must be whole numbers",
        ),
        (lambda cube: load_polyhedron(None), "the mesh path must be a string or a Path"),
        (lambda cube: cube.with_support_faces(None), "support face ids must be a sequence"),
    ],
)
def test_bad_argument_types_raise_the_projects_errors(call, message):
    cube = load_polyhedron(OBJECTS / "cube.stl")
    with pytest.raises(FcgraspError, match=message):
        call(cube)


def test_numpy_and_fraction_arguments_are_numbers():
    cube = load_polyhedron(OBJECTS / "cube.stl")
    result = plan(cube, Fraction(1, 2), top_k=np.int64(2))
    assert result.mu == 0.5 and type(result.mu) is float and len(result.grasps) == 2


def test_double_set_fingers_straddle_the_thumb_line():
    # §4.2: in Π_p, P1 and P2 lie on opposite sides of the line through P3 orthogonal to a_3.
    outline = np.array([[0, 0], [0.08, 0], [0.08, 0.03], [0.03, 0.03], [0.03, 0.08], [0, 0.08]])
    polyhedron = polyhedron_from_arrays(*_arrays(shapes.prism(outline, 0.04)))
    result = plan(polyhedron, 0.5, top_k=3)
    doubles = [g for g in result.grasps if g.face_set.kind == "double-opposite-parallel"]
    assert doubles
    for grasp in doubles:
        p1, p2, p3 = grasp.construction.points_2d
        assert (p1[0] - p3[0]) * (p2[0] - p3[0]) < 0


def test_a_double_set_whose_fingers_cannot_straddle_the_thumb_fails_section_4():
    # A convex heptagonal prism (found by a reviewer): in one double set both finger
    # segments lie left of a_3 (x < -9.6 mm against a_3 = [-8.6, 5.5] mm in Π_p), so no P3 on
    # a_3 has P1 and P2 on opposite sides; the contacts were built anyway and returned when
    # friction alone closed. The set now fails §4 with that reason and the planner goes on.
    outline = np.array([
        [0.04781, -0.03603], [0.04401, 0.00146], [0.00606, 0.03862], [-0.01189, 0.03646],
        [0.00605, -0.03716], [0.01264, -0.04147], [0.01953, -0.04069],
    ])  # fmt: skip
    polyhedron = polyhedron_from_arrays(*_arrays(shapes.prism(outline, 0.05171)))
    result = plan(polyhedron, 0.5, top_k=20, security_distance=0.002)
    (ids,) = [ids for ids, why in result.failures if why.startswith("4.2: no point of a_3")]
    (ranked,) = [r for r in result.ranking if r.face_set.ids == ids]
    assert ranked.face_set.kind == "double-opposite-parallel"
    a1, a2, a3 = (segment[:, 0] for segment in ranked.plane.segments)
    assert max(a1.max(), a2.max()) < a3.min()  # both finger segments left of a_3
    assert ids not in [grasp.face_set.ids for grasp in result.grasps] and result.grasps


def test_plan_is_deterministic():
    polyhedron = load_polyhedron(OBJECTS / "wedge.off")
    first, second = plan(polyhedron, 0.5, top_k=2), plan(polyhedron, 0.5, top_k=2)
    assert [g.face_set.ids for g in first.grasps] == [g.face_set.ids for g in second.grasps]
    for a, b in zip(first.grasps, second.grasps, strict=True):
        assert np.array_equal(a.points, b.points)


def test_float32_noise_does_not_reorder_sets_of_equal_quality():
    # The shipped box turned 37 deg about z and stored as float32 (an STL): its mirrored
    # sets (2, 1, 0) and (2, 3, 0) have Q 2.6e-7 apart, and ranking by Q to 1e-9 put the
    # mirror first; within TIE they are tied and go by their ids, as on the original box.
    box = trimesh.load(OBJECTS / "box.obj", force="mesh", process=False)
    turned = box.copy()
    turned.apply_transform(
        trimesh.transformations.translation_matrix([0.3, -0.2, 0])
        @ trimesh.transformations.rotation_matrix(np.radians(37.0), [0, 0, 1])
    )

    def ranking(mesh):
        solid = polyhedron_from_arrays(mesh.vertices.astype(np.float32), mesh.faces, "box.stl")
        return [g.face_set.ids for g in plan(solid, mu=0.5, top_k=6).grasps]

    assert ranking(turned) == ranking(box)


def test_tetrahedron_grasp_uses_the_tip_plane():
    # Its side normals lean 28.1 deg from a grasp plane orthogonal to A3, more than
    # atan(0.5): the planner takes Π_p parallel to the tip plane (z = -1/3) instead.
    result = plan(polyhedron_from_arrays(*_arrays(shapes.regular_tetrahedron(0.08))), 0.5)
    (grasp,) = result.grasps
    assert grasp.plane.orientation == "parallel to the tip plane"
    heights = grasp.points[:, 2]
    assert np.ptp(heights) < 1e-9  # the tip plane is horizontal


def test_no_grasp_plane_is_the_reason_given():
    # Above mu = tan(acos(1/3)) = 2.83 every pair of a regular tetrahedron's sides is
    # opposite-parallel (§3.1): its one set is a double set whose Π_p misses a finger face.
    result = plan(polyhedron_from_arrays(*_arrays(shapes.regular_tetrahedron(0.08))), 4.0)
    assert not result.grasps and not result.failures
    assert [r.face_set.kind for r in result.ranking] == ["double-opposite-parallel"]
    assert result.reason.startswith("no accepted set has a grasp plane with mu = 4: 3.3: a_")
    assert result.reason.endswith(result.ranking[0].reason)


def test_faces_too_narrow_for_the_security_distance_are_the_reason_given():
    # An octagonal prism of circumradius 1 cm: its sides are 2 sin(22.5 deg) cm = 7.65 mm wide,
    # under twice the 5 mm security distance, and every set holds two sides (one cap is the
    # support face). With 2 mm there is room: a verified grasp.
    angles = np.radians(22.5 + 45 * np.arange(8))
    outline = 0.01 * np.column_stack([np.cos(angles), np.sin(angles)])
    polyhedron = polyhedron_from_arrays(*_arrays(shapes.prism(outline, 0.06)))
    result = plan(polyhedron, 0.5)
    # Dropped before §3.1 (fcgrasp.contactable), not found out at §4.
    assert not result.grasps and not result.face_sets
    assert sorted(result.polyhedron.uncontactable) == [0, 1, 2, 3, 4, 5, 6, 7]
    assert result.reason == (
        "no set of faces allows a force-closure grasp with mu = 0.5; 8 of 9 faces are not "
        "contactable (face 0 has no point 5 mm (the security distance) inside its border); "
        "a smaller --security-distance (now 5 mm) may help"
    )
    assert plan(polyhedron, 0.5, security_distance=0.002).grasps


def _arrays(mesh):
    return mesh.vertices, mesh.faces


def random_outline(rng, concave: bool) -> np.ndarray:
    """A star-shaped polygon: convex from sorted angles on a circle, concave with dents."""
    count = int(rng.integers(4, 9))
    angles = np.sort(rng.uniform(0, 2 * np.pi, count))
    radii = np.full(count, 0.04)
    if concave:
        radii = rng.uniform(0.015, 0.045, count)
    outline = np.column_stack([radii * np.cos(angles), radii * np.sin(angles)])
    polygon = Polygon(outline)
    if not concave:
        outline = np.asarray(polygon.convex_hull.exterior.coords)[:-1]
    return outline


@settings(
    max_examples=25,
    deadline=None,
    derandomize=True,
    phases=[Phase.explicit, Phase.generate],
    suppress_health_check=[HealthCheck.too_slow],
)
@given(
    st.integers(0, 100_000),
    st.sampled_from(["hull", "prism", "concave prism"]),
    st.floats(0.2, 0.9),
)
def test_random_solids_get_a_verified_grasp_or_a_reason(seed, kind, mu):
    rng = np.random.default_rng(seed)
    if kind == "hull":
        points = rng.normal(size=(int(rng.integers(5, 12)), 3))
        mesh = trimesh.convex.convex_hull(0.04 * points / np.linalg.norm(points, axis=1)[:, None])
        mesh.vertices -= [0, 0, mesh.vertices[:, 2].min()]
    else:
        outline = random_outline(rng, concave=kind == "concave prism")
        if Polygon(outline).area < 1e-4 or not Polygon(outline).is_valid:
            return
        mesh = shapes.prism(outline, float(rng.uniform(0.02, 0.08)))
    polyhedron = polyhedron_from_arrays(mesh.vertices, mesh.faces)
    result = plan(polyhedron, mu, top_k=2)
    if result.grasps:
        assert result.reason is None
        for grasp in result.grasps:
            verdict = check_force_closure(
                grasp.points, grasp.normals, mu, polyhedron.center_of_mass, polyhedron.torque_scale
            )
            assert verdict.force_closure
            if grasp.face_set.kind == "double-opposite-parallel":  # §4.2: straddling L_p3
                p1, p2, p3 = grasp.construction.points_2d
                assert (p1[0] - p3[0]) * (p2[0] - p3[0]) < 0
    else:
        assert result.reason and "mu" in result.reason
