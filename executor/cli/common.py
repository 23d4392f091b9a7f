"""Arguments and input readers shared by several subcommands."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import TYPE_CHECKING

from executor.json_fields import JsonFields
from fcgrasp.errors import InputError

if TYPE_CHECKING:  # importing the model pulls in trimesh; building the parser must stay cheap
    from fcgrasp.polyhedron import Polyhedron


def add_mesh_arguments(parser: argparse.ArgumentParser) -> None:
    """MESH, --scale and --angle-tolerance."""
    parser.add_argument("mesh", type=Path, help="mesh file (STL, OBJ, PLY or OFF)")
    parser.add_argument(
        "--scale", type=float, default=1.0, help="factor from the mesh's units to metres"
    )
    parser.add_argument(
        "--angle-tolerance",
        type=float,
        default=None,
        metavar="DEG",
        help="coplanarity tolerance in degrees for grouping triangles into faces",
    )


def load_mesh_argument(args: argparse.Namespace) -> Polyhedron:
    """The polyhedron named by the mesh arguments."""
    import numpy as np

    from fcgrasp.faces import DEFAULT_ANGLE_TOLERANCE
    from fcgrasp.loading import load_polyhedron

    degrees = args.angle_tolerance
    if degrees is not None and not (np.isfinite(degrees) and 0 <= degrees < 90):
        raise InputError(f"--angle-tolerance must be in [0, 90) degrees, got {degrees}")
    tolerance = DEFAULT_ANGLE_TOLERANCE if degrees is None else np.radians(degrees)
    return load_polyhedron(args.mesh, scale=args.scale, angle_tolerance=tolerance)


def read_json(path: Path) -> dict:
    """A JSON object from a file, or :class:`InputError` saying what is wrong."""
    try:
        document = json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise InputError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(f"{path}: cannot read ({error})") from None
    except json.JSONDecodeError as error:
        # Python's msg reads on into ": line L column C" ("Unterminated string starting at")
        where = f"line {error.lineno} column {error.colno}"
        raise InputError(f"{path}: not valid JSON ({error.msg}: {where})") from None
    if not isinstance(document, dict):
        raise InputError(f"{path}: expected a JSON object")
    return document


def read_plan(path: Path) -> tuple[dict, JsonFields]:
    """A plan document (``fcgrasp plan --json``, schema 1) and its field reader."""
    document = read_json(path)
    fields = JsonFields(path)
    fields.schema(document)
    return document, fields


def check_plan_mesh(document: dict, path: Path, fields: JsonFields) -> None:
    """:class:`InputError` (or MeshError) unless the contacts of the plan read from ``path``
    lie on its mesh, found and loaded as ``fcgrasp reach`` does (a relative
    ``object.source`` that does not exist as given is looked for beside the plan file)."""
    from executor.plan_mesh import check_plan_on_mesh
    from executor.reach import parse_plan

    check_plan_on_mesh(parse_plan(document, base=Path(path).parent, fields=fields))
