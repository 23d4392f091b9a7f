"""The grasp that ``fcgrasp check`` tests: from a grasp file, or a plan's grasp ``--grasp K``.

A grasp file is ``{"mu", "center_of_mass", "contacts": [{"point", "normal"}],
"torque_scale"?}`` (inward unit normals, metres; 1 to :data:`MAX_CONTACTS` contacts); a plan is
read by :func:`executor.plans.reader.parse_plan`, its contacts checked on its mesh,
and gives its grasp with the plan's μ, centre of mass and recorded ρ and ε.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from executor.plans.document import check_unit_normal
from executor.plans.json_fields import JsonFields, read_json
from executor.plans.reader import Plan, parse_plan
from fcgrasp.errors import InputError
from fcgrasp.limits import check_mu

MAX_CONTACTS = 64
"""The most contacts a grasp file may hold: Qhull's 6-D hull of their wrenches takes 3 s
at 64 contacts and 22 s at 128, and 20,000 contacts ran out of memory (a hand has few)."""


@dataclass(frozen=True)
class GraspToCheck:
    """What the closure test takes, and the ε a plan file recorded for it (None otherwise)."""

    mu: float
    center_of_mass: np.ndarray
    points: np.ndarray
    normals: np.ndarray
    torque_scale: float
    planned_epsilon: float | None = None


@dataclass(frozen=True)
class NoGrasp:
    """A plan without grasps, asked for its best one: a valid negative answer (exit 1)."""

    reason: str


def read_grasp(path: Path, index: int = 0) -> GraspToCheck | NoGrasp:
    """The grasp of a grasp file or of a plan's grasp ``index`` (typed), :class:`NoGrasp` for
    a plan without grasps, or InputError."""
    document = read_json(path)
    fields = JsonFields(path)
    if isinstance(document, dict) and "object" in document and "contacts" not in document:
        return _from_plan(parse_plan(document, base=Path(path).parent, fields=fields), index)
    fields.schema(document, required=False)
    mu = fields.number(fields.field(document, "mu"), "'mu'")
    try:  # positive, as in a plan: with no friction three contacts never close
        check_mu(mu)
    except InputError as error:
        raise InputError(f"{path}: {error}") from None
    com = np.array(fields.vector(fields.field(document, "center_of_mass"), 3, "'center_of_mass'"))
    contacts = fields.objects(fields.field(document, "contacts"), "'contacts'")
    if len(contacts) > MAX_CONTACTS:
        raise InputError(
            f"{path}: 'contacts' has {len(contacts)} contacts; at most {MAX_CONTACTS} "
            "(the closure test's 6-D hull grows too fast beyond)"
        )
    points = _rows(fields, contacts, "point")
    normals = _rows(fields, contacts, "normal")
    for k, normal in enumerate(normals.tolist()):  # as reach and forces read a plan's
        check_unit_normal(normal, f"{path}: contacts[{k}].normal")
    if document.get("torque_scale") is not None:
        rho = fields.number(document["torque_scale"], "'torque_scale'")
        return GraspToCheck(mu, com, points, normals, rho)
    if not (len(points) and np.isfinite(points).all() and np.isfinite(com).all()):
        return GraspToCheck(mu, com, points, normals, 1.0)  # the closure test says what is wrong
    rho = float(np.linalg.norm(points - com, axis=1).max())
    if not (np.isfinite(rho) and rho > 0):
        raise InputError(
            f"{path}: no torque_scale given and rho, the largest distance from the centre of "
            f"mass to a contact, is {rho:g}"
        )
    return GraspToCheck(mu, com, points, normals, rho)


def _from_plan(plan: Plan, index: int) -> GraspToCheck | NoGrasp:
    """A plan's grasp ``index`` with the plan's μ, centre of mass and recorded ρ and ε."""
    mu = plan.require("mu")
    com = plan.require("center_of_mass")
    if not plan.grasps and index == 0:
        return NoGrasp(plan.reason)
    grasp = plan.grasp(index)
    for key, value in (("torque_scale", grasp.torque_scale), ("epsilon", grasp.epsilon)):
        if value is None:
            raise InputError(f"{plan.name}: missing key {key!r} (grasps[{index}])")
    return GraspToCheck(mu, com, grasp.points, grasp.normals, grasp.torque_scale, grasp.epsilon)


def _rows(fields: JsonFields, contacts: list[dict], key: str) -> np.ndarray:
    """The (k, 3) array of every contact's ``key`` (point or normal)."""
    rows = [
        fields.vector(fields.field(c, key), 3, f"contacts[{k}].{key}")
        for k, c in enumerate(contacts)
    ]
    return np.array(rows, dtype=float).reshape(-1, 3)
