"""fcgrasp.convex's hull, whose turn is inlined, gives bit for bit the plain monotone chain;
clip on its boundary cases."""

from hypothesis import given
from hypothesis import strategies as st

from fcgrasp import convex


def reference_hull(points):
    """The monotone chain with a separate turn function, as convex.hull was."""
    unique = sorted(set(points))
    if len(unique) <= 2:
        return unique

    def turn(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    def half(sequence):
        chain = []
        for p in sequence:
            while len(chain) >= 2 and turn(chain[-2], chain[-1], p) <= 0:
                chain.pop()
            chain.append(p)
        return chain

    lower, upper = half(unique), half(reversed(unique))
    return lower[:-1] + upper[:-1]


coordinate = st.floats(-10, 10, allow_nan=False).map(lambda v: round(v, 3))
points = st.lists(st.tuples(coordinate, coordinate), min_size=0, max_size=12)


@given(points)
def test_hull_is_the_plain_monotone_chain(pts):
    assert convex.hull(pts) == reference_hull(pts)


def test_clip_wholly_inside_outside_and_on_the_line():
    square = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
    kept = convex.clip(square, 1.0, 0.0, 1.0)  # x <= 1: all inside, the boundary included
    assert kept == square and kept is not square
    assert convex.clip(square, 1.0, 0.0, -1e-12) == []  # x <= -1e-12: all outside
    assert convex.clip(square, 1.0, 0.0, 0.0) == [(0.0, 0.0), (0.0, 1.0)]  # the edge x = 0
