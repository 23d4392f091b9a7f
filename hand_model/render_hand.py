"""Render the hand in its Fig. 1a pose to ``docs/hand.png``: ``python hand_model/render_hand.py``.

Headless: PyBullet in DIRECT mode with its TinyRenderer (no GPU, no display).
The palm lies horizontally with the digits pointing up, seen from the side of
finger 1, so the thumb (right) opposes the two fingers (left).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

HERE = Path(__file__).resolve().parent
URDF = HERE / "urdf" / "fc_hand.urdf"
POSES = HERE / "urdf" / "fc_hand_poses.json"
DEFAULT_OUT = HERE.parent / "docs" / "hand.png"


def render(out: Path, pose: str = "fig1a", width: int = 800, height: int = 600) -> Path:
    """Write a PNG of the hand in the named pose and return its path."""
    import pybullet as p

    from executor.sim.log import capture_png

    values = json.loads(POSES.read_text())["poses"][pose]
    client = p.connect(p.DIRECT)
    try:
        body = p.loadURDF(str(URDF), useFixedBase=True, physicsClientId=client)
        for index in range(p.getNumJoints(body, physicsClientId=client)):
            name = p.getJointInfo(body, index, physicsClientId=client)[1].decode()
            if name in values:
                p.resetJointState(body, index, values[name], physicsClientId=client)
        capture_png(
            client,
            out,
            eye=(0.10, 0.30, 0.16),
            target=(0.0, 0.0, 0.05),
            fov=40,
            far=2.0,
            light=(0.5, 1.0, 2.0),
            width=width,
            height=height,
        )
    finally:
        p.disconnect(client)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    parser.add_argument("--pose", default="fig1a")
    args = parser.parse_args()
    print(f"wrote {render(args.out, args.pose)}")


if __name__ == "__main__":
    main()
