"""``fcgrasp plan MESH --mu MU``: the face sets that allow force closure and the verified grasps.

Exit 0 with a grasp; 1 when no set of faces allows one (the reason is printed).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from executor.cli.common import add_mesh_arguments, load_mesh_argument
from executor.cli.output import format_table, print_json


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser("plan", help="plan a force-closure grasp", description=__doc__)
    add_mesh_arguments(parser)
    parser.add_argument("--mu", type=float, required=True, help="friction coefficient")
    parser.add_argument(
        "--support-face",
        nargs="+",
        default=["auto"],
        metavar="auto|none|ID",
        help="faces resting on the table (auto: those at z = min z)",
    )
    parser.add_argument("--top", type=int, default=1, metavar="K", help="K best verified grasps")
    parser.add_argument(
        "--security-distance",
        type=float,
        default=None,
        metavar="M",
        help="distance (m) kept between a contact and its face's border (default 0.005)",
    )
    parser.add_argument(
        "--tip-radius",
        type=float,
        default=0.0,
        metavar="M",
        help="fingertip radius r (m): no contact whose fingertip sphere would meet the table, "
        "r (1 - n.z) above it for a face of outward normal n (default 0; fcgrasp run passes "
        "the hand's)",
    )
    parser.add_argument("--cone-edges", type=int, default=8, help="friction cone edges m")
    parser.add_argument(
        "--figures",
        type=Path,
        default=None,
        metavar="DIR",
        help="write PNGs into DIR (created with its parents)",
    )
    parser.add_argument("--json", action="store_true", help="print JSON (schema 1)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from fcgrasp.errors import InputError
    from fcgrasp.planner import DEFAULT_SECURITY_DISTANCE, plan
    from fcgrasp.report import plan_document

    polyhedron = _with_support_faces(load_mesh_argument(args), args.support_face)
    if args.top < 1:
        raise InputError(f"--top must be at least 1, got {args.top}")
    security = (
        DEFAULT_SECURITY_DISTANCE if args.security_distance is None else args.security_distance
    )
    result = plan(
        polyhedron,
        args.mu,
        top_k=args.top,
        security_distance=security,
        cone_edges=args.cone_edges,
        tip_radius=args.tip_radius,
    )
    document = plan_document(result, scale=args.scale)
    if args.figures is not None:
        from fcgrasp.figures import write_figures

        write_figures(result, args.figures)
    if args.json:
        print_json(document)
    else:
        _print_summary(document)
    if result.reason:
        if not args.json:
            print(f"no grasp: {result.reason}")
        return 1
    return 0


def _with_support_faces(polyhedron, words: list[str]):
    """Apply --support-face: auto (as loaded), none, or explicit face ids."""
    from fcgrasp.errors import InputError

    if words == ["auto"]:
        return polyhedron
    if words == ["none"]:
        return polyhedron.with_support_faces(())
    try:
        return polyhedron.with_support_faces([int(word) for word in words])
    except ValueError:
        raise InputError(
            f"--support-face takes auto, none or face ids, got {' '.join(words)}"
        ) from None


def _print_summary(document: dict) -> None:
    """The face sets as a table, then each grasp's contacts."""
    rows = [
        (
            *s["faces"],
            s["type"],
            s["stage"],
            "" if s["quality"] is None else f"{s['quality']['Q']:.4f}",
        )
        for s in document["face_sets"]
    ]
    print(
        f"{document['object']['source']}: mu = {document['mu']}, "
        f"{len(rows)} sets pass the orientation test of §3.1"
    )
    print(format_table(["finger 1", "finger 2", "thumb", "type", "stage", "Q"], rows))
    for rank, grasp in enumerate(document.get("grasps", [])):  # from 0, as in the JSON
        print(
            f"\ngrasp {rank}: faces {grasp['faces']} ({grasp['type']}), Q = {grasp['Q']:.4f}, "
            f"epsilon = {grasp['epsilon']:.4g}, force-closure: {grasp['force_closure']}"
        )
        contact_rows = [
            (c["finger"], c["face"], c["point"], c["normal"]) for c in grasp["contacts"]
        ]
        print(format_table(["finger", "face", "point (m)", "inward normal"], contact_rows))
