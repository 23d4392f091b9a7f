"""The independent force-closure test against hand-worked cases and a second method (an LP)."""

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from lp_margin import closure_margin
from scipy.spatial import ConvexHull, QhullError

from fcgrasp.closure import (
    FRAME_TOLERANCE,
    INTERIOR_TOLERANCE,
    check_force_closure,
    contact_frames,
    contact_wrenches,
    hull_equations,
)
from fcgrasp.errors import InputError

COM = np.zeros(3)
RHO = np.sqrt(3) * 0.025  # half-diagonal of a 5 cm cube centred at the origin


def origin_strictly_inside_by_lp(wrenches: np.ndarray) -> bool:
    """Second method: interior iff rank 6 and a vanishing combination with all weights > 0."""
    if np.linalg.matrix_rank(wrenches, tol=1e-10) < 6:
        return False
    return closure_margin(wrenches) > 1e-9


def verdicts(points, normals, mu):
    result = check_force_closure(points, normals, mu, COM, RHO)
    lp = origin_strictly_inside_by_lp(contact_wrenches(points, normals, mu, COM, RHO))
    return result, lp


def test_cube_antipodal_pair_and_thumb_is_force_closure():
    points = [[-0.025, 0.0, 0.0], [0.025, 0.0, 0.0], [0.0, -0.025, 0.0]]
    normals = [[1, 0, 0], [-1, 0, 0], [0, 1, 0]]
    result, lp = verdicts(points, normals, 0.5)
    assert result.force_closure and lp
    assert result.epsilon > 0.01


def test_triangular_prism_three_contacts_120_degrees_apart():
    angles = np.radians([90, 210, 330])
    outward = np.column_stack([np.cos(angles), np.sin(angles), np.zeros(3)])
    points = 0.02 * outward
    result, lp = verdicts(points, -outward, 0.5)
    assert result.force_closure and lp


def test_frictionless_three_contacts_never_close():
    angles = np.radians([90, 210, 330])
    outward = np.column_stack([np.cos(angles), np.sin(angles), np.zeros(3)])
    result, lp = verdicts(0.02 * outward, -outward, 0.0)
    assert not result.force_closure and not lp
    assert result.epsilon == 0.0


def test_three_contacts_on_one_face_do_not_close():
    points = [[0.0, 0.0, 0.025], [0.01, 0.0, 0.025], [0.0, 0.01, 0.025]]
    normals = [[0, 0, -1]] * 3
    result, lp = verdicts(points, normals, 0.8)
    assert not result.force_closure and not lp


def test_collinear_contacts_do_not_close():
    # Three contacts on the x axis: no torque about that axis can be resisted.
    points = [[-0.025, 0.0, 0.0], [0.025, 0.0, 0.0], [0.0, 0.0, 0.0]]
    normals = [[1, 0, 0], [-1, 0, 0], [0, 0, 1]]
    result, lp = verdicts(points, normals, 0.5)
    assert not result.force_closure and not lp


def test_epsilon_grows_with_friction():
    points = [[-0.025, 0.0, 0.0], [0.025, 0.0, 0.0], [0.0, -0.025, 0.0]]
    normals = [[1, 0, 0], [-1, 0, 0], [0, 1, 0]]
    low = check_force_closure(points, normals, 0.3, COM, RHO).epsilon
    high = check_force_closure(points, normals, 0.8, COM, RHO).epsilon
    assert 0 < low < high


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.floats(-1, 1), min_size=9, max_size=9),
    st.lists(st.floats(-1, 1), min_size=9, max_size=9),
    st.floats(0.05, 1.0),
)
def test_flag_agrees_with_linear_program(raw_points, raw_normals, mu):
    points = 0.03 * np.array(raw_points).reshape(3, 3)
    normals = np.array(raw_normals).reshape(3, 3)
    assume((np.linalg.norm(normals, axis=1) > 1e-3).all())
    result, lp = verdicts(points, normals, mu)
    # Grasps within 1e-6 of the boundary depend on each method's tolerance (hypothesis found
    # epsilon = 5e-10 with the LP saying "inside"): only clear cases must agree.
    assume(result.epsilon == 0.0 or result.epsilon > 1e-6)
    assert result.force_closure == lp


@pytest.mark.parametrize(
    "points, normals, mu, message",
    [
        ([[0, 0, 0]], [[0, 0, 0]], 0.5, "zero length"),
        ([[0, 0, np.nan]], [[0, 0, 1]], 0.5, "finite"),
        ([[0, 0, 0]], [[0, 0, 1]], -1.0, "mu"),
        ([[0, 0, 0], [1, 0, 0]], [[0, 0, 1]], 0.5, "one normal"),
    ],
)
def test_bad_input_raises_input_error(points, normals, mu, message):
    with pytest.raises(InputError, match=message):
        check_force_closure(points, normals, mu, COM, RHO)


@settings(max_examples=80, deadline=None)
@given(
    st.lists(st.floats(-1, 1), min_size=9, max_size=9),
    st.lists(st.floats(-1, 1), min_size=9, max_size=9),
    st.floats(0.05, 1.0),
    st.integers(0, 2),
)
def test_fast_hull_gives_the_merged_hulls_epsilon(raw_points, raw_normals, mu, degenerate):
    """The unmerged Qhull hull (or its fallback) has the nearest facet of Qhull's default hull."""
    points = 0.03 * np.array(raw_points).reshape(3, 3)
    normals = np.array(raw_normals).reshape(3, 3)
    assume((np.linalg.norm(normals, axis=1) > 1e-3).all())
    if degenerate == 1:  # collinear contacts
        points[2] = 0.5 * (points[0] + points[1])
    elif degenerate == 2:  # an antipodal pair
        normals[1] = -normals[0]
    wrenches = contact_wrenches(points, normals, mu, COM, RHO)
    assume(np.linalg.matrix_rank(wrenches, tol=1e-10) == 6)
    try:
        merged = ConvexHull(wrenches).equations
    except QhullError:
        assume(False)
    fast = hull_equations(wrenches)
    assert -fast[:, -1].min() == pytest.approx(-merged[:, -1].min(), abs=1e-12)
    assert (wrenches @ fast[:, :-1].T + fast[:, -1]).max() <= 1e-9


def unit(vector) -> np.ndarray:
    vector = np.asarray(vector, dtype=float)
    return vector / np.linalg.norm(vector)


def test_frames_take_t1_towards_the_next_contact_around_a_prism():
    # Contacts at 90, 210 and 330 degrees around the z axis, normals pointing at it.
    half = np.sqrt(3) / 2
    outward = np.array([[0.0, 1.0, 0.0], [-half, -0.5, 0.0], [half, -0.5, 0.0]])
    points, normals = 0.02 * outward, -outward
    frames = contact_frames(points, normals, COM)
    # Contact i's t1 is the part of p_{i+1} - p_i across n_i: for the first, p_2 - p_1 =
    # 0.02 (-half, -1.5, 0) across -y is -x; the others are that turned by 120 degrees.
    expected = np.array([[-1.0, 0.0, 0.0], [0.5, -half, 0.0], [0.5, half, 0.0]])
    np.testing.assert_allclose(frames[:, :, 0], expected, atol=1e-15)
    np.testing.assert_allclose(frames[:, :, 1], np.cross(normals, expected), atol=1e-15)
    np.testing.assert_allclose(frames[:, :, 2], normals, atol=1e-15)


def test_frames_of_an_opposite_pair_fall_back_to_the_following_contact():
    # The cube's antipodal pair on the x axis and a thumb on the -y face.
    points = [[-0.025, 0.0, 0.0], [0.025, 0.0, 0.0], [0.0, -0.025, 0.0]]
    normals = [[1, 0, 0], [-1, 0, 0], [0, 1, 0]]
    t1 = contact_frames(points, normals, COM)[:, :, 0]
    # Contact 1: its partner (next) is on its normal line, so the thumb: (a, -a, 0) across x.
    # Contact 2: the thumb is next, (-a, -a, 0) across x. Thumb: contact 1, (-a, a, 0) across y.
    np.testing.assert_allclose(t1, [[0, -1, 0], [0, -1, 0], [-1, 0, 0]], atol=1e-15)


def test_frames_fall_back_to_the_centre_of_mass_then_to_the_world_axis():
    points = [[-0.025, 0.0, 0.0], [0.025, 0.0, 0.0]]
    normals = [[1, 0, 0], [-1, 0, 0]]
    # Both contacts on one normal line: t1 points across it towards the centre of mass.
    t1 = contact_frames(points, normals, [0.0, 0.0, 0.01])[:, :, 0]
    np.testing.assert_allclose(t1, [[0, 0, 1], [0, 0, 1]], atol=1e-15)
    # The centre of mass on that line too: t1 = n × e, e = y (least aligned, first on ties).
    t1 = contact_frames(points, normals, COM)[:, :, 0]
    np.testing.assert_allclose(t1, [[0, 0, 1], [0, 0, -1]], atol=1e-15)


def test_frames_count_a_tangent_only_above_the_tolerance_of_the_grasps_size():
    # Contact 2 sits a fraction of FRAME_TOLERANCE x L off contact 1's normal line (L = 0.025,
    # the largest distance from the centre of mass to a contact).
    normals = [[1, 0, 0], [-1, 0, 0], [0, 1, 0]]
    for fraction, expected in ((0.5, [0, -1, 0]), (2.0, [0, 0, 1])):
        lift = fraction * FRAME_TOLERANCE * 0.025
        points = [[-0.025, 0.0, 0.0], [0.025, 0.0, lift], [0.0, -0.025, 0.0]]
        t1 = contact_frames(points, normals, COM)[0, :, 0]
        np.testing.assert_allclose(t1, expected, atol=1e-12)


def test_frames_prefer_the_next_contact_to_the_following_one():
    points = [[0.0, 0.0, 0.0], [0.0, 0.01, 0.0], [0.01, 0.0, 0.0]]
    normals = [[0, 0, 1]] * 3
    t1 = contact_frames(points, normals, [0.0, 0.0, 0.01])[:, :, 0]
    np.testing.assert_allclose(t1[0], [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(t1[2], [-1, 0, 0], atol=1e-15)  # cyclic: 3's next is 1


def rotation_from(quaternion, reflect: bool) -> np.ndarray:
    """The rotation of a (non-zero) quaternion, composed with a reflection if asked."""
    w, x, y, z = unit(quaternion)
    rotation = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )
    return rotation @ np.diag([1.0, 1.0, -1.0]) if reflect else rotation


@settings(max_examples=150, deadline=None)
@given(
    st.lists(st.floats(-1, 1), min_size=9, max_size=9),
    st.lists(st.floats(-1, 1), min_size=9, max_size=9),
    st.lists(st.floats(-1, 1), min_size=3, max_size=3),
    st.sampled_from(["general", "pair", "thumb-opposite", "pair-and-thumb-behind", "on-one-line"]),
    st.floats(0.1, 1.0),
    st.integers(3, 8),
    st.lists(st.floats(-1, 1), min_size=4, max_size=4),
    st.booleans(),
    st.lists(st.floats(-0.3, 0.3), min_size=3, max_size=3),
    st.floats(0.01, 100.0),
    st.integers(0, 2),
)
def test_epsilon_and_verdict_do_not_depend_on_the_frame(
    raw_points, raw_normals, raw_com, shape, mu, edges, quaternion, reflect, shift, scale, roll
):
    """A rigid motion (with reflections), a uniform scaling and a cyclic renumbering of the
    contacts keep ε and the flag."""
    points = 0.03 * np.array(raw_points).reshape(3, 3)
    normals = np.array(raw_normals).reshape(3, 3)
    com = 0.01 * np.array(raw_com)
    assume((np.linalg.norm(normals, axis=1) > 1e-3).all())
    assume(np.linalg.norm(quaternion) > 1e-3)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    partner = 2 if shape == "thumb-opposite" else 1
    if shape != "general":  # contact 1 and its partner face each other on one normal line
        points[partner] = points[0] + 0.04 * normals[0]
        normals[partner] = -normals[0]
    if shape == "pair-and-thumb-behind":  # the thumb behind finger 1 on that line
        points[2] = points[0] - 0.01 * normals[0]
    if shape == "on-one-line":  # the thumb and the centre of mass too: the world-axis case
        points[2] = points[0] + 0.02 * normals[0]
        com = points[0] + 0.03 * normals[0]
    rho = 1.5 * float(np.linalg.norm(points - com, axis=1).max())
    rotation = rotation_from(quaternion, reflect)
    moved = (points @ rotation.T + shift) * scale
    before = check_force_closure(points, normals, mu, com, rho, edges)
    moved, turned = np.roll(moved, roll, axis=0), np.roll(normals @ rotation.T, roll, axis=0)
    after = check_force_closure(
        moved, turned, mu, (com @ rotation.T + shift) * scale, rho * scale, edges
    )
    assert after.epsilon == pytest.approx(before.epsilon, rel=1e-9, abs=1e-13)
    # The verdict is ε against a fixed tolerance: rounding may only flip it right at the edge.
    assume(abs(before.epsilon - INTERIOR_TOLERANCE) > 1e-12)
    assert after.force_closure == before.force_closure
