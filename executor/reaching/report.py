"""The reach JSON document (schema 1, docs/hand.md) of chosen and tried grasp reports."""

from __future__ import annotations

import math

import pinocchio as pin


def _summary(report) -> dict:
    if report.errors is None:
        return {"iterations": 0, "seconds": report.seconds}
    return {
        "max_error_mm": float(report.errors.max() * 1e3),
        "pad_angles_deg": [math.degrees(a) for a in report.pad_angles],
        "joint_margins_deg": {k: math.degrees(v) for k, v in report.joint_margins.items()},
        "collisions": [c.as_dict() for c in report.collisions],
        "iterations": report.iterations,
        "seconds": report.seconds,
        "start": report.start,
    }


def document(hand, chosen, tried, pose: pin.SE3, no_grasp: str = "the plan has no grasp") -> dict:
    """The reach JSON document (schema 1, world frame, metres) of docs/hand.md; ``pose`` is
    the object's (T_WO), given as ``object_pose``: xyz (m) and rpy (rad, Pinocchio's).
    ``no_grasp`` is the reason when nothing was tried
    (:func:`executor.plans.document.no_grasp_reason`).
    """
    out = {
        "object_pose": {
            "xyz": pose.translation.tolist(),
            "rpy": pin.rpy.matrixToRpy(pose.rotation).tolist(),
        },
        "reachable": chosen is not None,
        "grasp_index": None,
        "fingers_swapped": None,
        "reason": None,
        "wrist_pose": None,
        "joints": {},
        "fingers": [],
        "collisions": [],
        "tried": [
            {
                "grasp_index": r.grasp_index,
                "fingers_swapped": r.fingers_swapped,
                "reachable": r.reachable,
                "reason": r.reason,
                "report": _summary(r),
            }
            for r in tried
        ],
    }
    if chosen is None:
        grasps = len({r.grasp_index for r in tried})
        out["reason"] = (
            no_grasp
            if not tried
            else f"none of the {grasps} grasps is reachable, in either finger order"
        )
        return out
    wrist = hand.wrist_pose(chosen.q)
    xyzquat = [float(v) for v in hand.configuration(wrist)[:7]]
    out.update(
        grasp_index=chosen.grasp_index,
        fingers_swapped=chosen.fingers_swapped,
        wrist_pose={"xyz": xyzquat[:3], "quat_xyzw": xyzquat[3:]},
        joints=hand.joint_values(chosen.q),
        fingers=[
            {
                "finger": i + 1,
                "target": chosen.targets.centres[i],
                "tip": chosen.tips[i],
                "error_mm": float(chosen.errors[i] * 1e3),
                "pad_angle_deg": math.degrees(chosen.pad_angles[i]),
            }
            for i in range(3)
        ],
        collisions=[c.as_dict() for c in chosen.collisions],
        report=_summary(chosen),
    )
    return out
