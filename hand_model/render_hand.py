"""Render the hand in its Fig. 1a pose to ``docs/hand.png``: ``python hand_model/render_hand.py``.

Headless: PyBullet in DIRECT mode with its TinyRenderer (no GPU, no display).
The palm lies horizontally with the digits pointing up, seen from the side of
finger 1, so the thumb (right) opposes the two fingers (left).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
URDF = HERE / "urdf" / "fc_hand.urdf"
POSES = HERE / "urdf" / "fc_hand_poses.json"
DEFAULT_OUT = HERE.parent / "docs" / "hand.png"


def render(out: Path, pose: str = "fig1a", width: int = 800, height: int = 600) -> Path:
    """Write a PNG of the hand in the named pose and return its path."""
    import pybullet as p
    from PIL import Image

    values = json.loads(POSES.read_text())["poses"][pose]
    client = p.connect(p.DIRECT)
    try:
        body = p.loadURDF(str(URDF), useFixedBase=True, physicsClientId=client)
        for index in range(p.getNumJoints(body, physicsClientId=client)):
            name = p.getJointInfo(body, index, physicsClientId=client)[1].decode()
            if name in values:
                p.resetJointState(body, index, values[name], physicsClientId=client)
        view = p.computeViewMatrix(
            cameraEyePosition=[0.10, 0.30, 0.16],
            cameraTargetPosition=[0.0, 0.0, 0.05],
            cameraUpVector=[0, 0, 1],
        )
        projection = p.computeProjectionMatrixFOV(
            fov=40, aspect=width / height, nearVal=0.01, farVal=2.0
        )
        _, _, rgba, _, _ = p.getCameraImage(
            width,
            height,
            viewMatrix=view,
            projectionMatrix=projection,
            renderer=p.ER_TINY_RENDERER,
            lightDirection=[0.5, 1.0, 2.0],
            shadow=0,
            physicsClientId=client,
        )
    finally:
        p.disconnect(client)
    image = np.reshape(np.asarray(rgba, dtype=np.uint8), (height, width, 4))[:, :, :3]
    out.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(image).save(out)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    parser.add_argument("--pose", default="fig1a")
    args = parser.parse_args()
    print(f"wrote {render(args.out, args.pose)}")


if __name__ == "__main__":
    main()
