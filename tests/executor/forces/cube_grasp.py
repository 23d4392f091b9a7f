"""The cube grasp that the force tests work out by hand (test_forces.py's docstring).

The cube of half-side ``A``, centre of mass at the origin: finger 1 at (−A, 0, 0)
pushing +x, finger 2 at (A, 0, 0) pushing −x and the thumb at (0, −A, 0) pushing +y.
"""

from __future__ import annotations

import numpy as np

from executor.forces.problem import ForceProblem

A = 0.05
CUBE_POINTS = np.array([[-A, 0.0, 0.0], [A, 0.0, 0.0], [0.0, -A, 0.0]])
CUBE_NORMALS = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


def cube_problem(**changes) -> ForceProblem:
    """The cube grasp's force problem: μ 0.5, 0.2 kg, f_min 0.5 N, f_max 20 N unless changed."""
    options = {"mu": 0.5, "mass": 0.2, "f_min": 0.5, "f_max": 20.0, **changes}
    return ForceProblem(CUBE_POINTS, CUBE_NORMALS, center_of_mass=np.zeros(3), **options)
