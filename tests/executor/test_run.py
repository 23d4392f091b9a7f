"""End to end: a short box scenario is held; the too-heavy one stops at the forces, with why."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from executor.cli import main

ROOT = Path(__file__).resolve().parents[2]
OBJECTS = ROOT / "scenarios" / "objects"


def _short(tmp_path: Path, mesh: str, extra: str = "") -> Path:
    path = tmp_path / f"{Path(mesh).stem}.toml"
    path.write_text(
        f'name = "short"\n[object]\nmesh = "{(OBJECTS / mesh).as_posix()}"\n{extra}'
        "[execution]\nhold_time = 0.3\nlift_height = 0.05\n"
    )
    return path


@pytest.fixture(scope="module")
def box_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("box")
    out = tmp / "out"
    code = main(["run", str(_short(tmp, "box.obj")), "--out", str(out)])
    return code, out


def test_box_is_held_and_every_file_is_written(box_run):
    code, out = box_run
    assert code == 0
    for name in ("plan.json", "reach.json", "forces.json", "result.json", "log.jsonl",
                 "grasp.png", "pybullet_robot.bin", "pybullet_contacts.bin"):  # fmt: skip
        assert (out / name).stat().st_size > 0, name
    result = json.loads((out / "result.json").read_text())
    assert result["schema"] == 1 and result["held"] is True and result["reason"] is None
    assert set(result["phases"]) == {"settle", "close", "squeeze", "lift", "hold"}
    # the object rose with the hand and stayed in it
    assert result["phases"]["lift"]["object_displacement"] == pytest.approx(0.05, abs=0.005)
    assert result["phases"]["hold"]["relative_to_hand"] < 0.002
    assert {"f1_tip", "f2_tip", "th_tip"} <= set(result["touched_links"])
    for finger in result["fingers"]:
        planned, measured = (
            np.array(finger["planned_force"]),
            np.array(finger["measured_force_hold"]),
        )
        assert np.linalg.norm(measured - planned) < 0.3 * np.linalg.norm(planned) + 0.2
        assert finger["slip"] < 0.002


def test_box_log_lines_are_states(box_run):
    _, out = box_run
    lines = (out / "log.jsonl").read_text().splitlines()
    first, last = json.loads(lines[0]), json.loads(lines[-1])
    assert first["phase"] == "settle" and last["phase"] == "hold"
    assert len(first["joints"]) == 9 and np.array(last["finger_forces"]).shape == (3, 3)
    assert last["object_xyz"][2] > first["object_xyz"][2] + 0.04


def test_box_stage_files_have_the_cli_formats(box_run):
    _, out = box_run
    reach = json.loads((out / "reach.json").read_text())
    forces = json.loads((out / "forces.json").read_text())
    plan = json.loads((out / "plan.json").read_text())
    assert reach["schema"] == forces["schema"] == plan["schema"] == 1
    assert reach["reachable"] and reach["grasp_index"] is not None
    assert forces["status"] == "optimal" and len(forces["fingers"]) == 3
    assert plan["grasps"] and plan["mu"] == 0.5


def test_too_heavy_scenario_is_infeasible_with_the_reason(tmp_path, capsys):
    code = main(["run", str(ROOT / "scenarios" / "too_heavy.toml"), "--out", str(tmp_path)])
    assert code == 1
    printed = capsys.readouterr().out
    assert "infeasible" in printed and "f_max" in printed
    result = json.loads((tmp_path / "result.json").read_text())
    assert result["held"] is False and result["stage"] == "forces"
    assert "too low" in result["reason"]
