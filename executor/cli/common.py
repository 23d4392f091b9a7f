"""The mesh arguments shared by ``fcgrasp faces`` and ``fcgrasp plan``."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from fcgrasp.errors import InputError

if TYPE_CHECKING:  # importing the model pulls in trimesh; building the parser must stay cheap
    from fcgrasp.polyhedron import Polyhedron


def add_mesh_arguments(parser: argparse.ArgumentParser) -> None:
    """MESH, --scale, --angle-tolerance, --patch-angle and --patch-distance."""
    parser.add_argument(
        "mesh", type=Path, help="mesh file (STL, OBJ, PLY or OFF) or an object URDF"
    )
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
    parser.add_argument(
        "--patch-angle",
        type=float,
        default=None,
        metavar="DEG",
        help="merge faces into planar patches whose normals stay within DEG of the patch's "
        "(default: 10 for a mesh of more than 64 faces, else 0: exact faces)",
    )
    parser.add_argument(
        "--patch-distance",
        type=float,
        default=None,
        metavar="M",
        help="how far (m) a patch's corners may lie off its plane (default: 1%% of the size)",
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
    patch = args.patch_angle
    if patch is not None and not (np.isfinite(patch) and 0 <= patch < 45):
        raise InputError(f"--patch-angle must be in [0, 45) degrees, got {patch}")
    return load_polyhedron(
        args.mesh,
        scale=args.scale,
        angle_tolerance=tolerance,
        patch_angle=None if patch is None else np.radians(patch),
        patch_distance=args.patch_distance,
    )
