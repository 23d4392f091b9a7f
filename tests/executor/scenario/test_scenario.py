"""Scenario files: defaults, paths relative to the file, and bad input naming the key (exit 2)."""

from __future__ import annotations

import math
import os
from pathlib import Path

import pytest

from executor.cli import main
from executor.scenario.file import DEFAULT_MU, load_scenario
from fcgrasp.errors import InputError

ROOT = Path(__file__).resolve().parents[3]
SCENARIOS = ROOT / "scenarios"


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "s.toml"
    path.write_text(text)
    return path


MESH = f'mesh = "{(SCENARIOS / "objects" / "box.obj").as_posix()}"'


def test_shipped_box_scenario_resolves_the_mesh_and_defaults():
    scenario = load_scenario(SCENARIOS / "box.toml")
    assert scenario.mesh == (SCENARIOS / "objects" / "box.obj").resolve()
    assert scenario.mu == DEFAULT_MU and scenario.mass is None and scenario.pose is None
    assert scenario.settings.lift_height == pytest.approx(0.10)
    assert scenario.settings.hold_time == pytest.approx(2.0)
    assert scenario.settings.state_logs is False  # PyBullet's binary logs: only when asked


def test_state_logs_is_a_boolean_scenario_key(tmp_path):
    path = _write(tmp_path, f"[object]\n{MESH}\n[execution]\nstate_logs = true\n")
    assert load_scenario(path).settings.state_logs is True


def test_every_shipped_scenario_loads():
    for path in SCENARIOS.glob("*.toml"):
        assert load_scenario(path).mesh.is_file(), path


def test_every_shipped_scenario_meant_to_hold_has_a_push_and_a_twist():
    meant_to_fail = {"too_heavy", "push_too_hard"}
    for path in SCENARIOS.glob("*.toml"):
        if path.stem in meant_to_fail:
            continue
        disturbances = load_scenario(path).settings.disturbances
        assert any(any(d.force) for d in disturbances), path
        assert any(any(d.torque) for d in disturbances), path


def test_pose_and_disturbances(tmp_path):
    path = _write(
        tmp_path,
        f"[object]\n{MESH}\npose = [0.1, 0, 0, 0, 0, 1.57]\nmass = 0.2\n"
        "[execution]\ndisturbances = [{force = [0, 0, -1], start = 0.5, duration = 0.1}]\n",
    )
    scenario = load_scenario(path)
    assert scenario.pose == (0.1, 0.0, 0.0, 0.0, 0.0, 1.57)
    assert scenario.mass == 0.2
    (disturbance,) = scenario.settings.disturbances
    assert disturbance.force == (0.0, 0.0, -1.0) and disturbance.torque == (0.0, 0.0, 0.0)
    assert disturbance.start == 0.5 and disturbance.duration == 0.1


@pytest.mark.parametrize(
    ("text", "key"),
    [
        ("[object]\nmu = 0.5\n", "object.mesh"),
        (f"[object]\n{MESH}\ncolour = 'red'\n", "object.colour"),
        (f"[object]\n{MESH}\nmu = 'high'\n", "object.mu"),
        (f"[object]\n{MESH}\n[planner]\ntop_k = 2.5\n", "planner.top_k"),
        (f"[object]\n{MESH}\n[execution]\nhold_time = -1\n", "execution.hold_time"),
        (f"[object]\n{MESH}\n[robot]\nx = 1\n", "robot"),
        ('[object]\nmesh = "no_such.stl"\n', "object.mesh"),
        (f"[object]\n{MESH}\npose = 'upright'\n", "object.pose"),
        (f"[object]\n{MESH}\n[execution]\ndisturbances = [{{force = [1, 2]}}]\n", "force"),
        (
            f"[object]\n{MESH}\n[execution]\nhold_time = 1.0\n"
            "disturbances = [{force = [1, 0, 0], start = 0.8, duration = 0.5}]\n",
            "execution.disturbances",
        ),
        # Accepted before: NaN/inf crashed the run with a traceback, 1e300 m flooded stderr.
        (f"[object]\n{MESH}\npose = [0, 0, 0, 0, 0, nan]\n", "object.pose"),
        (f"[object]\n{MESH}\npose = [1e300, 0, 0, 0, 0, 0]\n", "object.pose"),
        (f"[object]\n{MESH}\n[execution]\ndisturbances = [{{force = [inf, 0, 0]}}]\n", "force"),
        (f"[object]\n{MESH}\nmu = 1e100\n", "object.mu"),
        (f"[object]\n{MESH}\nmass = 1e300\n", "object.mass"),
        # 1e-300 kg became 0 in PyBullet: a static body, fixed in the air
        (f"[object]\n{MESH}\nmass = 1e-300\n", "'object.mass': 1e-300 kg is less than"),
        (f"[object]\n{MESH}\nmass = 0.0009\n", "'object.mass': 0.0009 kg is less than"),
        ('[object]\nmesh = "."\n', "object.mesh"),
        # Zero or negative counts ran (ignored by PyBullet, or logged every step).
        (f"[object]\n{MESH}\n[execution]\nsolver_iterations = 0\n", "execution.solver_iterations"),
        (f"[object]\n{MESH}\n[execution]\nlog_every = -1\n", "execution.log_every"),
        (f"[object]\n{MESH}\n[execution]\nstate_logs = 1\n", "state_logs': expected true"),
        # Steps too long for contacts, a lift of 1000 km in 1 s, runs of 1e12 steps.
        (f"[object]\n{MESH}\n[execution]\ntime_step = 10.0\n", "execution.time_step"),
        # At 1 ms every shipped scenario ended "not the planned grasp": refused up front.
        (f"[object]\n{MESH}\n[execution]\ntime_step = 0.001\n", "execution.time_step"),
        (f"[object]\n{MESH}\n[execution]\nlift_height = 1e6\n", "execution.lift_height"),
        (f"[object]\n{MESH}\n[execution]\nhold_time = 1e9\n", "execution.hold_time"),
        (
            f"[object]\n{MESH}\n[execution]\ntime_step = 1e-12\n",
            "'execution.hold_time' and 'execution.time_step'",
        ),
    ],
)
def test_bad_scenarios_name_the_key(tmp_path, text, key):
    with pytest.raises(InputError, match=key.replace(".", r"\.")):
        load_scenario(_write(tmp_path, text))


def test_bad_scenario_exits_2_with_one_line(tmp_path, capsys):
    path = _write(tmp_path, f"[object]\n{MESH}\nfriction = 0.4\n")
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "object.friction" in err[0]


def test_missing_scenario_file_exits_2(tmp_path, capsys):
    assert main(["run", str(tmp_path / "nope.toml"), "--out", str(tmp_path)]) == 2
    assert "no such scenario file" in capsys.readouterr().err


def _one_line_error(capsys, argv: list[str], fragment: str) -> None:
    code = main([str(a) for a in argv])
    captured = capsys.readouterr()
    assert code == 2 and captured.out == ""
    assert captured.err.count("\n") == 1 and "Traceback" not in captured.err
    assert fragment in captured.err


def test_run_out_that_is_a_file_or_under_one_exits_2(tmp_path, capsys):
    # mkdir raised FileExistsError / NotADirectoryError: a traceback.
    path = _write(tmp_path, f"[object]\n{MESH}\n")
    taken = tmp_path / "taken.txt"
    taken.write_text("")
    _one_line_error(
        capsys, ["run", path, "--out", taken], "taken.txt: exists and is not a directory"
    )
    _one_line_error(
        capsys, ["run", path, "--out", taken / "sub"], "cannot create it (Not a directory)"
    )


def test_run_out_that_is_not_writable_exits_2(tmp_path, capsys, monkeypatch):
    # Writing plan.json raised PermissionError. Reported unwritable (a chmod does not bite root).
    out = tmp_path / "out"
    out.mkdir()
    real_access = os.access
    monkeypatch.setattr(
        os, "access", lambda path, mode: Path(path) != out and real_access(path, mode)
    )
    path = _write(tmp_path, f"[object]\n{MESH}\n")
    _one_line_error(capsys, ["run", path, "--out", out], f"output directory {out}: not writable")


def test_a_urdf_that_urdfdom_refuses_gives_one_line_with_its_reason(tmp_path, capfd):
    # urdfdom wrote two "Error: ... at line N in joint.cpp" lines of its own to fd 2.
    robot = tmp_path / "hand.urdf"
    robot.write_text(
        '<robot name="x"><link name="a"/><link name="b"/><joint name="j" type="revolute">'
        '<parent link="a"/><child link="b"/></joint></robot>'
    )
    path = _write(tmp_path, f'[object]\n{MESH}\n[hand]\nurdf = "hand.urdf"\n')
    code = main(["run", str(path), "--out", str(tmp_path / "out")])
    captured = capfd.readouterr()
    assert code == 2 and captured.out == ""
    assert captured.err.count("\n") == 1
    assert "hand.urdf: not a valid URDF hand model (Joint [j] is of type REVOLUTE" in captured.err


def test_run_with_a_hand_urdf_that_is_not_one_exits_2(tmp_path, capsys):
    # Pinocchio's ValueError went up as a traceback, after urdfdom's own error lines.
    not_urdf = tmp_path / "hand.urdf"
    not_urdf.write_text("v 0 0 0\n")
    path = _write(tmp_path, f'[object]\n{MESH}\n[hand]\nurdf = "hand.urdf"\n')
    _one_line_error(capsys, ["run", path, "--out", tmp_path / "out"], "hand.urdf: not a URDF file")


@pytest.mark.parametrize(
    ("section", "fragment"),
    [
        # "…box.toml: unknown mesh format '.toml'" and "…box.obj: not a URDF file", no key
        ('[object]\nmesh = "s.toml"\n', "scenario key 'object.mesh': "),
        (f'[object]\n{MESH}\n[hand]\nurdf = "{MESH[8:-1]}"\n', "scenario key 'hand.urdf': "),
    ],
)
def test_a_file_that_does_not_load_names_its_key(tmp_path, capsys, section, fragment):
    path = _write(tmp_path, section)
    _one_line_error(capsys, ["run", path, "--out", tmp_path / "out"], fragment)
    assert not (tmp_path / "out").exists()


def _disturbance(tmp_path: Path, disturbance: str, hold: str = "hold_time = 0.5\n") -> Path:
    return _write(
        tmp_path, f"[object]\n{MESH}\n[execution]\n{hold}disturbances = [{{{disturbance}}}]\n"
    )


@pytest.mark.parametrize(
    "disturbance",
    [
        # start + duration <= hold_time, but shorter than one 0.5 ms step: the verdict's
        # Peaks raised "ValueError: min() arg is an empty sequence" (a traceback).
        "force = [0.1, 0, 0], start = 0.4999, duration = 0.0001",
        "force = [0.1, 0, 0], start = 0.5, duration = 0",
    ],
)
def test_a_disturbance_shorter_than_a_time_step_exits_2_with_one_line(
    tmp_path, capsys, disturbance
):
    path = _disturbance(tmp_path, disturbance)
    _one_line_error(
        capsys, ["run", path, "--out", tmp_path / "out"], "'execution.disturbances[0].duration'"
    )
    assert not (tmp_path / "out").exists()


def test_a_disturbance_of_one_time_step_at_the_end_of_the_hold_is_accepted(tmp_path):
    path = _disturbance(tmp_path, "force = [0.1, 0, 0], start = 0.4995, duration = 0.0005")
    (disturbance,) = load_scenario(path).settings.disturbances
    assert disturbance.duration == 0.0005


def test_a_disturbance_without_a_duration_is_refused_and_start_defaults_to_0(tmp_path):
    # It became duration 0: a push that never acted, and the run reported "held".
    with pytest.raises(InputError, match=r"'execution\.disturbances\[0\]\.duration' is missing"):
        load_scenario(_disturbance(tmp_path, "force = [0, 0, -50], start = 0.2"))
    path = _disturbance(tmp_path, "force = [0, 0, -1], duration = 0.1")
    (disturbance,) = load_scenario(path).settings.disturbances
    assert disturbance.start == 0.0 and disturbance.duration == 0.1


@pytest.mark.parametrize(
    ("disturbance", "fragment"),
    [
        ("force = [0, 0, -2e6], duration = 0.1", "'execution.disturbances[0].force': its magn"),
        ("torque = [1e6, 1e6, 0], duration = 0.1", "1.414e+06 N m, more than the force QP's"),
        ("force = [1, 0, 0], duration = -0.1", "expected a positive number, got -0.1"),
    ],
)
def test_disturbance_sizes_are_range_checked(tmp_path, disturbance, fragment):
    with pytest.raises(InputError) as caught:
        load_scenario(_disturbance(tmp_path, disturbance))
    assert fragment in str(caught.value)


def test_a_bad_mu_names_its_key_once(tmp_path):
    # "scenario key 'object.mu': scenario key 'object.mu': expected a positive number"
    for value in ("-1", "0", "1e100"):
        with pytest.raises(InputError) as caught:
            load_scenario(_write(tmp_path, f"[object]\n{MESH}\nmu = {value}\n"))
        assert str(caught.value).count("object.mu") == 1, caught.value


def test_angle_tolerance_is_in_degrees_like_the_plan_option(tmp_path):
    scenario = load_scenario(_write(tmp_path, f"[object]\n{MESH}\nangle_tolerance = 5\n"))
    assert scenario.angle_tolerance == pytest.approx(math.radians(5.0))
    assert load_scenario(_write(tmp_path, f"[object]\n{MESH}\n")).angle_tolerance is None
    zero = load_scenario(_write(tmp_path, f"[object]\n{MESH}\nangle_tolerance = 0\n"))
    assert zero.angle_tolerance == 0.0
    for value in ("90", "-1", "nan", "'5'"):
        with pytest.raises(InputError, match=r"'object\.angle_tolerance'"):
            load_scenario(_write(tmp_path, f"[object]\n{MESH}\nangle_tolerance = {value}\n"))
