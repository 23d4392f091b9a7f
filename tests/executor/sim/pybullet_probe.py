"""An object alone in PyBullet and a tiny probe sphere: distances as Bullet sees them."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import trimesh

from executor.native_output import redirected_output
from executor.sim.object_body import create_object_body, mass_properties

PROBE_RADIUS = 1e-4
"""m: the probe sphere; Bullet's distances to it are the true ones less this."""


@contextmanager
def probed(
    mesh: trimesh.Trimesh, cache_dir: Path, convex_parts: tuple[np.ndarray, ...] = ()
) -> Iterator[tuple[Callable, str]]:
    """(distance from the object to a point as Bullet computes it, the collision shape's kind)."""
    with redirected_output(Path("/dev/null")):
        import pybullet as p
    client = p.connect(p.DIRECT)
    try:
        body, shape = create_object_body(
            client, mesh, mass_properties(mesh, 0.1), 0.5, np.eye(4), cache_dir, convex_parts
        )
        sphere = p.createCollisionShape(p.GEOM_SPHERE, radius=PROBE_RADIUS, physicsClientId=client)
        probe = p.createMultiBody(0, sphere, physicsClientId=client)

        def distance(point) -> float:
            p.resetBasePositionAndOrientation(
                probe, list(map(float, point)), [0, 0, 0, 1], physicsClientId=client
            )
            closest = p.getClosestPoints(body, probe, 0.1, physicsClientId=client)
            return min(c[8] for c in closest)

        yield distance, shape
    finally:
        p.disconnect(client)
