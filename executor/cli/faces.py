"""``fcgrasp faces MESH``: the planar faces of a mesh, as a table or JSON."""

from __future__ import annotations

import argparse

from executor.cli.common import add_mesh_arguments, load_mesh_argument
from executor.cli.output import format_table, print_json


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "faces", help="list the planar faces of a mesh", description=__doc__
    )
    add_mesh_arguments(parser)
    parser.add_argument("--json", action="store_true", help="print JSON (schema 1)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    polyhedron = load_mesh_argument(args)
    if args.json:
        print_json(
            {
                "source": polyhedron.source,
                "faces": [
                    {
                        "id": face.id,
                        "normal": face.normal,
                        "centroid": face.centroid,
                        "area": face.area,
                        "vertices": face.vertices,
                        "holes": list(face.holes),
                    }
                    for face in polyhedron.faces
                ],
                "center_of_mass": polyhedron.center_of_mass,
                "volume": polyhedron.volume,
                "support_faces": list(polyhedron.support_faces),
            }
        )
        return 0
    rows = [
        (
            f.id,
            f.normal,
            f.centroid,
            f.area,
            len(f.vertices),
            "yes" if f.id in polyhedron.support_faces else "",
        )
        for f in polyhedron.faces
    ]
    print(
        f"{polyhedron.source}: {len(polyhedron.faces)} faces, volume {polyhedron.volume:.6g} m^3, "
        f"centre of mass {polyhedron.center_of_mass.round(6).tolist()}"
    )
    print(
        format_table(
            ["id", "inward normal", "centroid (m)", "area (m^2)", "vertices", "support"], rows
        )
    )
    return 0
