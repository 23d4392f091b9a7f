"""Plan files (``fcgrasp plan --json``) as ``forces`` and ``reach`` read them: typed or refused.

Each reader checks the parts its command uses, with JSON's own types (a
number, not "0.5"; finger 1, not 1.7 or true), and raises
:class:`~fcgrasp.errors.InputError` naming the file and the key.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from executor.cli.common import JsonFields, read_json
from fcgrasp.errors import InputError

FINGERS = [1, 2, 3]


@dataclass(frozen=True)
class PlannedContacts:
    """One grasp's contacts in finger order 1, 2, 3 (object frame, inward normals)."""

    fingers: tuple[int, ...]
    points: list[list[float]]
    normals: list[list[float]]


def read_plan(path: Path) -> tuple[dict, JsonFields]:
    """The plan document (schema 1) and its field reader."""
    document = read_json(path)
    fields = JsonFields(path)
    fields.schema(document)
    return document, fields


def grasp_contacts(fields: JsonFields, grasp, key: str) -> PlannedContacts:
    """The contacts of ``grasp`` (at ``key`` in the document), in finger order 1, 2, 3."""
    contacts = fields.objects(fields.field(grasp, "contacts", key), f"{key}.contacts")
    rows = {}
    for k, contact in enumerate(contacts):
        where = f"{key}.contacts[{k}]"
        finger = fields.integer(fields.field(contact, "finger", where), f"{where}.finger")
        point = fields.vector(fields.field(contact, "point", where), 3, f"{where}.point")
        normal = fields.vector(fields.field(contact, "normal", where), 3, f"{where}.normal")
        rows.setdefault(finger, []).append((point, normal))
    found = sorted(f for f, entries in rows.items() for _ in entries)
    if found != FINGERS:
        raise InputError(f"{fields.source}: {key} needs fingers 1, 2 and 3, got {found}")
    return PlannedContacts(
        fingers=tuple(FINGERS),
        points=[rows[f][0][0] for f in FINGERS],
        normals=[rows[f][0][1] for f in FINGERS],
    )


def check_for_reach(document: dict, fields: JsonFields) -> None:
    """What ``reach`` reads: object.source, object.scale and every grasp's contacts."""
    obj = fields.field(document, "object")
    source = fields.field(obj, "source", "object")
    if not isinstance(source, str) or not source:
        raise fields.error("object.source", "a mesh file name", source)
    scale = fields.number(obj.get("scale", 1.0), "object.scale")
    if not scale > 0:
        raise fields.error("object.scale", "a positive number", scale)
    grasps = document.get("grasps")
    if grasps is None:
        grasps = [] if fields.field(document, "grasp") is None else [document["grasp"]]
    for k, grasp in enumerate(fields.objects(grasps, "grasps")):
        grasp_contacts(fields, grasp, f"grasps[{k}]")
