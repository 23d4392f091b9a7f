"""The fingertip-force problem of a plan's grasp: what ``fcgrasp forces`` solves, for scripts.

A plan document (``fcgrasp plan --json``, read with :func:`json.load`) gives μ,
the centre of mass and the contacts of its grasps; the caller adds the mass
and any other :class:`~executor.force_problem.ForceProblem` setting, and may
override μ and the centre of mass (a sweep over μ). Gravity defaults to that
of the object resting on the plan's first support face, as ``fcgrasp reach``
and ``fcgrasp run`` place it.

    problem = force_problem(json.loads(Path("plan.json").read_text()), mass=0.1, f_max=10.0)
    solution = solve_forces(problem)
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

from executor.json_fields import JsonFields
from executor.plan_file import FINGERS, grasp_at, grasp_contacts, planned_grasps
from fcgrasp.errors import InputError

if TYPE_CHECKING:  # the CLI imports this module to build its parser: numpy stays out
    from executor.force_problem import ForceProblem

GRASP_FIELDS = ("points", "normals", "fingers")
"""The ForceProblem fields that are the plan's grasp: not settings (a problem's ``replace``
changes them), since the problem would no longer be the plan's."""


def force_problem(
    document: dict, index: int = 0, fields: JsonFields | None = None, **settings
) -> ForceProblem | None:
    """The :class:`ForceProblem` of the plan's grasp ``index`` (0: the best).

    ``settings`` are ForceProblem fields (``mass`` required; None means the default, or
    the plan's value): ``mu`` and ``center_of_mass`` override the plan's, the grasp's own
    fields (:data:`GRASP_FIELDS`) and unknown names are an InputError. ``fields`` reads the
    document and names its file in errors. None when the plan has no grasp, after the
    settings are checked all the same: bad input is an
    :class:`~fcgrasp.errors.InputError` whether or not there is a grasp.
    """
    from executor.force_problem import ForceProblem, check_settings

    _check_setting_names(settings)
    fields = fields or JsonFields(Path("plan"))
    mu = fields.number(fields.field(document, "mu"), "'mu'")
    obj = fields.field(document, "object")
    com = fields.vector(fields.field(obj, "center_of_mass", "object"), 3, "object.center_of_mass")
    given = {key: value for key, value in settings.items() if value is not None}
    options = {"mu": mu, "center_of_mass": com, **given}
    resting = support_gravity(obj, fields)
    if resting is not None:
        options.setdefault("gravity", resting)
    grasps = planned_grasps(document, fields)
    if not grasps and index == 0:
        check_settings(len(FINGERS), **options)
        return None
    contacts = grasp_contacts(fields, grasp_at(grasps, index, fields), f"grasps[{index}]")
    return ForceProblem(contacts.points, contacts.normals, fingers=tuple(FINGERS), **options)


def _check_setting_names(settings: dict) -> None:
    """InputError for a setting that is no ForceProblem field, or one of the grasp's own."""
    import dataclasses

    from executor.force_problem import ForceProblem

    for name in settings:
        if name in GRASP_FIELDS:
            raise InputError(
                f"force_problem: {name} come from the plan's grasp, not a setting; "
                f"problem.replace({name}=...) changes them"
            )
    known = [f.name for f in dataclasses.fields(ForceProblem) if f.name not in GRASP_FIELDS]
    unknown = sorted(set(settings) - set(known))
    if unknown:
        raise InputError(
            f"force_problem: unknown setting(s) {', '.join(unknown)}; the settings are "
            f"{', '.join(known)}"
        )


def support_gravity(obj: dict, fields: JsonFields) -> list[float] | None:
    """Gravity in the object frame with the object resting on its first support face.

    Resting on a face turns its inward normal n up (fcgrasp.support.pose_on_face), so
    gravity is −9.81 n/|n|; None (the QP's −z) for a plan without support faces. A normal
    of zero or non-finite length is an InputError.
    """
    support = obj.get("support_faces") or []
    if not support:
        return None
    face_id = fields.integer(support[0], "object.support_faces[0]")
    for k, face in enumerate(fields.objects(obj.get("faces", []), "object.faces")):
        if face.get("id") == face_id:
            key = f"object.faces[{k}].normal"
            normal = fields.vector(fields.field(face, "normal", f"object.faces[{k}]"), 3, key)
            length = math.hypot(*normal)
            if not (math.isfinite(length) and length > 0):
                raise fields.error(key, "a non-zero finite normal", normal)
            from executor.grasp_map import STANDARD_GRAVITY  # numpy: imported when used

            g = -STANDARD_GRAVITY[2]
            return [-g * value / length for value in normal]
    raise fields.error("object.support_faces[0]", "the id of one of object.faces", face_id)
