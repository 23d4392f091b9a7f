"""The three-finger hand as a Pinocchio model with a free-flyer root.

The wrist pose is part of every grasp solution, so the palm hangs from a
free-flyer joint: ``q = [x, y, z, qx, qy, qz, qw, f1_abd, f1_prox, f1_dist,
f2_..., th_...]`` (Pinocchio's order), ``nv = 6 + 9``. The wrist pose is the
pose of the ``palm`` frame: the centre of the palm's grasping face, z along the
palm normal (the side the digits stand on), x from the thumb to the fingers,
finger 1 on +y.

Fingertip frames ``f1_tip``, ``f2_tip``, ``th_tip`` sit at the fingertip-sphere
centres; their +x axis is the pad direction (the palmar normal of the distal
phalanx). Fingers are 1 and 2, the thumb is 3 (DESIGN.md).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import pinocchio as pin

from executor.native_output import captured_stderr, write_stderr
from executor.plans.json_fields import read_json
from fcgrasp.errors import InputError

HAND_DIR = Path(__file__).resolve().parents[2] / "hand_model" / "urdf"
URDF_PATH = HAND_DIR / "fc_hand.urdf"
POSES_PATH = HAND_DIR / "fc_hand_poses.json"

DIGITS = ("f1", "f2", "th")
"""Digit prefixes in finger order 1, 2, 3 (the thumb)."""
TIP_FRAMES = tuple(f"{digit}_tip" for digit in DIGITS)
PAD_AXIS = np.array([1.0, 0.0, 0.0])
"""The pad direction in the fingertip frame."""


@dataclass(eq=False)
class Hand:
    """The hand's Pinocchio model, collision geometry and named configurations."""

    model: pin.Model
    collision_model: pin.GeometryModel
    tip_frame_ids: tuple[int, int, int]
    tip_radius: float
    poses: dict[str, np.ndarray]
    urdf_path: Path
    joint_names: tuple[str, ...] = field(init=False)

    def __post_init__(self) -> None:
        # names[0] is "universe", names[1] the free flyer.
        self.joint_names = tuple(self.model.names[2:])

    @property
    def nq(self) -> int:
        return self.model.nq

    @property
    def nv(self) -> int:
        return self.model.nv

    @property
    def lower(self) -> np.ndarray:
        """Lower joint limits of the finger joints (rad), in :attr:`joint_names` order."""
        return self.model.lowerPositionLimit[7:].copy()

    @property
    def upper(self) -> np.ndarray:
        """Upper joint limits of the finger joints (rad)."""
        return self.model.upperPositionLimit[7:].copy()

    def effort_limits(self) -> dict[str, float]:
        """The URDF's effort limit (N m) of every finger joint, by joint name."""
        return dict(zip(self.joint_names, self.model.effortLimit[6:].tolist(), strict=True))

    def velocity_limits(self) -> dict[str, float]:
        """The URDF's velocity limit (rad/s) of every finger joint, by joint name."""
        return dict(zip(self.joint_names, self.model.velocityLimit[6:].tolist(), strict=True))

    def configuration(
        self, wrist: pin.SE3, joints: np.ndarray | dict[str, float] | None = None
    ) -> np.ndarray:
        """The configuration vector q of a wrist pose and finger joint values (default Fig. 1a)."""
        if joints is None:
            values = self.poses["fig1a"]
        elif isinstance(joints, dict):
            unknown = set(joints) - set(self.joint_names)
            if unknown:
                raise InputError(f"unknown joint name(s): {', '.join(sorted(unknown))}")
            values = self.poses["fig1a"].copy()
            for name, value in joints.items():
                values[self.joint_names.index(name)] = float(value)
        else:
            values = np.asarray(joints, dtype=float).reshape(-1)
            if values.shape != (len(self.joint_names),):
                raise InputError(f"expected {len(self.joint_names)} joint values")
        return np.concatenate([pin.SE3ToXYZQUAT(wrist), values])

    def wrist_pose(self, q: np.ndarray) -> pin.SE3:
        """The palm frame's pose in the world."""
        return pin.XYZQUATToSE3(np.asarray(q[:7], dtype=float))

    def joint_values(self, q: np.ndarray) -> dict[str, float]:
        """Finger joint name -> value (rad)."""
        return dict(zip(self.joint_names, np.asarray(q[7:], dtype=float).tolist(), strict=True))


def _tip_radius(collision_model: pin.GeometryModel) -> float:
    radii = {
        obj.geometry.radius
        for obj in collision_model.geometryObjects
        if obj.name.split("_")[1] == "tip" and hasattr(obj.geometry, "radius")
    }
    if len(radii) != 1:
        raise InputError(f"expected one fingertip sphere radius in the URDF, found {sorted(radii)}")
    return float(radii.pop())


def _read_poses(path: Path, model: pin.Model) -> dict[str, np.ndarray]:
    document = read_json(Path(path))
    names = list(model.names[2:])
    poses = {}
    for pose_name, values in document["poses"].items():
        missing = set(names) - set(values)
        if missing:
            raise InputError(f"{path}: pose {pose_name!r} lacks {', '.join(sorted(missing))}")
        poses[pose_name] = np.array([float(values[name]) for name in names])
    return poses


def load_hand(urdf_path: str | Path = URDF_PATH, poses_path: str | Path = POSES_PATH) -> Hand:
    """Build the hand from its URDF (free-flyer root) and the poses file beside it."""
    urdf_path = Path(urdf_path)
    _check_urdf_file(urdf_path)
    error = None
    with captured_stderr() as printed:
        try:
            model = pin.buildModelFromUrdf(str(urdf_path), pin.JointModelFreeFlyer())
            collision_model = pin.buildGeomFromUrdf(model, str(urdf_path), pin.COLLISION)
        except (ValueError, RuntimeError) as raised:  # Pinocchio's errors for a bad file
            error = raised
    if error is not None:
        reason = _urdf_error(printed, error)
        raise InputError(f"{urdf_path}: not a valid URDF hand model ({reason})")
    write_stderr(printed)  # a model that loads keeps its parser's warnings visible
    ids = []
    for name in TIP_FRAMES:
        if not model.existFrame(name):
            raise InputError(f"{urdf_path}: no fingertip frame {name!r}")
        ids.append(model.getFrameId(name))
    return Hand(
        model=model,
        collision_model=collision_model,
        tip_frame_ids=(ids[0], ids[1], ids[2]),
        tip_radius=_tip_radius(collision_model),
        poses=_read_poses(Path(poses_path), model),
        urdf_path=urdf_path,
    )


def _check_urdf_file(path: Path) -> None:
    """Refuse a file that is not XML with a <robot> root before urdfdom prints its own errors."""
    try:
        root = ElementTree.parse(path).getroot()
    except (ElementTree.ParseError, OSError, UnicodeDecodeError) as error:
        raise InputError(f"{path}: not a URDF file ({error})") from None
    if root.tag != "robot":
        raise InputError(f"{path}: not a URDF file (root element <{root.tag}>, not <robot>)")


def _urdf_error(printed: list[str], error: Exception) -> str:
    """urdfdom's first error line (without its source location), else Pinocchio's message."""
    for line in printed:
        if line.startswith("Error:"):
            return line.removeprefix("Error:").strip()
    lines = [line.strip() for line in str(error).splitlines() if line.strip()]
    detail = next((line for line in lines if line.startswith("message:")), None)
    if detail is not None:
        return detail.removeprefix("message:").strip()
    return lines[0] if lines else type(error).__name__


@lru_cache(maxsize=1)
def default_hand() -> Hand:
    """The shipped hand, loaded once per process (treat it as read-only)."""
    return load_hand()
