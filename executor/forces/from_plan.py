"""The fingertip-force problem of a plan's grasp: what ``fcgrasp forces`` solves, for scripts.

A plan (:func:`executor.plans.reader.read_plan`) gives μ, the centre of mass
and the contacts of its grasps; the caller adds the mass
and any other :class:`~executor.forces.problem.ForceProblem` setting, and may
override μ and the centre of mass (a sweep over μ). Gravity defaults to that
of the object resting on the plan's first support face, as ``fcgrasp reach``
and ``fcgrasp run`` place it.

    problem = force_problem(read_plan("plan.json"), mass=0.1, f_max=10.0)
    solution = solve_forces(problem)
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from executor.plans.document import FINGERS
from executor.plans.json_fields import JsonFields
from fcgrasp.errors import InputError

if TYPE_CHECKING:
    from executor.forces.problem import ForceProblem
    from executor.plans.reader import Plan

GRASP_FIELDS = ("points", "normals", "fingers")
"""The ForceProblem fields that are the plan's grasp: not settings (a problem's ``replace``
changes them), since the problem would no longer be the plan's."""


def force_problem(plan: Plan, index: int = 0, **settings) -> ForceProblem | None:
    """The :class:`ForceProblem` of the plan's grasp ``index`` (0: the best).

    ``plan`` is what :func:`executor.plans.reader.read_plan` gives (or ``parse_plan``,
    ``from_planner``). ``settings`` are ForceProblem fields (``mass`` required; None means
    the default, or the plan's value): ``mu`` and ``center_of_mass`` override the plan's,
    the grasp's own fields (:data:`GRASP_FIELDS`) and unknown names are an InputError.
    None when the plan has no grasp, after the settings are checked all the same: bad
    input is an :class:`~fcgrasp.errors.InputError` whether or not there is a grasp.
    """
    from executor.forces.problem import ForceProblem, check_settings

    _check_setting_names(settings)
    given = {key: value for key, value in settings.items() if value is not None}
    options = {"mu": plan.require("mu"), "center_of_mass": plan.require("center_of_mass"), **given}
    if plan.gravity is not None:
        options.setdefault("gravity", list(plan.gravity))
    elif plan.support_faces:  # the document's object.faces does not list it
        raise JsonFields(Path(plan.name)).error(
            "object.support_faces[0]", "the id of one of object.faces", plan.support_faces[0]
        )
    if not plan.grasps and index == 0:
        check_settings(len(FINGERS), **options)
        return None
    grasp = plan.grasp(index)
    return ForceProblem(grasp.points, grasp.normals, fingers=tuple(FINGERS), **options)


def _check_setting_names(settings: dict) -> None:
    """InputError for a setting that is no ForceProblem field, or one of the grasp's own."""
    import dataclasses

    from executor.forces.problem import ForceProblem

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
