"""The grasps of a plan document (``fcgrasp plan --json``), read with JSON's own types.

A number is a number, not "0.5"; a finger is 1, not 1.7 or true. Every error
is an :class:`~fcgrasp.errors.InputError` naming the file and the key.
"""

from __future__ import annotations

from dataclasses import dataclass

from executor.json_fields import JsonFields
from fcgrasp.errors import InputError

FINGERS = [1, 2, 3]


@dataclass(frozen=True)
class PlannedContacts:
    """One grasp's contacts in finger order 1, 2, 3 (object frame, inward normals)."""

    points: list[list[float]]
    normals: list[list[float]]


def planned_grasps(document: dict, fields: JsonFields) -> list[dict]:
    """The document's grasps in rank order: ``grasps``, else the one ``grasp`` (may be none)."""
    grasps = document.get("grasps")
    if grasps is None:
        grasps = [] if fields.field(document, "grasp") is None else [document["grasp"]]
    return fields.objects(grasps, "grasps")


def no_grasp_reason(document: dict) -> str:
    """Why a plan without grasps has none, for every command that reads a plan: "the plan has
    no grasp", then the plan's own ``reason`` in brackets when it gives one (``fcgrasp plan``
    writes the planner's)."""
    reason = document.get("reason")
    return "the plan has no grasp" + (f" ({reason})" if isinstance(reason, str) else "")


def grasp_at(grasps: list[dict], index: int, fields: JsonFields) -> dict:
    """Grasp ``index`` (``--grasp K``) of :func:`planned_grasps`; InputError when out of range."""
    if not 0 <= index < len(grasps):
        numbered = f", numbered 0..{len(grasps) - 1}" if grasps else ""
        raise InputError(
            f"{fields.source}: --grasp {index}: the plan has {len(grasps)} grasp(s){numbered}"
        )
    return grasps[index]


def grasp_contacts(fields: JsonFields, grasp, key: str) -> PlannedContacts:
    """The contacts of ``grasp`` (at ``key`` in the document), in finger order 1, 2, 3."""
    contacts = fields.objects(fields.field(grasp, "contacts", key), f"{key}.contacts")
    fingers, rows = [], {}
    for k, contact in enumerate(contacts):
        where = f"{key}.contacts[{k}]"
        finger = fields.integer(fields.field(contact, "finger", where), f"{where}.finger")
        point = fields.vector(fields.field(contact, "point", where), 3, f"{where}.point")
        normal = fields.vector(fields.field(contact, "normal", where), 3, f"{where}.normal")
        fingers.append(finger)
        rows[finger] = (point, normal)
    if sorted(fingers) != FINGERS:
        raise InputError(f"{fields.source}: {key} needs fingers 1, 2 and 3, got {sorted(fingers)}")
    return PlannedContacts(
        points=[rows[f][0] for f in FINGERS], normals=[rows[f][1] for f in FINGERS]
    )
