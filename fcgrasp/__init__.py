"""fcgrasp: heuristic three-finger force-closure grasps on polyhedral objects.

The planner implements Roa-style face selection and contact construction from
"Heuristic approach to construct 3-finger force-closure grasps for polyhedral
objects" (IFAC 2003); every grasp is verified by :mod:`fcgrasp.closure`.
"""

from fcgrasp.errors import FcgraspError, FcgraspWarning, InputError, MeshError

__all__ = ["FcgraspError", "FcgraspWarning", "InputError", "MeshError"]
