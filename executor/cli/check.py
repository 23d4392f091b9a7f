"""``fcgrasp check GRASP.json``: ε and the force-closure flag of given contacts.

Input: ``{"mu", "center_of_mass", "contacts": [{"point", "normal"}], "torque_scale"?}``
with inward normals, metres. Without ``torque_scale`` ρ is the largest distance
from the centre of mass to a contact point. Exit 0 when force-closure, 1 when not.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from executor.cli.common import read_json
from executor.cli.output import print_json


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "check", help="test given contacts for force closure", description=__doc__
    )
    parser.add_argument("grasp", type=Path, help="JSON file with mu, center_of_mass, contacts")
    parser.add_argument("--cone-edges", type=int, default=8, help="friction cone edges m")
    parser.add_argument("--json", action="store_true", help="print JSON (schema 1)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from fcgrasp.closure import check_force_closure
    from fcgrasp.errors import InputError

    document = read_json(args.grasp)
    try:
        mu = float(document["mu"])
        com = np.array(document["center_of_mass"], dtype=float)
        contacts = document["contacts"]
        points = np.array([c["point"] for c in contacts], dtype=float)
        normals = np.array([c["normal"] for c in contacts], dtype=float)
        scale = document.get("torque_scale")
        scale = None if scale is None else float(scale)
    except KeyError as error:
        raise InputError(f"{args.grasp}: missing key {error.args[0]!r}") from None
    except (TypeError, ValueError) as error:
        raise InputError(f"{args.grasp}: malformed value ({error})") from None
    if scale is None:
        # Malformed shapes get the default 1.0 here; check_force_closure then rejects them.
        well_formed = points.ndim == 2 and points.shape[1:] == (3,) and com.shape == (3,)
        scale = float(np.linalg.norm(points - com, axis=1).max()) if well_formed else 1.0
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
