"""Reading a plan document: the one ``grasp`` must be the first of ``grasps``."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest

from executor.cli import main
from executor.plans.document import planned_grasps
from executor.plans.json_fields import JsonFields
from fcgrasp.errors import InputError

CUBE = Path(__file__).resolve().parents[3] / "scenarios" / "objects" / "cube.stl"


@pytest.fixture(scope="module")
def cube_plan() -> dict:
    """The shipped cube's plan (fcgrasp plan --json), two grasps."""
    import io
    from contextlib import redirect_stdout

    out = io.StringIO()
    with redirect_stdout(out):
        assert main(["plan", str(CUBE), "--mu", "0.5", "--top", "2", "--json"]) == 0
    return json.loads(out.getvalue())


def _write(tmp_path: Path, document: dict) -> Path:
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(document))
    return path


@pytest.mark.parametrize(
    ("command", "extra"), [("check", []), ("forces", ["--mass", "0.1"]), ("reach", [])]
)
def test_a_plan_edited_in_grasp_alone_is_bad_input(tmp_path, capsys, cube_plan, command, extra):
    # grasp.contacts[0] moved to (9, 9, 9): check exited 0 with grasps[0]'s epsilon.
    document = copy.deepcopy(cube_plan)
    document["grasp"]["contacts"][0]["point"] = [9, 9, 9]
    code = main([command, str(_write(tmp_path, document)), *extra])
    captured = capsys.readouterr()
    first = cube_plan["grasps"][0]["contacts"][0]["point"][0]
    message = (
        "'grasp' must be the first of 'grasps' (edit both, or drop 'grasp'): "
        f"grasp.contacts[0].point[0] is 9, grasps[0].contacts[0].point[0] is {json.dumps(first)}"
    )
    assert code == 2 and captured.out == ""
    assert captured.err == f"fcgrasp: error: {tmp_path / 'plan.json'}: {message}\n"


def test_the_plans_own_grasp_and_grasps_pass(cube_plan):
    fields = JsonFields(Path("plan.json"))
    assert planned_grasps(cube_plan, fields) == cube_plan["grasps"]
    without = {key: value for key, value in cube_plan.items() if key != "grasp"}
    assert planned_grasps(without, fields) == cube_plan["grasps"]  # nothing to compare
    numbers = copy.deepcopy(cube_plan)
    numbers["grasp"]["contacts"][0]["finger"] = 1.0  # the same JSON number
    assert planned_grasps(numbers, fields) == cube_plan["grasps"]


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda d: d.update(grasp=None), "grasp is null, grasps[0] is {"),
        (lambda d: d.update(grasps=[]), "'grasps' is empty but 'grasp' is not null"),
        (lambda d: d["grasp"].pop("epsilon"), "grasp.epsilon is absent, grasps[0].epsilon is 0."),
        (lambda d: d["grasp"]["contacts"].pop(), "grasp.contacts is [{"),
        (lambda d: d["grasp"].update(thumb=True), "grasp.thumb is true, grasps[0].thumb is "),
        (lambda d: d.update(grasps=d["grasps"][::-1]), "grasp.faces["),
    ],
)
def test_every_way_grasp_can_differ_is_named(cube_plan, change, message):
    document = copy.deepcopy(cube_plan)
    change(document)
    with pytest.raises(InputError, match=r"'grasp' must|'grasps' is empty") as raised:
        planned_grasps(document, JsonFields(Path("plan.json")))
    assert message in str(raised.value)
