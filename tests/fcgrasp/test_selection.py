"""§3.1 and §3.2 on solids whose answers are worked out by hand, invariance, and a property test."""

from pathlib import Path

import numpy as np
import pytest
import trimesh
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from lp_margin import closure_margin
from scipy.optimize import minimize

from executor.cli import main
from fcgrasp import orientation, planar, selection, shapes
from fcgrasp.closure import check_force_closure, contact_wrenches
from fcgrasp.contacts import construct_contacts
from fcgrasp.errors import FcgraspWarning
from fcgrasp.grasp_plane import GraspPlaneError, build_grasp_plane
from fcgrasp.loading import polyhedron_from_arrays
from fcgrasp.nesting import fingers_nested
from fcgrasp.selection import object_size, select_face_sets
from fcgrasp.tolerances import Tolerances

CUBE = Path(__file__).resolve().parents[2] / "scenarios" / "objects" / "cube.stl"


def solid(mesh: trimesh.Trimesh, name: str = "test"):
    return polyhedron_from_arrays(mesh.vertices, mesh.faces, name)


def table(sets):
    """{(finger 1, finger 2, thumb): (type, stage)}."""
    return {s.ids: (s.kind, s.stage) for s in sets}


def float32_box(turn_deg: float, shift) -> object:
    """The shipped box turned about z and moved, its vertices rounded to float32 (an STL)."""
    box = trimesh.load(CUBE.parent / "box.obj", force="mesh", process=False)
    turn = trimesh.transformations.rotation_matrix(np.radians(turn_deg), [0, 0, 1])
    box.apply_transform(trimesh.transformations.translation_matrix([*shift, 0]) @ turn)
    return polyhedron_from_arrays(box.vertices.astype(np.float32), box.faces, "box.stl")


def test_float32_noise_does_not_pick_the_thumb():
    # The box's sets {+x, -x, +y}: two pairs at 90 deg tie for the closest, their thumbs'
    # faces are equal: the lower id is the thumb. Turned 37 deg and stored as float32 the
    # dots were 2e-7 apart and the areas 8e-8: the thumb went to the other face.
    original = float32_box(0.0, (0.0, 0.0))
    turned = float32_box(37.0, (0.3, -0.2))
    ids = [s.ids for s in select_face_sets(original, 0.5)]
    assert [s.ids for s in select_face_sets(turned, 0.5)] == ids
    assert [thumb for *_, thumb in ids] == [0, 0, 0, 1, 1, 1]


def test_float32_noise_does_not_nest_an_edge_on_face():
    # Set (2, 1, 0): finger 2's face (+x) is seen edge-on from the thumb's, a segment on the
    # border of finger 1's projection: not inside. In float32, turned, it was a sliver
    # 1.2e-8 m wide inside that border, and the set was rejected "A^s_2 inside A^s_1".
    original = float32_box(0.0, (0.0, 0.0))
    turned = float32_box(37.0, (0.3, -0.2))
    stages = table(select_face_sets(original, 0.5))
    assert {stage for _, stage in stages.values()} == {"accepted"}
    assert table(select_face_sets(turned, 0.5)) == stages


def test_cube_has_the_six_simple_opposite_parallel_sets():
    # Faces: 0 (+y inward, at y = -a), 1 (-x), 2 (-y), 3 (+x), 4 bottom (support), 5 top (-z).
    # mu = 0.3 (alpha = 16.7 deg). Opposite pairs: (0, 2) and (1, 3). Triples with no opposite
    # pair have three orthogonal normals: sin phi = 1/sqrt(3) (phi = 35.3 deg) > sin alpha.
    # Each triple {0, 2, x} or {1, 3, x} has exactly one pair: simple opposite-parallel.
    # Thumb: the closest pairs (dot 0) tie, equal areas -> the lower id; finger 1 is the
    # thumb's opposite partner.
    cube = solid(shapes.box(0.05, 0.05, 0.05))
    assert cube.support_faces == (4,)
    sets = table(select_face_sets(cube, 0.3))
    simple = ("simple-opposite-parallel", "accepted")
    assert sets == {
        (2, 1, 0): simple,
        (2, 3, 0): simple,
        (2, 5, 0): simple,
        (3, 0, 1): simple,
        (3, 2, 1): simple,
        (3, 5, 1): simple,
    }


@pytest.mark.parametrize("mu, with_top", [(0.4, False), (0.6, True)])
def test_triangular_prism_side_faces_and_top(mu, with_top):
    # Side faces 0, 1, 2 have horizontal normals 120 degrees apart: phi = 0 and they span the
    # plane: non-parallel. Two sides and the top (normal -z): the tip plane is 2x - z = 1 in
    # the vertical plane of symmetry, so sin phi = 1/sqrt(5), phi = 26.57 deg = atan(0.5):
    # rejected with mu = 0.4, passed with mu = 0.6. Thumb of {a, b, top}: the pairs (a, top)
    # and (b, top) tie (dot 0), equal areas -> thumb = the lower side id; finger 1 = the other
    # side (more opposed to the thumb), finger 2 = the top.
    prism = solid(shapes.prism(shapes.regular_polygon(3, 0.04), 0.06))
    sets = select_face_sets(prism, mu)
    expected = {(1, 2, 0)}
    if with_top:
        expected |= {(1, 4, 0), (2, 4, 0), (2, 4, 1)}
    assert {s.ids for s in sets} == expected
    assert all(s.kind == "non-parallel" for s in sets)
    sides = next(s for s in sets if s.ids == (1, 2, 0))
    assert sides.stage == "accepted"
    assert sides.phi == pytest.approx(0.0, abs=1e-9)
    for s in sets:
        if 4 in s.ids:
            assert np.sin(s.phi) == pytest.approx(1 / np.sqrt(5), abs=1e-9)


def test_wedge_sets():
    # Wedge 8 x 6 x 4 cm: faces 0 bottom (support), 1 slope (inward (-1, 0, -2)/sqrt 5),
    # 2 back (+x), 3 and 4 the triangular sides (+y, -y). mu = 0.5. The only opposite pair is
    # (3, 4): {3, 4, 1} and {3, 4, 2} are simple; the thumb ties (dot 0) go to the lower id 3.
    # {1, 2, 3}: no opposite pair, tip plane far from the origin (sin phi = 0.58 > 0.447).
    wedge = solid(shapes.wedge(0.08, 0.06, 0.04))
    sets = table(select_face_sets(wedge, 0.5))
    assert sets == {
        (4, 1, 3): ("simple-opposite-parallel", "accepted"),
        (4, 2, 3): ("simple-opposite-parallel", "accepted"),
    }


def test_regular_tetrahedron_side_faces_pass_at_mu_036():
    # Inward normals of the side faces point 19.47 deg below the horizontal: their tips span
    # the plane z = -1/3, sin phi = 1/3, phi = 19.47 deg < atan(0.36) = 19.80 deg.
    tetrahedron = solid(shapes.regular_tetrahedron(0.08))
    sets = select_face_sets(tetrahedron, 0.36)
    assert len(sets) == 1
    (only,) = sets
    assert set(only.ids) == {1, 2, 3}
    assert only.kind == "non-parallel"
    assert np.degrees(only.phi) == pytest.approx(19.4712, abs=1e-3)
    assert select_face_sets(tetrahedron, 0.30) == []


def test_cli_plan_exits_1_without_a_set(tmp_path, capsys):
    path = tmp_path / "tetrahedron.stl"
    shapes.regular_tetrahedron(0.08).export(path)
    assert main(["plan", str(path), "--mu", "0.30"]) == 1
    assert "no set of faces allows a force-closure grasp with mu = 0.3" in capsys.readouterr().out


def test_a_long_plan_is_announced_before_it_starts(monkeypatch, capsys):
    # The cube at mu = 0.3 has 6 sets of 5 contactable faces (above); with the threshold at 5
    # the CLI prints the warning (one line) and still plans; at the default it stays silent.
    cube = shapes.box(0.05, 0.05, 0.05)
    assert main(["plan", str(CUBE), "--mu", "0.3"]) == 0
    assert capsys.readouterr().err == ""
    monkeypatch.setattr(selection, "LONG_PLAN_SETS", 5)
    with pytest.warns(FcgraspWarning, match="6 face sets of 5 contactable faces"):
        select_face_sets(solid(cube), 0.3)
    assert main(["plan", str(CUBE), "--mu", "0.3"]) == 0
    err = capsys.readouterr().err
    assert err.startswith("fcgrasp: warning: 6 face sets of 5 contactable faces pass")
    assert err.count("\n") == 1 and "simplify the mesh" in err


@pytest.mark.parametrize(
    "limit, value, message",
    [
        ("MAX_PLAN_SETS", 5, "more than 5 face sets of 5 contactable faces pass the orientation"),
        ("MAX_CONTACTABLE_FACES", 4, "5 contactable faces, more than the 4 whose triples"),
    ],
)
def test_a_mesh_too_fine_for_the_method_is_refused(monkeypatch, capsys, limit, value, message):
    # The cube at mu = 0.3: 5 contactable faces, 6 sets. Past either limit: exit 2, one line.
    monkeypatch.setattr(selection, limit, value)
    assert main(["plan", str(CUBE), "--mu", "0.3"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"fcgrasp: error: {message}") and err.count("\n") == 1
    assert "simplify the mesh" in err


def test_the_set_limit_stops_the_orientation_pass_early():
    # With chunks of one triple's row the pass raises on the chunk that crosses the limit.
    faces = solid(shapes.box(0.05, 0.05, 0.05)).faces
    everything = orientation.select_by_orientation(faces, 0.3)
    assert len(everything) == 12  # support face included: 6 + 6 sets with the bottom
    orientation.select_by_orientation(faces, 0.3, chunk=1, max_sets=12)
    with pytest.raises(orientation.TooManySets, match="more than 11 face sets of 6"):
        orientation.select_by_orientation(faces, 0.3, chunk=1, max_sets=11)


def test_nested_finger_projections_are_excluded():
    # L extrusion: thumb on face 1 (x = 0.08, y in [0, 0.03]); seen along x, finger face 2
    # (the step y = 0.03, x in [0.03, 0.08]) projects on the segment y = 0.03 inside finger
    # face 5 (x = 0, y in [0, 0.08]): A^s_2 inside A^s_1. Face 3 (x = 0.03, y in [0.03, 0.08])
    # and face 1 (y in [0, 0.03]) project side by side: not nested.
    outline = np.array([[0, 0], [0.08, 0], [0.08, 0.03], [0.03, 0.03], [0.03, 0.08], [0, 0.08]])
    l_shape = solid(shapes.prism(outline, 0.04))
    tol = Tolerances.for_size(0.08)
    faces = l_shape.faces
    assert fingers_nested((faces[5], faces[2], faces[1]), tol) == "3.1: A^s_2 inside A^s_1"
    assert fingers_nested((faces[2], faces[5], faces[1]), tol) == "3.1: A^s_1 inside A^s_2"
    assert fingers_nested((faces[1], faces[3], faces[5]), tol) is None
    sets = table(select_face_sets(l_shape, 0.5))
    assert sets[(1, 3, 5)] == ("double-opposite-parallel", "accepted")
    assert sets[(2, 4, 0)] == ("double-opposite-parallel", "accepted")


def irregular_prism():
    outline = np.array([[0.0, 0.0], [0.07, -0.005], [0.085, 0.03], [0.05, 0.06], [0.005, 0.045]])
    return shapes.prism(outline, 0.045)


def canonical(polyhedron, sets):
    """Sets keyed by the rounded centroids of their faces, with type and stage."""

    def key(face_id):
        return tuple(np.round(polyhedron.faces[face_id].centroid, 6))

    return {tuple(key(i) for i in s.ids): (s.kind, s.stage) for s in sets}


def test_same_sets_after_rigid_motion_about_the_vertical():
    mesh = irregular_prism()
    base = solid(mesh)
    rotation = trimesh.transformations.rotation_matrix(0.7, [0, 0, 1])
    rotation[:3, 3] = [0.3, -0.2, 0.1]
    moved_mesh = mesh.copy()
    moved_mesh.apply_transform(rotation)
    moved = solid(moved_mesh)
    before = canonical(base, select_face_sets(base, 0.4))

    def back(face_id):
        centroid = moved.faces[face_id].centroid
        return tuple(np.round((np.linalg.inv(rotation) @ [*centroid, 1])[:3], 6))

    after = {tuple(back(i) for i in s.ids): (s.kind, s.stage) for s in select_face_sets(moved, 0.4)}
    assert before and after == before


def test_same_sets_after_a_general_rotation_with_the_support_face_kept():
    mesh = irregular_prism()
    base = solid(mesh)
    transform = trimesh.transformations.euler_matrix(0.4, -0.9, 1.3)
    moved_mesh = mesh.copy()
    moved_mesh.apply_transform(transform)
    moved = solid(moved_mesh)
    bottom = next(
        f.id for f in moved.faces if np.allclose(transform[:3, :3].T @ f.normal, [0, 0, 1])
    )
    moved = moved.with_support_faces([bottom])

    def back(face_id):
        return tuple(np.round(transform[:3, :3].T @ moved.faces[face_id].centroid, 6))

    before = canonical(base, select_face_sets(base, 0.4))
    after = {tuple(back(i) for i in s.ids): (s.kind, s.stage) for s in select_face_sets(moved, 0.4)}
    assert before and after == before


def test_same_sets_after_renumbering_the_faces():
    mesh = irregular_prism()
    base = solid(mesh)
    order = np.random.default_rng(3).permutation(len(mesh.faces))
    shuffled = solid(trimesh.Trimesh(mesh.vertices, mesh.faces[order], process=False))
    assert [f.id for f in shuffled.faces] == list(range(len(base.faces)))
    assert canonical(shuffled, select_face_sets(shuffled, 0.4)) == canonical(
        base, select_face_sets(base, 0.4)
    )


def random_convex_solid(seed: int, count: int):
    points = np.random.default_rng(seed).normal(size=(count, 3))
    points = 0.03 * points / np.linalg.norm(points, axis=1, keepdims=True)
    hull = trimesh.convex.convex_hull(points)
    hull.vertices -= [0, 0, hull.vertices[:, 2].min()]
    return solid(hull, f"hull-{seed}")


def sample_face_points(face, count, rng):
    """Uniform points on a face's triangles."""
    areas = 0.5 * np.linalg.norm(
        np.cross(
            face.triangles[:, 1] - face.triangles[:, 0], face.triangles[:, 2] - face.triangles[:, 0]
        ),
        axis=1,
    )
    chosen = face.triangles[rng.choice(len(areas), size=count, p=areas / areas.sum())]
    r1, r2 = rng.random((2, count))
    flip = r1 + r2 > 1
    r1[flip], r2[flip] = 1 - r1[flip], 1 - r2[flip]
    return (
        chosen[:, 0]
        + r1[:, None] * (chosen[:, 1] - chosen[:, 0])
        + r2[:, None] * (chosen[:, 2] - chosen[:, 0])
    )


def admits_closure(polyhedron, face_set, mu, rng, samples=100, starts=4) -> bool:
    """Search contact triples on the set's faces for one that passes the closure test.

    First the planner's own §4 contacts (points on the faces like any other), then uniform
    samples; then, as uniform sampling needs many triples when the closure
    region is small, a Nelder-Mead ascent of the LP margin over barycentric coordinates.
    """
    faces, normals = face_set.faces, np.array([f.normal for f in face_set.faces])
    com, rho = polyhedron.center_of_mass, polyhedron.torque_scale

    def closes(points):
        return check_force_closure(points, normals, mu, com, rho, cone_edges=16).force_closure

    # The cheapest witness: the contacts of §4 for this set, when they can be built.
    tol = Tolerances.for_size(object_size(polyhedron))
    try:
        plane = build_grasp_plane(face_set, polyhedron, mu, 0.0, tol)
        if closes(construct_contacts(plane, face_set.kind, tol).points):
            return True
    except GraspPlaneError:
        pass
    drawn = [sample_face_points(face, samples, rng) for face in faces]
    if any(closes(np.array([d[k] for d in drawn])) for k in range(samples)):
        return True

    def points_of(x):
        points = []
        for face, (a, b, c) in zip(faces, x.reshape(3, 3), strict=True):
            triangle = face.triangles[int(abs(c) * len(face.triangles)) % len(face.triangles)]
            u, v = 1 / (1 + np.exp(-np.clip([a, b], -50, 50)))
            u, v = (1 - u, 1 - v) if u + v > 1 else (u, v)
            points.append(
                triangle[0] + u * (triangle[1] - triangle[0]) + v * (triangle[2] - triangle[0])
            )
        return np.array(points)

    def objective(x):
        return -closure_margin(contact_wrenches(points_of(x), normals, mu, com, rho, 16))

    for _ in range(starts):
        result = minimize(
            objective,
            rng.normal(size=9),
            method="Nelder-Mead",
            options={"maxiter": 300, "fatol": 1e-9},
        )
        if result.fun < 0 and closes(points_of(result.x)):
            return True
    return False


@settings(
    max_examples=4,
    deadline=None,
    derandomize=True,
    phases=[Phase.explicit, Phase.generate],
    suppress_health_check=[HealthCheck.too_slow],
)
@given(st.integers(0, 10_000), st.integers(5, 7), st.sampled_from([0.4, 0.6, 0.8]))
def test_accepted_sets_admit_force_closure_contacts(seed, count, mu):
    # The search is bounded (the §4 contacts, 100 uniform triples, 4 local searches), and the
    # closure region of an accepted set can be tiny: it shrinks to nothing as phi nears
    # alpha = atan mu, and the heuristic's position tests use the normals' lines, not the
    # cones'. So the property is a rate: at least 3/4 of the accepted sets with phi < alpha - 2
    # degrees show a witness. docs/planner.md lists sets that needed a far larger search (seed
    # 0, 5 points, mu 0.4: set (4, 0, 2), phi = 16.7 deg: 3,000 samples and 40 local searches).
    polyhedron = random_convex_solid(seed, count)
    rng = np.random.default_rng(seed)
    alpha = np.arctan(mu)
    eligible = [
        face_set
        for face_set in select_face_sets(polyhedron, mu)
        if face_set.accepted and face_set.phi < alpha - np.radians(2)
    ]
    witnessed = [admits_closure(polyhedron, face_set, mu, rng) for face_set in eligible]
    assert sum(witnessed) >= 0.75 * len(witnessed), [
        s.ids for s, ok in zip(eligible, witnessed, strict=True) if not ok
    ]


def test_a_face_collapsed_to_a_sliver_by_float32_does_not_break_the_nesting_test():
    # The L extrusion turned 50 deg about (1, 2, 0.5), as an STL (float32): a face seen
    # edge-on projects to an invalid sliver polygon, and shapely's difference raised a
    # TopologyException (a traceback, exit 3) from the nesting test.
    mesh = trimesh.load(CUBE.parent / "l_extrusion.obj", force="mesh", process=False)
    mesh.apply_transform(trimesh.transformations.rotation_matrix(np.radians(50), [1, 2, 0.5]))
    solid = polyhedron_from_arrays(mesh.vertices.astype(np.float32), mesh.faces, "l.stl")
    stages = table(select_face_sets(solid, 0.5))
    assert stages[(1, 3, 5)] == ("double-opposite-parallel", "accepted")


@pytest.mark.parametrize("angle", [0.0, 0.7])
def test_the_thumb_overlap_is_the_faces_overlap_on_each_sets_plane(angle):
    """A^s_13 made once per pair (A1, A3) and carried to Π_s is the overlap of the two faces'
    projections on that Π_s, for every A2 of the pair: the caps of a U-shaped prism (faces
    of several convex pieces), tilted so that the overlap is a part of each."""
    from fcgrasp.frames import FaceMap, project_pieces, thumb_plane
    from fcgrasp.position import thumb_overlap, unit

    outline = np.array([[0, 0], [3, 0], [3, 2], [2, 2], [2, 1], [1, 1], [1, 2], [0, 2]]) * 0.01
    mesh = shapes.prism(outline, 0.02)
    shear = np.eye(4)
    shear[0, 2] = 0.4  # the top cap slides along x over the bottom one
    mesh.apply_transform(trimesh.transformations.rotation_matrix(angle, [0, 0, 1]) @ shear)
    faces = solid(mesh).faces
    thumb = next(face for face in faces if face.normal[2] > 0.99)
    finger = next(face for face in faces if face.normal[2] < -0.99)
    assert len(thumb.convex_pieces) > 1
    sides = [face for face in faces if abs(face.normal[2]) < 0.9]
    for side in sides:
        n3 = thumb.normal
        frame_s = thumb_plane(n3, unit(side.normal - (side.normal @ n3) * n3))
        pieces = project_pieces((finger, side, thumb), frame_s)
        direct = planar.from_pieces(pieces[0]).intersection(planar.from_pieces(pieces[2]))
        carried = [FaceMap.of(thumb, frame_s).apply(p) for p in thumb_overlap(finger, thumb)]
        region = planar.from_pieces(carried)
        assert 0 < direct.area < planar.from_pieces(pieces[2]).area
        assert region.area == pytest.approx(direct.area, rel=1e-12)
        assert region.symmetric_difference(direct).area <= 1e-12 * direct.area


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000))
def test_a_projected_box_is_the_box_of_the_projected_pieces_bit_for_bit(seed):
    """:func:`projected_box` reads the face's own vertices; the box of its projected pieces,
    float for float, on the faces of an U-shaped prism turned at random (faces of one and of
    several convex pieces) and a plane of any normal."""
    from fcgrasp.frames import FaceMap, frame_from_x, project_pieces, projected_box

    rng = np.random.default_rng(seed)
    outline = np.array([[0, 0], [3, 0], [3, 2], [2, 2], [2, 1], [1, 1], [1, 2], [0, 2]]) * 0.01
    mesh = shapes.prism(outline, 0.02)
    mesh.apply_transform(trimesh.transformations.random_rotation_matrix(rng.random(3)))
    mesh.apply_translation(rng.normal(size=3) * 0.1)
    frame = frame_from_x(rng.normal(size=3), rng.normal(size=3))
    for face in solid(mesh).faces:
        face_map = FaceMap.of(face, frame)
        (pieces,) = project_pieces((face,), frame, (face_map,))
        xs = [x for piece in pieces for x, _ in piece]
        ys = [y for piece in pieces for _, y in piece]
        assert projected_box(face, face_map) == (min(xs), min(ys), max(xs), max(ys))


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 10_000), st.floats(-1.0, 1.0), st.floats(0.0, 1.5))
def test_f_s_keeps_whole_pieces_exactly_as_their_clips_would(seed, lo, width):
    """:func:`hull_in_band` clips only the pieces across the band's edges: the same hull,
    float for float, as clipping every piece, pieces touching an edge included."""
    from fcgrasp import convex
    from fcgrasp.position import Y_AXIS, hull_in_band

    rng = np.random.default_rng(seed)
    pieces = []
    for _ in range(6):
        points = rng.uniform(-1, 1, size=(5, 2)) * rng.uniform(0.05, 0.5) + rng.uniform(-1, 1, 2)
        pieces.append(convex.hull(map(tuple, points.tolist())))
    pieces.append(convex.square((0.0, lo + 0.1), 0.1))  # its lower edge on the band's edge
    everything = [p for piece in pieces for p in convex.clip_band(piece, Y_AXIS, lo, lo + width)]
    assert hull_in_band([pieces[:3], pieces[3:]], (lo, lo + width)) == convex.hull(everything)
