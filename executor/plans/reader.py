"""The one reader of plans: a plan file parsed, validated and checked against its mesh once.

:func:`read_plan` (a file), :func:`parse_plan` (a document already loaded) and
:func:`from_planner` (a :class:`fcgrasp.planner.Plan` in memory) all give a
:class:`Plan`: the mesh, loaded at the plan's scale and angle tolerance with its
support faces set, every contact checked on its face of it
(:func:`executor.plans.mesh.check_contacts`), and the grasps as arrays with unit
normals. ``fcgrasp check``, ``reach``, ``forces`` and ``run`` take that value;
what one command needs and another does not (μ, the centre of mass, the ε a grasp
recorded) is read when present and asked for by the command that needs it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from executor.plans.document import (
    PlannedContacts,
    check_unit_normal,
    grasp_at,
    grasp_contacts,
    no_grasp_reason,
    planned_grasps,
)
from executor.plans.json_fields import JsonFields, read_json
from fcgrasp.errors import InputError
from fcgrasp.faces import DEFAULT_ANGLE_TOLERANCE
from fcgrasp.limits import check_mu, normal_lengths

if TYPE_CHECKING:
    from fcgrasp.planner import Plan as PlannerPlan
    from fcgrasp.polyhedron import Polyhedron

STANDARD_G = 9.81
"""m/s^2: the gravity of a plan's object resting on its first support face."""


@dataclass(frozen=True)
class PlannedGrasp:
    """One grasp of a plan: contact points and inward normals (object frame), rows = fingers 1-3."""

    index: int
    points: np.ndarray
    normals: np.ndarray
    fingers_swapped: bool = False
    faces: tuple[int | None, ...] | None = None
    """The face id each contact names (plan files), None where it names none."""
    epsilon: float | None = None
    """The ε the plan recorded for the grasp (None: not recorded)."""
    torque_scale: float | None = None
    """The ρ (m) of the plan's closure test (``closure.torque_scale``; None: not recorded)."""

    def with_fingers_swapped(self) -> PlannedGrasp:
        """The same contacts with fingers 1 and 2 exchanged: the palm on the other side."""
        order = [1, 0, 2]
        faces = None if self.faces is None else tuple(self.faces[i] for i in order)
        return replace(
            self,
            points=self.points[order],
            normals=self.normals[order],
            fingers_swapped=not self.fingers_swapped,
            faces=faces,
        )


@dataclass(frozen=True)
class Plan:
    """A plan as every stage takes it: the object's mesh and the ranked grasps.

    ``polyhedron`` is the mesh loaded once, contacts checked on it; a Plan made by
    hand without one has it loaded and checked by :func:`on_mesh` where it is needed.
    """

    source: str
    scale: float
    grasps: tuple[PlannedGrasp, ...]
    support_faces: tuple[int, ...] = ()
    angle_tolerance: float = DEFAULT_ANGLE_TOLERANCE
    patch_angle: float | None = None
    """δ (radians) the plan's faces were merged into planar patches with (None: the
    loader's default, which keeps a few-face mesh's exact faces)."""
    patch_distance: float | None = None
    """h (metres) of the patches (None: the loader's default)."""
    name: str = "plan"
    """The plan file, for messages."""
    mu: float | None = None
    center_of_mass: np.ndarray | None = None
    gravity: tuple[float, float, float] | None = None
    """m/s^2, object frame: the object resting on its first support face (None: none given,
    or the face is not among the document's ``object.faces``)."""
    reason: str | None = None
    """Why the plan has no grasp, as every command says it (:func:`no_grasp_reason`)."""
    polyhedron: Polyhedron | None = field(default=None, repr=False, compare=False)

    def grasp(self, index: int = 0) -> PlannedGrasp:
        """Grasp ``index`` (``--grasp K``); InputError when out of range."""
        return grasp_at(list(self.grasps), index, JsonFields(Path(self.name)))

    def require(self, key: str):
        """The plan's ``mu`` or ``center_of_mass``, or the InputError of a missing key."""
        value = getattr(self, key)
        if value is None:
            raise InputError(f"{self.name}: missing key {key!r}")
        return value


def read_plan(path: str | Path) -> Plan:
    """The plan in the file ``path`` (``fcgrasp plan --json``), read and checked once.

    A relative ``object.source`` that does not exist as given is looked for beside the
    file. Errors are :class:`~fcgrasp.errors.InputError` naming the file and the key
    (or :class:`~fcgrasp.errors.MeshError` for a mesh that cannot be read).
    """
    path = Path(path)
    return parse_plan(read_json(path), base=path.parent, fields=JsonFields(path))


def parse_plan(document: dict, base: Path | None = None, fields: JsonFields | None = None) -> Plan:
    """The :class:`Plan` of a planner JSON document (schema 1), its mesh loaded and checked.

    Read with JSON's types (:mod:`executor.plans.document`); ``fields`` names the
    file in the errors (default: "plan"). A relative mesh path that does not
    exist as given is taken relative to ``base``, the plan file's directory.
    The mesh is loaded with the plan's ``angle_tolerance`` (radians), so that
    its face ids are the plan's.
    """
    fields = fields or JsonFields(Path("plan"))
    fields.schema(document)
    obj = fields.field(document, "object")
    mu, com = _physics(document, obj, fields)
    source = fields.field(obj, "source", "object")
    if not isinstance(source, str) or not source:
        raise fields.error("object.source", "a mesh file name", source)
    scale = fields.number(obj.get("scale", 1.0), "object.scale")
    if not (math.isfinite(scale) and scale > 0):
        raise fields.error("object.scale", "a positive finite number", scale)
    grasps = tuple(
        _planned_grasp(
            grasp_contacts(fields, grasp, key),
            k,
            fields,
            _contact_faces(fields, grasp, key),
            *_recorded(fields, grasp, key),
        )
        for k, grasp in enumerate(planned_grasps(document, fields))
        for key in [f"grasps[{k}]"]
    )
    support = obj.get("support_faces", [])
    if not isinstance(support, list):
        raise fields.error("object.support_faces", "a list of face ids", support)
    support_faces = tuple(
        fields.integer(face, f"object.support_faces[{k}]") for k, face in enumerate(support)
    )
    angle = obj.get("angle_tolerance", DEFAULT_ANGLE_TOLERANCE)
    angle = fields.number(angle, "object.angle_tolerance")
    if not 0 <= angle < math.pi / 2:
        raise fields.error("object.angle_tolerance", "an angle in [0, pi/2) radians", angle)
    gravity = _support_gravity(obj, fields)
    mesh = _mesh_path(source, base, fields)
    patch_angle, patch_distance = _patch_settings(obj, fields)
    plan = Plan(
        mesh, scale, grasps, support_faces, angle, patch_angle, patch_distance,
        str(fields.source), mu=mu, center_of_mass=com, gravity=gravity,
        reason=no_grasp_reason(document),
    )  # fmt: skip
    return on_mesh(plan)


def _patch_settings(obj: dict, fields: JsonFields) -> tuple[float | None, float | None]:
    """``object.patch_angle`` (radians, [0, pi/4)) and ``object.patch_distance`` (metres),
    None where a plan (of an earlier schema) does not record them."""
    angle = obj.get("patch_angle")
    if angle is not None:
        angle = fields.number(angle, "object.patch_angle")
        if not 0 <= angle < math.pi / 4:
            raise fields.error("object.patch_angle", "an angle in [0, pi/4) radians", angle)
    distance = obj.get("patch_distance")
    if distance is not None:
        distance = fields.number(distance, "object.patch_distance")
        if not (math.isfinite(distance) and distance >= 0):
            raise fields.error("object.patch_distance", "a distance >= 0 metres", distance)
    return angle, distance


def from_planner(planned: PlannerPlan, scale: float) -> Plan:
    """The plan in memory as every stage takes it: its mesh, verified grasps, μ and gravity.

    ``scale`` is the one the polyhedron was loaded with (plan.json records it).
    """
    grasps = tuple(
        PlannedGrasp(
            k,
            np.array(grasp.points, dtype=float),
            grasp.normals,
            faces=grasp.face_set.ids,
            epsilon=grasp.closure.epsilon,
            torque_scale=grasp.closure.torque_scale,
        )
        for k, grasp in enumerate(planned.grasps)
    )
    polyhedron = planned.polyhedron
    gravity = None
    if polyhedron.support_faces:
        normal = np.asarray(polyhedron.faces[polyhedron.support_faces[0]].normal, dtype=float)
        gravity = tuple((-STANDARD_G * normal / np.linalg.norm(normal)).tolist())
    reason = planned.reason
    plan = Plan(
        polyhedron.source, scale, grasps, polyhedron.support_faces, polyhedron.angle_tolerance,
        polyhedron.patch_angle, polyhedron.patch_distance, mu=planned.mu,
        center_of_mass=np.asarray(polyhedron.center_of_mass, dtype=float), gravity=gravity,
        reason="the plan has no grasp" + (f" ({reason})" if reason is not None else ""),
    )  # fmt: skip
    return on_mesh(plan, polyhedron)


def on_mesh(plan: Plan, polyhedron: Polyhedron | None = None) -> Plan:
    """``plan`` with its mesh: ``polyhedron`` (or ``plan.polyhedron``, or the mesh loaded at
    the plan's scale and angle tolerance), its support faces set, every contact checked on it.

    A plan that has its mesh already is returned as it is: it was checked when made.
    """
    from executor.plans.mesh import check_contacts
    from fcgrasp.loading import load_polyhedron

    if polyhedron is None:
        if plan.polyhedron is not None:
            return plan
        polyhedron = load_polyhedron(
            plan.source,
            scale=plan.scale,
            angle_tolerance=plan.angle_tolerance,
            patch_angle=plan.patch_angle,
            patch_distance=plan.patch_distance,
        )
    try:
        polyhedron = polyhedron.with_support_faces(plan.support_faces)
    except InputError as error:  # a support face id the mesh does not have
        raise InputError(f"plan ({plan.source}): {error}") from None
    _check_center_of_mass(plan, polyhedron)
    check_contacts(polyhedron, plan.grasps, plan.name, plan.scale)
    return replace(plan, polyhedron=polyhedron)


def _check_center_of_mass(plan: Plan, polyhedron: Polyhedron) -> None:
    """A centre of mass outside the object's convex hull is bad input: no mass distribution
    over the solid puts it there (a concave object's may lie outside the solid itself)."""
    com = plan.center_of_mass
    if com is not None and not polyhedron.hull_contains(com):
        where = ", ".join(f"{x:.6g}" for x in com)
        raise InputError(
            f"{plan.name}: object.center_of_mass [{where}] m lies outside "
            f"the convex hull of its mesh ({plan.source}), where no object's centre of mass can be"
        )


def _physics(
    document: dict, obj: dict, fields: JsonFields
) -> tuple[float | None, np.ndarray | None]:
    """The plan's ``mu`` and ``object.center_of_mass``, either None when absent (a hand-made
    plan for reach); InputError for values that check and forces refuse (NaN, mu = 0):
    bad input for every command."""
    mu = fields.number(document["mu"], "'mu'") if "mu" in document else None
    com = obj.get("center_of_mass")
    com = None if com is None else fields.vector(com, 3, "object.center_of_mass")
    try:
        if mu is not None:
            check_mu(mu)
        if com is not None and not all(math.isfinite(value) for value in com):
            raise InputError("the centre of mass must be finite numbers")
    except InputError as error:
        raise InputError(f"{fields.source}: {error}") from None
    return mu, None if com is None else np.array(com)


def _recorded(fields: JsonFields, grasp: dict, key: str) -> tuple[float | None, float | None]:
    """The ε and ``closure.torque_scale`` a plan's grasp recorded (None where absent)."""
    epsilon = grasp.get("epsilon")
    epsilon = None if epsilon is None else fields.number(epsilon, f"{key}.epsilon")
    closure = grasp.get("closure")
    if closure is None:
        return epsilon, None
    if not isinstance(closure, dict):
        raise fields.error(f"{key}.closure", "a JSON object", closure)
    rho = closure.get("torque_scale")
    return epsilon, None if rho is None else fields.number(rho, "torque_scale")


def _support_gravity(obj: dict, fields: JsonFields) -> tuple[float, float, float] | None:
    """Gravity in the object frame with the object resting on its first support face.

    Resting on a face turns its inward normal n up (fcgrasp.support.pose_on_face), so
    gravity is −9.81 n/|n|; None without support faces, or when ``object.faces`` does not
    list the first (reach does not need it; :func:`executor.forces.from_plan.force_problem`
    says so). A normal of zero or non-finite length is an InputError.
    """
    support = obj.get("support_faces") or []
    if not support:
        return None
    face_id = fields.integer(support[0], "object.support_faces[0]")
    for k, face in enumerate(fields.objects(obj.get("faces", []), "object.faces")):
        if face.get("id") == face_id:
            key = f"object.faces[{k}].normal"
            normal = fields.vector(fields.field(face, "normal", f"object.faces[{k}]"), 3, key)
            length = math.hypot(*normal)
            if not (math.isfinite(length) and length > 0):
                raise fields.error(key, "a non-zero finite normal", normal)
            return tuple(-STANDARD_G * value / length for value in normal)
    return None


def _contact_faces(fields: JsonFields, grasp: dict, key: str) -> tuple[int | None, ...]:
    """The ``face`` each contact of a grasp names (an integer, or absent), fingers 1, 2, 3."""
    faces = {}
    for k, contact in enumerate(grasp["contacts"]):  # grasp_contacts checked their shape
        face = contact.get("face")
        faces[contact["finger"]] = (
            None if face is None else fields.integer(face, f"{key}.contacts[{k}].face")
        )
    return tuple(faces[f] for f in (1, 2, 3))


def _mesh_path(source: str, base: Path | None, fields: JsonFields) -> str:
    """The plan's mesh file: as given, else beside the plan file; an error naming both."""
    path = Path(source)
    if path.is_file():
        return source
    beside = None if base is None or path.is_absolute() else base / path
    if beside is not None and beside.is_file():
        return str(beside)
    where = f" (nor {beside})" if beside is not None else ""
    raise InputError(f"{fields.source}: object.source {source}: no such file{where}")


def _planned_grasp(
    contacts: PlannedContacts,
    index: int,
    fields: JsonFields,
    faces: tuple | None = None,
    epsilon: float | None = None,
    torque_scale: float | None = None,
) -> PlannedGrasp:
    """A grasp's contacts as arrays; each normal of length 1 within
    :data:`executor.plans.document.UNIT_TOLERANCE`, made unit."""
    points, normals = np.array(contacts.points), np.array(contacts.normals)
    where = f"{fields.source}: grasps[{index}]"
    if not (np.isfinite(points).all() and np.isfinite(normals).all()):
        raise InputError(f"{where}: contact points and normals must be finite")
    try:
        lengths = normal_lengths(normals)
    except InputError as error:
        raise InputError(f"{where}: {error}") from None
    for i, normal in enumerate(normals.tolist()):
        check_unit_normal(normal, f"{where}: the normal of finger {i + 1}")
    return PlannedGrasp(
        index, points, normals / lengths[:, None], faces=faces, epsilon=epsilon,
        torque_scale=torque_scale,
    )  # fmt: skip
