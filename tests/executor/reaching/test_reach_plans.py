"""Hand-made plans in the planner's JSON format, for the reach and IK tests and the benchmark.

The planner is not there yet, so these grasps are chosen by hand the way it
would choose them: three contacts on contactable faces (never a support face),
the thumb (finger 3) on the face that opposes the fingers' faces, points in the
object frame, inward normals. Fingers 1 and 2 are labelled so that the palm is
on the side away from the table: (c2 - c1) x (c3 - c1) points up.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

OBJECTS = Path(__file__).resolve().parents[3] / "scenarios" / "objects"

S3 = np.sqrt(3.0)

# object file -> list of (points for fingers 1, 2, 3; inward normals for fingers 1, 2, 3)
GRASPS: dict[str, list[tuple[list, list]]] = {
    "cube.stl": [
        # fingers side by side on +x, thumb on -x
        (
            [[0.025, -0.012, 0.03], [0.025, 0.012, 0.03], [-0.025, 0.0, 0.03]],
            [[-1, 0, 0], [-1, 0, 0], [1, 0, 0]],
        ),
        # three faces: finger 1 on -y, finger 2 on +x, thumb on -x
        (
            [[0.01, -0.025, 0.03], [0.025, 0.01, 0.03], [-0.025, 0.0, 0.03]],
            [[0, 1, 0], [-1, 0, 0], [1, 0, 0]],
        ),
    ],
    "box.obj": [
        # across the 6 cm width: fingers on +y, thumb on -y
        (
            [[0.015, 0.03, 0.02], [-0.015, 0.03, 0.02], [0.0, -0.03, 0.02]],
            [[0, -1, 0], [0, -1, 0], [0, 1, 0]],
        ),
    ],
    "triangular_prism.ply": [
        # thumb on face 0 (y = -0.02), finger 1 on face 1, finger 2 on face 2
        (
            [[S3 / 100, 0.01, 0.03], [-S3 / 100, 0.01, 0.03], [0.0, -0.02, 0.03]],
            [[-S3 / 2, -0.5, 0], [S3 / 2, -0.5, 0], [0, 1, 0]],
        ),
    ],
    "wedge.off": [
        # across the two triangular sides: fingers on y = +0.03, thumb on y = -0.03
        (
            [[0.038, 0.03, 0.012], [0.012, 0.03, 0.014], [0.025, -0.03, 0.014]],
            [[0, -1, 0], [0, -1, 0], [0, 1, 0]],
        ),
    ],
    "l_extrusion.obj": [
        # across the 3 cm arm: thumb on x = 0, fingers on x = 0.03
        (
            [[0.03, 0.042, 0.02], [0.03, 0.068, 0.02], [0.0, 0.055, 0.02]],
            [[-1, 0, 0], [-1, 0, 0], [1, 0, 0]],
        ),
    ],
}


def plan_document(mesh: str | Path, grasps: list[tuple[list, list]], scale: float = 1.0) -> dict:
    """A planner-style JSON document with the given grasps in rank order."""
    entries = []
    for points, normals in grasps:
        contacts = [
            {
                "finger": f + 1,
                "point": list(map(float, p)),
                "normal": list(map(float, np.asarray(n) / np.linalg.norm(n))),
            }
            for f, (p, n) in enumerate(zip(points, normals, strict=True))
        ]
        entries.append(
            {"faces": [0, 1, 2], "thumb": 2, "contacts": contacts, "force_closure": True}
        )
    return {
        "schema": 1,
        "object": {"source": str(mesh), "scale": scale},
        "mu": 0.5,
        "grasp": entries[0] if entries else None,
        "grasps": entries,
    }


def write_plan(directory: Path, name: str, document: dict) -> Path:
    path = Path(directory) / name
    path.write_text(json.dumps(document))
    return path


def test_hand_made_plans_label_fingers_with_the_palm_above_the_table():
    """The convention the helper promises: (c2 - c1) x (c3 - c1) points up (radius 10 mm)."""
    for grasps in GRASPS.values():
        for points, normals in grasps:
            n = np.asarray(normals, dtype=float)
            c = np.asarray(points) - 0.01 * n / np.linalg.norm(n, axis=1, keepdims=True)
            assert np.cross(c[1] - c[0], c[2] - c[0])[2] > 0
