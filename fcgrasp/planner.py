"""The whole method: select the face sets, rank them by Q, build and verify the grasps.

:func:`plan` runs §3.1-§3.2 (:mod:`fcgrasp.selection`), §3.3 on every accepted
set (:mod:`fcgrasp.grasp_plane`, :mod:`fcgrasp.quality`), then §4
(:mod:`fcgrasp.contacts`) in the order of decreasing Q. Each grasp is checked
by the independent force-closure test (:mod:`fcgrasp.closure`); one that fails
it is never returned: the plan records why and goes on to the next set, until
``top_k`` verified grasps are found or the sets run out.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass, field

import numpy as np

from fcgrasp.closure import DEFAULT_CONE_EDGES, ClosureResult, check_force_closure
from fcgrasp.contactable import UP, contactable_polyhedron, unit_up
from fcgrasp.contacts import ContactConstruction, construct_contacts
from fcgrasp.errors import InputError
from fcgrasp.grasp_plane import FaceTooNarrow, GraspPlane, GraspPlaneError, build_grasp_plane
from fcgrasp.limits import check_cone_edges, check_mu, real_number
from fcgrasp.patches import reduced_mu, surface_contact
from fcgrasp.polyhedron import Polyhedron
from fcgrasp.quality import Quality, measure, quality_from_measures
from fcgrasp.selection import FaceSet, object_size, select_face_sets
from fcgrasp.tolerances import TIE, Tolerances

DEFAULT_SECURITY_DISTANCE = 0.005
"""Metres kept between a contact and its face's border (half a fingertip radius)."""


@dataclass(frozen=True, eq=False)
class Grasp:
    """A verified grasp: its face set, quality, contact points and closure verdict.

    ``points`` and ``normals`` (k, 3: the contacts and their faces' inward normals, in
    finger order) are read-only copies, so that no caller can move a verified contact. On
    planar patches they are the true surface's (``surface``), the ones the closure test
    verified.
    """

    face_set: FaceSet
    quality: Quality
    plane: GraspPlane
    construction: ContactConstruction
    closure: ClosureResult
    points: np.ndarray = field(init=False, repr=False)
    normals: np.ndarray = field(init=False, repr=False)
    surface: tuple[np.ndarray, np.ndarray] | None = None
    """The contacts mapped onto the true surface (points, inward normals) when some lie on
    planar patches (:func:`fcgrasp.patches.surface_contact`); None: the planned contacts."""

    def __post_init__(self) -> None:
        points = self.construction.points
        normals = [face.normal for face in self.face_set.faces]
        if self.surface is not None:
            points, normals = self.surface
        for name, value in (("points", points), ("normals", normals)):
            array = np.array(value, dtype=float)
            array.setflags(write=False)
            object.__setattr__(self, name, array)


@dataclass(frozen=True, eq=False)
class RankedSet:
    """An accepted set with its quality, or the §3.3 step that could not be built."""

    face_set: FaceSet
    quality: Quality | None
    plane: GraspPlane | None
    reason: str | None = None
    too_narrow: bool = False
    """The set failed because a face has no room for a contact (:class:`FaceTooNarrow`)."""


@dataclass(frozen=True, eq=False)
class Plan:
    """The planner's answer: every §3.1 set with its verdict, the ranking and the grasps."""

    polyhedron: Polyhedron
    mu: float
    face_sets: list[FaceSet]
    ranking: list[RankedSet]
    grasps: list[Grasp]
    failures: list[tuple[tuple[int, int, int], str]] = field(default_factory=list)
    planning_mu: float | None = None
    """μ' = tan(atan μ − δ) that §3.1-§4 used on planar patches of spread δ; None: μ."""
    security_distance: float = DEFAULT_SECURITY_DISTANCE
    tip_radius: float = 0.0
    up: tuple[float, float, float] = UP
    """The table's normal in the object frame, along which heights for the fingertip are
    measured (:mod:`fcgrasp.contactable`)."""

    @property
    def reason(self) -> str | None:
        """Why there is no grasp, or None when there is one."""
        if self.grasps:
            return None
        reason = self._reason()
        dropped = self.polyhedron.uncontactable
        if dropped:
            total = len(self.polyhedron.faces) - len(self.polyhedron.support_faces)
            reason += (
                f"; {len(dropped)} of {total} faces are not contactable (face "
                f"{min(dropped)} {dropped[min(dropped)]})"
            )
            if any("security distance" in why for why in dropped.values()):
                reason += (
                    f"; a smaller --security-distance (now {self.security_distance * 1e3:.3g} mm)"
                    " may help"
                )
        return reason

    def _reason(self) -> str:
        """The stage at which the plan ran out of sets."""
        if self.planning_mu == 0:
            return (
                f"the planar patches' normals spread by "
                f"{np.degrees(self.polyhedron.spread):.3g} deg, as much as the friction "
                f"angle of mu = {self.mu:.3g}; a smaller --patch-angle may help"
            )
        if not self.face_sets:
            return f"no set of faces allows a force-closure grasp with {self._mu_text}"
        if not self.ranking:
            return f"no set of faces passes the position selection (§3.2) with {self._mu_text}"
        unbuilt = [ranked for ranked in self.ranking if ranked.quality is None]
        if len(unbuilt) == len(self.ranking):
            more = f" (and {len(unbuilt) - 1} more sets)" if len(unbuilt) > 1 else ""
            if all(ranked.too_narrow for ranked in unbuilt):
                return (
                    f"no accepted set has room for its contacts with {self._mu_text}: "
                    f"{unbuilt[0].reason}{more}; a smaller security distance may help"
                )
            head = f"no accepted set has a grasp plane with {self._mu_text}"
            return f"{head}: {unbuilt[0].reason}{more}"
        return (
            f"no accepted set gave a verified force-closure grasp with {self._mu_text} "
            f"({len(self.failures)} tried)"
        )

    @property
    def _mu_text(self) -> str:
        """μ, and μ' when the stages used it."""
        if self.planning_mu is None:
            return f"mu = {self.mu:.3g}"
        return f"mu = {self.mu:.3g} (mu' = {self.planning_mu:.3g} on the planar patches)"


def plan(
    polyhedron: Polyhedron,
    mu: float,
    top_k: int = 1,
    security_distance: float = DEFAULT_SECURITY_DISTANCE,
    cone_edges: int = DEFAULT_CONE_EDGES,
    tip_radius: float = 0.0,
    up: tuple[float, float, float] | np.ndarray = UP,
) -> Plan:
    """Plan up to ``top_k`` verified grasps on different face sets, best Q first.

    Faces no fingertip of radius ``tip_radius`` can touch clear of the table (normal
    ``up`` in the object frame; +z: the mesh as it stands) are dropped first
    (:mod:`fcgrasp.contactable`). On planar patches (:mod:`fcgrasp.patches`) the
    stages use μ' = tan(atan μ − δ), and each grasp is verified on the true surface
    at μ.
    """
    if not isinstance(polyhedron, Polyhedron):
        raise InputError(
            f"plan takes a Polyhedron (fcgrasp.loading.load_polyhedron or "
            f"polyhedron_from_arrays), got {type(polyhedron).__name__}"
        )
    mu = check_mu(mu)
    integral = isinstance(top_k, numbers.Integral) and not isinstance(top_k, bool)
    if not (integral and top_k >= 1):
        raise InputError(f"top_k must be a positive integer, got {top_k!r}")
    top_k = int(top_k)
    security_distance = real_number(security_distance, "security distance")
    if not (np.isfinite(security_distance) and security_distance >= 0):
        raise InputError(f"security distance must be >= 0 metres, got {security_distance}")
    tip_radius = real_number(tip_radius, "fingertip radius")
    if not (np.isfinite(tip_radius) and tip_radius >= 0):
        raise InputError(f"fingertip radius must be >= 0 metres, got {tip_radius}")
    check_cone_edges(cone_edges)  # checked up front: a plan may end before any closure test
    up = unit_up(up)
    polyhedron = contactable_polyhedron(polyhedron, security_distance, tip_radius, up)
    planning_mu = reduced_mu(mu, polyhedron.spread)
    settings = {"security_distance": security_distance, "tip_radius": tip_radius}
    settings["up"] = tuple(float(v) for v in up)
    settings["planning_mu"] = None if planning_mu == mu else planning_mu
    if planning_mu == 0:
        return Plan(polyhedron, mu, [], [], [], **settings)
    face_sets = select_face_sets(polyhedron, planning_mu)
    tol = Tolerances.for_size(object_size(polyhedron))
    ranking = rank(face_sets, polyhedron, planning_mu, security_distance, tol)
    grasps, failures = [], []
    for ranked in ranking:
        if len(grasps) == top_k:
            break
        if ranked.quality is None:
            continue
        outcome = _verified_grasp(ranked, polyhedron, mu, cone_edges, tol)
        if isinstance(outcome, Grasp):
            grasps.append(outcome)
        else:
            failures.append((ranked.face_set.ids, outcome))
    return Plan(polyhedron, mu, face_sets, ranking, grasps, failures, **settings)


def rank(
    face_sets: list[FaceSet],
    polyhedron: Polyhedron,
    mu: float,
    security_distance: float,
    tol: Tolerances,
) -> list[RankedSet]:
    """§3.3 for the accepted sets, best Q first (ties by face ids); unbuildable sets last.

    Sets whose Q lies within :data:`~fcgrasp.tolerances.TIE` of a better set's are tied
    and ordered by their ids (:func:`_order_ties`), so that sets of equal quality by symmetry
    (a cube's faces, or a box read from float32 STL and turned, whose mirrored sets' Q differ
    by 3e-7) are ordered by their ids, not by rounding noise.
    """
    ranked = []
    for face_set in face_sets:
        if not face_set.accepted:
            continue
        try:
            plane = build_grasp_plane(face_set, polyhedron, mu, security_distance, tol)
        except GraspPlaneError as error:
            narrow = isinstance(error, FaceTooNarrow)
            ranked.append(RankedSet(face_set, None, None, str(error), narrow))
            continue
        quality = quality_from_measures(measure(face_set, plane, polyhedron, tol), face_set.kind)
        ranked.append(RankedSet(face_set, quality, plane))
    rated = sorted((r for r in ranked if r.quality), key=lambda r: -r.quality.total)
    unbuilt = sorted((r for r in ranked if not r.quality), key=lambda r: r.face_set.ids)
    return _order_ties(rated) + unbuilt


def _order_ties(rated: list[RankedSet]) -> list[RankedSet]:
    """Best Q first; each run of sets within TIE of its first set's Q, by face ids."""
    ordered: list[RankedSet] = []
    start = 0
    while start < len(rated):
        leader = rated[start].quality.total
        end = start
        while end < len(rated) and leader - rated[end].quality.total <= TIE:
            end += 1
        ordered.extend(sorted(rated[start:end], key=lambda r: r.face_set.ids))
        start = end
    return ordered


def _verified_grasp(ranked: RankedSet, polyhedron, mu, cone_edges, tol) -> Grasp | str:
    """§4 contacts for one ranked set and the closure test at the true μ, on the true surface
    where a contact lies on a patch; the failure reason otherwise."""
    face_set = ranked.face_set
    try:
        construction = construct_contacts(ranked.plane, face_set.kind, tol)
    except GraspPlaneError as error:
        return str(error)
    points = np.array(construction.points, dtype=float)
    normals = np.array([face.normal for face in face_set.faces])
    surface = None
    if any(face.spread > 0 for face in face_set.faces):
        for k, face in enumerate(face_set.faces):
            if face.spread > 0:
                points[k], normals[k] = surface_contact(face.triangles, face.normal, points[k])
        surface = (points, normals)
    closure = check_force_closure(
        points,
        normals,
        mu,
        polyhedron.center_of_mass,
        polyhedron.torque_scale,
        cone_edges,
    )
    if not closure.force_closure:
        return f"closure test: not force-closure (epsilon = {closure.epsilon:.3g})"
    return Grasp(face_set, ranked.quality, ranked.plane, construction, closure, surface)
