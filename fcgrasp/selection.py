"""§3.1 + §3.2: the sets of three faces whose orientations and positions allow a grasp.

:func:`select_face_sets` runs the vectorised orientation test over every
triple of contactable faces, then, for each survivor, the exclusion of nested
finger projections (§3.1) and the position test of its type (§3.2). Every set
that passed the orientation test is returned with the step that rejected it,
or ``"accepted"``.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from fcgrasp import double_parallel, orientation, position
from fcgrasp.errors import FcgraspWarning, InputError
from fcgrasp.limits import check_mu
from fcgrasp.polyhedron import Face, Polyhedron
from fcgrasp.tolerances import TIE, Tolerances

HALF_SPACE_TOLERANCE = TIE
"""A face is in front of a plane when a vertex is this far inside (relative to size): a
neighbour sharing an edge with A3 has vertices on its plane, which float32 coordinates
put up to about 5e-7 of the size off it."""

LONG_PLAN_SETS = 10_000
"""More §3.1 survivors than this take seconds to minutes: warn before §3.2 starts."""

MAX_PLAN_SETS = 500_000
"""Most §3.1 survivors the planner examines: about 8 minutes and 3 GB (6 kB a set)."""

MAX_CONTACTABLE_FACES = 2_000
"""Most contactable faces: §3.1 alone tests C(n, 3) triples, 1.3e9 for 2,000 faces."""

SECONDS_PER_SET = 1e-3
"""The order of the §3.2 + §3.3 time of one set (0.6-1.1 ms, docs/planner-benchmarks.md)."""


@dataclass(frozen=True, eq=False)
class FaceSet:
    """A set of three faces: fingers 1 and 2, the thumb (A3), its type and verdict."""

    faces: tuple[Face, Face, Face]
    kind: str
    phi: float
    position: position.PositionResult | None
    stage: str

    @property
    def ids(self) -> tuple[int, int, int]:
        """Face ids of finger 1, finger 2 and the thumb."""
        return tuple(face.id for face in self.faces)

    @property
    def accepted(self) -> bool:
        return self.stage == "accepted"


def object_size(polyhedron: Polyhedron) -> float:
    """The object's diameter (metres, :attr:`Polyhedron.size`): the scale of every
    tolerance, the same however the object is turned."""
    return polyhedron.size


def select_face_sets(polyhedron: Polyhedron, mu: float) -> list[FaceSet]:
    """Every set that passes §3.1, each with its §3.2 verdict, in a deterministic order.

    The order is that of the thumb's and fingers' face ids (thumb first), so
    it does not depend on how the vectorised pass chunks the triples. Meshes
    too fine for the method's cubic cost raise :class:`InputError` up front
    (:data:`MAX_CONTACTABLE_FACES`, :data:`MAX_PLAN_SETS`); more than
    :data:`LONG_PLAN_SETS` sets give a warning before §3.2 starts.
    """
    check_mu(mu)
    faces = polyhedron.contactable_faces
    size = object_size(polyhedron)
    tol = Tolerances.for_size(size)
    if len(faces) > MAX_CONTACTABLE_FACES:
        raise InputError(
            f"{len(faces):,} contactable faces, more than the {MAX_CONTACTABLE_FACES:,} whose "
            "triples the planner examines (§3.1 is cubic in the faces): merge near-coplanar "
            "triangles (angle tolerance) or simplify the mesh"
        )
    front = orientation.in_front_matrix(faces, HALF_SPACE_TOLERANCE * size)
    chosen = orientation.select_by_orientation(faces, mu, front, max_sets=MAX_PLAN_SETS)
    if len(chosen.thumb) > LONG_PLAN_SETS:
        warnings.warn(_long_plan_message(len(chosen.thumb), len(faces)), FcgraspWarning, 2)
    order = np.lexsort((chosen.finger2, chosen.finger1, chosen.thumb))
    sets = []
    for index in order:
        trio = (
            faces[chosen.finger1[index]],
            faces[chosen.finger2[index]],
            faces[chosen.thumb[index]],
        )
        kind = orientation.TYPE_NAMES[chosen.kind[index]]
        sets.append(_position_stage(trio, kind, float(chosen.phi[index]), polyhedron, tol))
    return sets


def _long_plan_message(sets: int, faces: int) -> str:
    """The warning before a plan whose §3.2-§3.3 work grows as the cube of the faces."""
    seconds = sets * SECONDS_PER_SET
    duration = f"about {seconds / 60:.0f} minutes" if seconds >= 120 else f"about {seconds:.0f} s"
    return (
        f"{sets:,} face sets of {faces} contactable faces pass the orientation test (§3.1); "
        f"at about a millisecond each for their position test and quality, this plan may "
        f"take {duration}: merge near-coplanar triangles (angle tolerance) or simplify the mesh"
    )


def _position_stage(trio, kind: str, phi: float, polyhedron: Polyhedron, tol) -> FaceSet:
    """§3.2 for the set's type (non-parallel and simple sets first check §3.1's nesting)."""
    procedure = {
        "non-parallel": position.non_parallel,
        "double-opposite-parallel": double_parallel.double_opposite_parallel,
        "simple-opposite-parallel": position.simple_opposite_parallel,
    }[kind]
    result = procedure(trio, polyhedron.center_of_mass, tol)
    if result.stage.startswith("3.1"):
        return FaceSet(trio, kind, phi, None, result.stage)
    return FaceSet(trio, kind, phi, result, result.stage)
