"""``fcgrasp check GRASP.json``: ε and the force-closure flag of given contacts.

Input: ``{"mu", "center_of_mass", "contacts": [{"point", "normal"}], "torque_scale"?}``
with inward normals, metres. Without ``torque_scale`` ρ is the largest distance
from the centre of mass to a contact point. Exit 0 when force-closure, 1 when not.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from executor.cli.common import read_json
from executor.cli.output import print_json
from executor.json_fields import JsonFields
from fcgrasp.errors import InputError


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "check", help="test given contacts for force closure", description=__doc__
    )
    parser.add_argument("grasp", type=Path, help="JSON file with mu, center_of_mass, contacts")
    parser.add_argument("--cone-edges", type=int, default=8, help="friction cone edges m")
    parser.add_argument("--json", action="store_true", help="print JSON (schema 1)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from fcgrasp.closure import check_force_closure

    mu, com, points, normals, scale = read_grasp(args.grasp)
    result = check_force_closure(points, normals, mu, com, scale, args.cone_edges)
    if args.json:
        print_json(result.as_dict())
    else:
        verdict = "force-closure" if result.force_closure else "not force-closure"
        print(
            f"{verdict}: epsilon = {result.epsilon:.6g} "
            f"(m = {result.cone_edges} cone edges, rho = {result.torque_scale:.6g} m)"
        )
    return 0 if result.force_closure else 1


def read_grasp(path: Path) -> tuple[float, np.ndarray, np.ndarray, np.ndarray, float]:
    """μ, centre of mass, contact points, normals and ρ of a grasp file (typed, or InputError)."""
    document = read_json(path)
    fields = JsonFields(path)
    fields.schema(document, required=False)
    mu = fields.number(fields.field(document, "mu"), "'mu'")
    com = np.array(fields.vector(fields.field(document, "center_of_mass"), 3, "'center_of_mass'"))
    contacts = fields.objects(fields.field(document, "contacts"), "'contacts'")
    points = _rows(fields, contacts, "point")
    normals = _rows(fields, contacts, "normal")
    if document.get("torque_scale") is not None:
        return mu, com, points, normals, fields.number(document["torque_scale"], "'torque_scale'")
    if not (len(points) and np.isfinite(points).all() and np.isfinite(com).all()):
        return mu, com, points, normals, 1.0  # check_force_closure says what is wrong
    rho = float(np.linalg.norm(points - com, axis=1).max())
    if not (np.isfinite(rho) and rho > 0):
        raise InputError(
            f"{path}: no torque_scale given and rho, the largest distance from the centre of "
            f"mass to a contact, is {rho:g}"
        )
    return mu, com, points, normals, rho


def _rows(fields: JsonFields, contacts: list[dict], key: str) -> np.ndarray:
    """The (k, 3) array of every contact's ``key`` (point or normal)."""
    rows = [
        fields.vector(fields.field(c, key), 3, f"contacts[{k}].{key}")
        for k, c in enumerate(contacts)
    ]
    return np.array(rows, dtype=float).reshape(-1, 3)
