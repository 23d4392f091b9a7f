"""The run's object mass and inertia: the scenario's, an object URDF's ``<inertial>``, or wood.

Mass: ``object.mass`` when the scenario gives it; else, for an ``object.urdf``, the
URDF's ``<inertial>`` mass; else the solid's volume at 700 kg/m³
(:data:`executor.sim.object_body.WOOD_DENSITY`). Every one is checked by
:func:`executor.scenario.file.check_mass`.

Centre of mass: the polyhedron's (for a URDF, the ``<inertial>`` origin, which
:func:`fcgrasp.loading.load_polyhedron` sets). Inertia: always the uniform solid's at
the run's mass, about that centre of mass. A URDF's own inertia is not used: the
object sets people have (pybullet_data's ``random_urdfs``) give ixx = iyy = izz =
1 kg m² for 0.1 kg objects 10 cm across, about 10⁴ times the solid's, which would make
the object all but impossible to turn in the hand. When the URDF's inertia differs from
the solid's by more than :data:`INERTIA_RATIO` (in the trace), a one-line warning
names both.
"""

from __future__ import annotations

import warnings

import numpy as np

from executor.scenario.file import Scenario, check_mass
from fcgrasp.errors import FcgraspWarning

INERTIA_RATIO = 10.0
"""How many times larger or smaller a URDF's inertia (trace) may be than the solid's
before the run warns that it uses the solid's."""


def run_mass(scenario: Scenario, polyhedron, urdf) -> tuple[float, str]:
    """The run's mass (kg) and where it comes from: "scenario", "urdf" or "wood".

    ``urdf`` is the object's :class:`fcgrasp.urdf.UrdfObject` (None for a mesh).
    """
    from executor.sim.object_body import WOOD_DENSITY

    if scenario.mass is not None:
        return scenario.mass, "scenario"
    if urdf is not None and urdf.mass is not None:
        what = f"scenario key 'object.urdf': the URDF's <inertial> mass ({urdf.path.name})"
        return check_mass(float(urdf.mass), what), "urdf"
    volume = polyhedron.mesh.volume
    mass = check_mass(volume * WOOD_DENSITY, f"the default mass ({volume:.4g} m^3 of wood)")
    return mass, "wood"


def warn_urdf_inertia(urdf, properties, scale: float, name: str) -> None:
    """Warn (one line) when the URDF's ``<inertial>`` inertia differs from the solid's
    (``properties``, :class:`executor.sim.object_body.MassProperties`) by more than
    :data:`INERTIA_RATIO`; the URDF's is taken at the scenario's ``scale`` (x scale²)."""
    if urdf is None or urdf.inertia is None:
        return
    given = np.asarray(urdf.inertia, dtype=float) * scale**2
    solid = float(np.sum(properties.principal_moments))
    ratio = float(np.trace(given)) / solid if solid > 0 else np.inf
    if 1.0 / INERTIA_RATIO <= ratio <= INERTIA_RATIO:
        return
    diagonal = ", ".join(f"{v:.3g}" for v in np.diag(given))
    moments = ", ".join(f"{v:.3g}" for v in properties.principal_moments)
    warnings.warn(
        f"scenario {name!r}: object.urdf's <inertial> inertia (ixx, iyy, izz = {diagonal} "
        f"kg m^2) is {ratio:.3g} times the solid's at {properties.mass:g} kg (principal "
        f"moments {moments} kg m^2); the run uses the solid's",
        FcgraspWarning,
        stacklevel=2,
    )
