"""The mesh arguments shared by ``fcgrasp faces`` and ``fcgrasp plan``."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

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
