"""fcgrasp: heuristic three-finger force-closure grasps on polyhedral objects.

The planner implements Roa-style face selection and contact construction from
"Heuristic approach to construct 3-finger force-closure grasps for polyhedral
objects" (IFAC 2003); every grasp is verified by :mod:`fcgrasp.closure`.

    polyhedron = load_polyhedron("scenarios/objects/cube.stl")
    result = plan(polyhedron, mu=0.5)        # a Plan: ranked face sets and Grasps

The public names (docs/api.md) are imported when first used, so ``import fcgrasp``
stays cheap (no trimesh, shapely or scipy until a mesh is loaded).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from fcgrasp.errors import FcgraspError, FcgraspWarning, InputError, MeshError
from fcgrasp.lazy import lazy_exports

if TYPE_CHECKING:
    from fcgrasp.closure import ClosureResult, check_force_closure
    from fcgrasp.loading import load_polyhedron, polyhedron_from_arrays
    from fcgrasp.planner import Grasp, Plan, plan
    from fcgrasp.polyhedron import Polyhedron
    from fcgrasp.report import plan_document

_LAZY = {
    "load_polyhedron": "fcgrasp.loading",
    "polyhedron_from_arrays": "fcgrasp.loading",
    "Polyhedron": "fcgrasp.polyhedron",
    "plan": "fcgrasp.planner",
    "Plan": "fcgrasp.planner",
    "Grasp": "fcgrasp.planner",
    "check_force_closure": "fcgrasp.closure",
    "ClosureResult": "fcgrasp.closure",
    "plan_document": "fcgrasp.report",
}

__all__ = [
    "ClosureResult",
    "FcgraspError",
    "FcgraspWarning",
    "Grasp",
    "InputError",
    "MeshError",
    "Plan",
    "Polyhedron",
    "check_force_closure",
    "load_polyhedron",
    "plan",
    "plan_document",
    "polyhedron_from_arrays",
]


__getattr__, __dir__ = lazy_exports(__name__, _LAZY)
