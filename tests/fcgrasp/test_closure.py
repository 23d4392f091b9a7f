"""The independent force-closure test against hand-worked cases and a second method (an LP)."""

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from lp_margin import closure_margin
from scipy.spatial import ConvexHull, QhullError

from fcgrasp.closure import check_force_closure, contact_wrenches, hull_equations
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
