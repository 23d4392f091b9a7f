"""The closure test's cross product is np.cross's, bit for bit, broadcasting included."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from fcgrasp.closure import _cross


@given(st.integers(0, 2**32 - 1), st.integers(1, 5), st.integers(1, 9))
def test_cross_is_np_cross(seed, rows, columns):
    rng = np.random.default_rng(seed)
    a, b = rng.normal(size=(rows, columns, 3)), rng.normal(size=(rows, columns, 3))
    assert np.array_equal(_cross(a, b), np.cross(a, b))
    arm = rng.normal(size=(rows, 1, 3))  # one arm against a contact's cone edges
    assert np.array_equal(_cross(arm, b), np.cross(np.broadcast_to(arm, b.shape), b))


def test_cross_by_hand():
    x, y = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
    assert _cross(x, y).tolist() == [0.0, 0.0, 1.0]
    assert _cross(y, x).tolist() == [0.0, 0.0, -1.0]
