"""The grasps of a plan document (``fcgrasp plan --json``), read with JSON's own types.

A number is a number, not "0.5"; a finger is 1, not 1.7 or true. Every error
is an :class:`~fcgrasp.errors.InputError` naming the file and the key.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from executor.plans.json_fields import JsonFields, shown
from fcgrasp.errors import InputError

FINGERS = [1, 2, 3]
UNIT_TOLERANCE = 1e-3
"""How far from 1 the length of a contact normal read from a file may be (it is then made
unit), for every command that reads contacts (:func:`check_unit_normal`)."""


@dataclass(frozen=True)
class PlannedContacts:
    """One grasp's contacts in finger order 1, 2, 3 (object frame, inward normals)."""

    points: list[list[float]]
    normals: list[list[float]]


def planned_grasps(document: dict, fields: JsonFields) -> list[dict]:
    """The document's grasps in rank order: ``grasps``, else the one ``grasp`` (may be none).

    With both, ``grasp`` must be ``grasps[0]`` (:func:`check_first_grasp`).
    """
    grasps = document.get("grasps")
    if grasps is None:
        grasps = [] if fields.field(document, "grasp") is None else [document["grasp"]]
    grasps = fields.objects(grasps, "grasps")
    check_first_grasp(document, grasps, fields)
    return grasps


def check_first_grasp(document: dict, grasps: list[dict], fields: JsonFields) -> None:
    """InputError when the plan's ``grasp`` is not its first of ``grasps``, as the schema has it.

    Commands read ``grasps``: a plan edited in ``grasp`` alone (a contact moved off the
    object) was checked with its untouched ``grasps[0]`` and passed. A plan without one of
    the two keys has nothing to compare.
    """
    if "grasp" not in document or "grasps" not in document:
        return
    if not grasps and document["grasp"] is not None:
        raise InputError(f"{fields.source}: 'grasps' is empty but 'grasp' is not null")
    found = _difference(document["grasp"], grasps[0] if grasps else None, "")
    if found is not None:
        key, ours, first = found
        raise InputError(
            f"{fields.source}: 'grasp' must be the first of 'grasps' (edit both, or drop "
            f"'grasp'): grasp{key} is {ours}, grasps[0]{key} is {first}"
        )


ABSENT = "absent"
"""How :func:`_difference` shows a key that one side lacks."""


def _difference(a, b, key: str) -> tuple[str, str, str] | None:
    """The key (".contacts[0].point[0]", "" at the top) of the first JSON value where ``a``
    and ``b`` differ, with both values shown; None when they are equal (1 and 1.0 are
    equal, 1 and true are not, NaN equals NaN)."""
    if isinstance(a, dict) and isinstance(b, dict):
        for name in [*a, *(name for name in b if name not in a)]:
            if name not in a or name not in b:
                return (f"{key}.{name}", *(shown(v[name]) if name in v else ABSENT for v in (a, b)))
            found = _difference(a[name], b[name], f"{key}.{name}")
            if found is not None:
                return found
        return None
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            found = _difference(x, y, f"{key}[{i}]")
            if found is not None:
                return found
        return None
    numbers = all(isinstance(v, int | float) and not isinstance(v, bool) for v in (a, b))
    same = (numbers or type(a) is type(b)) and (a == b or (numbers and a != a and b != b))
    return None if same else (key, shown(a), shown(b))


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


def check_unit_normal(normal: list[float], where: str) -> None:
    """InputError unless ``normal`` has length 1 within :data:`UNIT_TOLERANCE`.

    A file's normal is meant to be unit (a JSON number has 17 digits): [0, -5, 0] was
    normalised silently, and a zero or non-finite one has no direction.
    """
    length = math.hypot(*normal)
    if not abs(length - 1.0) <= UNIT_TOLERANCE:
        raise InputError(
            f"{where} has length {length:.6g}; a unit vector (within {UNIT_TOLERANCE:g}) expected"
        )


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
