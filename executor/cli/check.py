"""``fcgrasp check GRASP.json``: ε and the force-closure flag of given contacts.

Input: ``{"mu", "center_of_mass", "contacts": [{"point", "normal"}], "torque_scale"?}``
with inward unit normals (length 1 within 1e-3, as reach and forces read a plan's),
metres. Any number of contacts: the closure test is not the hand's, so a
four-finger grasp is tested as well (two contacts are never force-closure).
Without ``torque_scale`` ρ is the largest distance
from the centre of mass to a contact point. A plan (``fcgrasp plan --json``) is
taken too: its grasp ``--grasp K`` (default 0) with the plan's μ, centre of mass
and ρ, so the planner's verdict can be checked again from its file. Every
contact of the plan must lie on its face of the plan's mesh (``object.source``
at ``object.scale``), as ``fcgrasp reach`` checks it: exit 2 otherwise, or when
the mesh cannot be read. A grasp file names no mesh: its contacts are tested as
given, on whatever object they are meant to be. Exit 0 when force-closure, 1
when not, or when the plan has no grasp (``--grasp 0``, with the plan's
reason), as ``fcgrasp reach`` and ``fcgrasp forces`` answer.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from executor.cli.common import check_plan_mesh, read_json
from executor.cli.output import print_json
from executor.json_fields import JsonFields
from executor.plan_file import (
    check_unit_normal,
    grasp_at,
    grasp_contacts,
    no_grasp_reason,
    planned_grasps,
)
from fcgrasp.errors import InputError


@dataclass(frozen=True)
class GraspToCheck:
    """What the closure test takes, and the ε a plan file recorded for it (None otherwise)."""

    mu: float
    center_of_mass: np.ndarray
    points: np.ndarray
    normals: np.ndarray
    torque_scale: float
    planned_epsilon: float | None = None


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "check", help="test given contacts for force closure", description=__doc__
    )
    parser.add_argument(
        "grasp", type=Path, help="JSON file with mu, center_of_mass, contacts; or a plan"
    )
    parser.add_argument("--grasp", dest="index", type=int, default=0, metavar="K",
                        help="with a plan: which of its grasps (0: the best)")  # fmt: skip
    parser.add_argument("--cone-edges", type=int, default=8, help="friction cone edges m")
    parser.add_argument("--json", action="store_true", help="print JSON (schema 1)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from fcgrasp.closure import check_force_closure

    grasp = read_grasp(args.grasp, args.index)
    if isinstance(grasp, NoGrasp):
        if args.json:
            print_json({"force_closure": False, "reason": grasp.reason})
        else:
            print(f"no grasp: {grasp.reason}")
        return 1
    result = check_force_closure(
        grasp.points, grasp.normals, grasp.mu, grasp.center_of_mass, grasp.torque_scale,
        args.cone_edges,
    )  # fmt: skip
    if args.json:
        document = result.as_dict()
        if grasp.planned_epsilon is not None:  # a plan's grasp: what the plan recorded
            document["planned_epsilon"] = grasp.planned_epsilon
        print_json(document)
    else:
        verdict = "force-closure" if result.force_closure else "not force-closure"
        planned = (
            "" if grasp.planned_epsilon is None else f"; the plan says {grasp.planned_epsilon:.6g}"
        )
        print(
            f"{verdict}: epsilon = {result.epsilon:.6g} "
            f"(m = {result.cone_edges} cone edges, rho = {result.torque_scale:.6g} m{planned})"
        )
    return 0 if result.force_closure else 1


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
        grasp = _from_plan(document, fields, index)
        check_plan_mesh(document, path, fields)
        return grasp
    fields.schema(document, required=False)
    mu = fields.number(fields.field(document, "mu"), "'mu'")
    com = np.array(fields.vector(fields.field(document, "center_of_mass"), 3, "'center_of_mass'"))
    contacts = fields.objects(fields.field(document, "contacts"), "'contacts'")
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


def _from_plan(document: dict, fields: JsonFields, index: int) -> GraspToCheck | NoGrasp:
    """A plan's grasp ``index`` with the plan's μ, centre of mass and recorded ρ and ε."""
    fields.schema(document)
    mu = fields.number(fields.field(document, "mu"), "'mu'")
    obj = fields.field(document, "object")
    com = fields.vector(fields.field(obj, "center_of_mass", "object"), 3, "object.center_of_mass")
    grasps = planned_grasps(document, fields)
    if not grasps and index == 0:
        return NoGrasp(no_grasp_reason(document))
    grasp = grasp_at(grasps, index, fields)
    key = f"grasps[{index}]"
    contacts = grasp_contacts(fields, grasp, key)
    closure = fields.field(grasp, "closure", key)
    rho = fields.number(fields.field(closure, "torque_scale", f"{key}.closure"), "torque_scale")
    epsilon = fields.number(fields.field(grasp, "epsilon", key), f"{key}.epsilon")
    points, normals = np.array(contacts.points), np.array(contacts.normals)
    return GraspToCheck(mu, np.array(com), points, normals, rho, epsilon)


def _rows(fields: JsonFields, contacts: list[dict], key: str) -> np.ndarray:
    """The (k, 3) array of every contact's ``key`` (point or normal)."""
    rows = [
        fields.vector(fields.field(c, key), 3, f"contacts[{k}].{key}")
        for k, c in enumerate(contacts)
    ]
    return np.array(rows, dtype=float).reshape(-1, 3)
