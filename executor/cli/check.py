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
from pathlib import Path

from executor.cli.output import print_json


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
    from executor.plans.grasp_file import NoGrasp, read_grasp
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
