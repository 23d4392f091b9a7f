"""Write the three-finger hand's URDF: ``python hand_model/make_hand.py``.

The hand is generated rather than hand-written so that every mass and inertia
follows from the geometry (solid aluminium primitives, density below) and the
kinematic numbers live in one place. The output, ``urdf/fc_hand.urdf``, is
committed; re-run this script after changing a number here.

Layout (the Schunk SDH / paper Fig. 1a): a palm box, the thumb at the palm's -x
end, fingers 1 and 2 side by side at its +x end (finger 1 at +y). Every digit
stands on the palm's grasping face (+z) and has three revolute joints:

- ``*_abd``: rotation about the palm normal (as the SDH's finger base), which
  turns the digit's flexion plane and with it the fingertip pad;
- ``*_prox`` and ``*_dist``: flexion, positive towards the opposing digit(s).

Each digit's frame has x pointing at the opposing digit(s), so the three digits
share one joint convention; the fingertip pad faces +x of the tip frame.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

HERE = Path(__file__).resolve().parent
URDF_PATH = HERE / "urdf" / "fc_hand.urdf"
POSES_PATH = HERE / "urdf" / "fc_hand_poses.json"

DENSITY = 2700.0
"""Aluminium, kg/m^3: every link is a solid of this density."""

PALM_SIZE = (0.100, 0.080, 0.020)
"""Palm box (x, y, z) in metres; the palm frame is at the centre of its +z face."""

BASE_RADIUS, BASE_LENGTH = 0.012, 0.015
PROXIMAL_RADIUS, PROXIMAL_LENGTH = 0.009, 0.055
DISTAL_RADIUS, DISTAL_LENGTH = 0.008, 0.040
TIP_RADIUS = 0.010

FINGER_X, FINGER_Y, THUMB_X = 0.038, 0.022, -0.038
"""Digit bases on the palm face: fingers at (FINGER_X, +-FINGER_Y), thumb at (THUMB_X, 0)."""

ABD_LIMIT = (-math.radians(60.0), math.radians(60.0))
PROX_LIMIT = (-math.radians(45.0), math.radians(90.0))
DIST_LIMIT = (-math.radians(30.0), math.radians(90.0))
EFFORT = {"abd": 1.0, "prox": 2.0, "dist": 1.4}
"""Joint torque limits in N m (the SDH's proximal/distal are 2.1 and 1.4 N m)."""
VELOCITY = 3.0
"""rad/s for every joint (the SDH's are about 3.7 rad/s)."""
DAMPING, FRICTION = 0.01, 0.0

FIG1A_POSE = {"abd": 0.0, "prox": -math.radians(10.0), "dist": math.radians(30.0)}
"""Paper Fig. 1a (after Iberall): pad opposition, the thumb facing the two fingers.

The digits stand up from the palm, slightly opened at the proximal joint and
bent at the distal one, so that the pads face each other (tilted 20 degrees
towards the palm) with about 70 mm between the thumb's and the fingers' tip
centres: a pre-shape that suits objects of a few centimetres.
"""

DIGITS = (
    # name, base xyz on the palm face, yaw of the digit frame (x -> opposing digit)
    ("f1", (FINGER_X, FINGER_Y, 0.0), math.pi),
    ("f2", (FINGER_X, -FINGER_Y, 0.0), math.pi),
    ("th", (THUMB_X, 0.0, 0.0), 0.0),
)

COLOURS = {
    "palm": (0.25, 0.27, 0.30, 1.0),
    "base": (0.55, 0.57, 0.60, 1.0),
    "proximal": (0.80, 0.45, 0.15, 1.0),
    "distal": (0.85, 0.60, 0.20, 1.0),
    "tip": (0.15, 0.35, 0.75, 1.0),
}


@dataclass(frozen=True)
class Inertial:
    """Mass, centre of mass (link frame) and inertia about the COM (link axes)."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray


def box_inertial(size: tuple[float, float, float], centre: tuple[float, float, float]) -> Inertial:
    """Solid box: I_xx = m (y^2 + z^2) / 12, ..."""
    x, y, z = size
    mass = DENSITY * x * y * z
    inertia = np.diag([y * y + z * z, x * x + z * z, x * x + y * y]) * mass / 12.0
    return Inertial(mass, np.array(centre), inertia)


def cylinder_inertial(radius: float, length: float, centre_z: float) -> Inertial:
    """Solid cylinder along z: I_zz = m r^2 / 2, I_xx = I_yy = m (3 r^2 + L^2) / 12."""
    mass = DENSITY * math.pi * radius * radius * length
    lateral = mass * (3 * radius * radius + length * length) / 12.0
    inertia = np.diag([lateral, lateral, mass * radius * radius / 2.0])
    return Inertial(mass, np.array([0.0, 0.0, centre_z]), inertia)


def sphere_inertial(radius: float) -> Inertial:
    """Solid sphere: I = 2 m r^2 / 5."""
    mass = DENSITY * 4.0 / 3.0 * math.pi * radius**3
    return Inertial(mass, np.zeros(3), np.eye(3) * 0.4 * mass * radius * radius)


def _fmt(values) -> str:
    return " ".join(f"{float(v):.9g}" for v in values)


def _inertial_xml(inertial: Inertial) -> str:
    i = inertial.inertia
    return (
        f'    <inertial>\n      <origin xyz="{_fmt(inertial.com)}" rpy="0 0 0"/>\n'
        f'      <mass value="{inertial.mass:.9g}"/>\n'
        f'      <inertia ixx="{i[0, 0]:.9g}" ixy="0" ixz="0" iyy="{i[1, 1]:.9g}" iyz="0"'
        f' izz="{i[2, 2]:.9g}"/>\n    </inertial>\n'
    )


def _shape_xml(kind: str, geometry: str, xyz, colour: str | None) -> str:
    material = f'      <material name="{colour}"/>\n' if colour else ""
    return (
        f'    <{kind}>\n      <origin xyz="{_fmt(xyz)}" rpy="0 0 0"/>\n'
        f"      <geometry>{geometry}</geometry>\n{material}    </{kind}>\n"
    )


def _link_xml(name: str, inertial: Inertial, geometry: str, xyz, colour: str) -> str:
    return (
        f"  <link name={quoteattr(name)}>\n"
        + _inertial_xml(inertial)
        + _shape_xml("visual", geometry, xyz, colour)
        + _shape_xml("collision", geometry, xyz, None)
        + "  </link>\n"
    )


def _joint_xml(name: str, parent: str, child: str, xyz, rpy, limit, effort) -> str:
    head = f"  <joint name={quoteattr(name)} type={quoteattr('revolute' if limit else 'fixed')}>\n"
    body = (
        f'    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
        f'    <origin xyz="{_fmt(xyz)}" rpy="{_fmt(rpy)}"/>\n'
    )
    if limit:
        axis = "0 0 1" if name.endswith("_abd") else "0 1 0"
        body += (
            f'    <axis xyz="{axis}"/>\n'
            f'    <limit lower="{limit[0]:.9g}" upper="{limit[1]:.9g}" effort="{effort:.9g}"'
            f' velocity="{VELOCITY:.9g}"/>\n'
            f'    <dynamics damping="{DAMPING:g}" friction="{FRICTION:g}"/>\n'
        )
    return head + body + "  </joint>\n"


def cylinder(radius: float, length: float) -> str:
    return f'<cylinder radius="{radius:.9g}" length="{length:.9g}"/>'


def digit_xml(prefix: str, base_xyz, yaw: float) -> str:
    """The four links (base, proximal, distal, tip) and four joints of one digit.

    Each phalanx hangs from the end of the previous one (the base from the palm).
    """
    chain = (
        ("base", "abd", BASE_RADIUS, BASE_LENGTH, ABD_LIMIT),
        ("proximal", "prox", PROXIMAL_RADIUS, PROXIMAL_LENGTH, PROX_LIMIT),
        ("distal", "dist", DISTAL_RADIUS, DISTAL_LENGTH, DIST_LIMIT),
    )
    parts = []
    parent, origin, rpy = "palm", base_xyz, (0, 0, yaw)
    for link, joint, radius, length, limit in chain:
        parts += [
            _joint_xml(
                f"{prefix}_{joint}", parent, f"{prefix}_{link}", origin, rpy, limit, EFFORT[joint]
            ),
            _link_xml(
                f"{prefix}_{link}",
                cylinder_inertial(radius, length, length / 2),
                cylinder(radius, length),
                (0, 0, length / 2),
                link,
            ),
        ]
        parent, origin, rpy = f"{prefix}_{link}", (0, 0, length), (0, 0, 0)
    parts += [
        _joint_xml(f"{prefix}_tip_joint", parent, f"{prefix}_tip", origin, rpy, None, 0.0),
        _link_xml(
            f"{prefix}_tip",
            sphere_inertial(TIP_RADIUS),
            f'<sphere radius="{TIP_RADIUS:.9g}"/>',
            (0, 0, 0),
            "tip",
        ),
    ]
    return "".join(parts)


def hand_urdf() -> str:
    """The whole URDF document."""
    palm_centre = (0.0, 0.0, -PALM_SIZE[2] / 2)
    box = f'<box size="{_fmt(PALM_SIZE)}"/>'
    materials = "".join(
        f'  <material name="{name}"><color rgba="{_fmt(rgba)}"/></material>\n'
        for name, rgba in COLOURS.items()
    )
    return (
        '<?xml version="1.0"?>\n'
        "<!-- Generated by hand_model/make_hand.py; edit that script, not this file. -->\n"
        '<robot name="fc_hand">\n'
        + materials
        + _link_xml("palm", box_inertial(PALM_SIZE, palm_centre), box, palm_centre, "palm")
        + "".join(digit_xml(prefix, xyz, yaw) for prefix, xyz, yaw in DIGITS)
        + "</robot>\n"
    )


def poses_document() -> dict:
    """The named configurations stored beside the URDF (joint name -> radians)."""
    fig1a = {
        f"{prefix}_{joint}": round(value, 12)
        for prefix, _, _ in DIGITS
        for joint, value in FIG1A_POSE.items()
    }
    return {
        "schema": 1,
        "urdf": URDF_PATH.name,
        "units": "rad",
        "default": "fig1a",
        "poses": {"fig1a": fig1a},
    }


def main() -> None:
    URDF_PATH.parent.mkdir(parents=True, exist_ok=True)
    URDF_PATH.write_text(hand_urdf())
    POSES_PATH.write_text(json.dumps(poses_document(), indent=2) + "\n")
    print(f"wrote {URDF_PATH} and {POSES_PATH}")


if __name__ == "__main__":
    main()
