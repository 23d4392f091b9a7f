"""What a simulation leaves behind: JSON-lines step states, PyBullet's state logs, a picture."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from executor.json_output import to_jsonable


class StepLog:
    """Per-step states as JSON lines, one line every ``every`` steps (no file: does nothing)."""

    def __init__(self, path: Path | None, every: int = 10) -> None:
        self.every = max(1, int(every))
        self._file = None if path is None else open(path, "w")  # noqa: SIM115

    def due(self, step: int) -> bool:
        """True when step ``step`` is to be written."""
        return self._file is not None and step % self.every == 0

    def write(self, record: dict) -> None:
        """Append one state (flat: NumPy arrays and numbers, rounded to 1e-9)."""
        if self._file is not None:
            self._file.write(_ENCODER.encode(_rounded_record(record)) + "\n")

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None


_ENCODER = json.JSONEncoder(separators=(",", ":"))
"""``json.dumps(..., separators=(",", ":"))``'s encoder, made once (dumps makes one a call)."""


def _rounded_record(record: dict) -> dict:
    """Every value of a state as :func:`_rounded` makes it, the float arrays rounded together
    in one NumPy call: the same numbers (the rounding is element by element), at the cost of
    one rounding a line instead of one an array (np.round of a small array is ~10 µs)."""
    arrays = [v for v in record.values() if isinstance(v, np.ndarray) and v.dtype == np.float64]
    if not arrays:
        return {key: _rounded(value) for key, value in record.items()}
    rounded = np.round(np.concatenate([a.ravel() for a in arrays]), 9) + 0.0  # no "-0.0"
    flat, offset = {}, 0
    for key, value in record.items():
        if isinstance(value, np.ndarray) and value.dtype == np.float64:
            flat[key] = rounded[offset : offset + value.size].reshape(value.shape).tolist()
            offset += value.size
        else:
            flat[key] = _rounded(value)
    return flat


def _rounded(value):
    """A log value as JSON: arrays via one NumPy rounding (not element by element)."""
    if isinstance(value, np.ndarray):
        return (np.round(value, 9) + 0.0).tolist()  # + 0.0: no "-0.0"
    if isinstance(value, float | np.floating):
        return round(float(value), 12) + 0.0
    return to_jsonable(value)


def start_state_logs(client: int, out_dir: Path, bodies: list[int]) -> list[int]:
    """PyBullet's own binary logs: generic-robot states and contact points of the bodies."""
    import pybullet as p

    return [
        p.startStateLogging(
            p.STATE_LOGGING_GENERIC_ROBOT,
            str(out_dir / "pybullet_robot.bin"),
            objectUniqueIds=bodies,
            physicsClientId=client,
        ),
        p.startStateLogging(
            p.STATE_LOGGING_CONTACT_POINTS,
            str(out_dir / "pybullet_contacts.bin"),
            bodyUniqueIdA=bodies[0],
            physicsClientId=client,
        ),
    ]


def stop_state_logs(client: int, ids: list[int]) -> None:
    import pybullet as p

    for log_id in ids:
        p.stopStateLogging(log_id, physicsClientId=client)


def render_picture(
    client: int, path: Path, target: np.ndarray, width: int = 640, height: int = 480
) -> Path:
    """A TinyRenderer PNG (headless, CPU) looking at ``target`` from the side and above."""
    target = np.asarray(target, dtype=float)
    return capture_png(
        client,
        path,
        eye=target + np.array([0.26, -0.36, 0.20]),
        target=target,
        fov=45,
        far=3.0,
        light=(0.4, -0.6, 2.0),
        width=width,
        height=height,
    )


def capture_png(
    client: int, path: Path, eye, target, fov: float, far: float, light, width: int, height: int
) -> Path:
    """Save what a camera at ``eye`` looking at ``target`` sees (TinyRenderer, z up)."""
    import pybullet as p
    from PIL import Image

    view = p.computeViewMatrix(
        cameraEyePosition=np.asarray(eye, dtype=float).tolist(),
        cameraTargetPosition=np.asarray(target, dtype=float).tolist(),
        cameraUpVector=[0, 0, 1],
    )
    projection = p.computeProjectionMatrixFOV(
        fov=fov, aspect=width / height, nearVal=0.01, farVal=far
    )
    _, _, rgba, _, _ = p.getCameraImage(
        width,
        height,
        viewMatrix=view,
        projectionMatrix=projection,
        renderer=p.ER_TINY_RENDERER,
        lightDirection=list(light),
        shadow=0,
        physicsClientId=client,
    )
    image = np.reshape(np.asarray(rgba, dtype=np.uint8), (height, width, 4))[:, :, :3]
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(image).save(path)
    return path
