"""End to end: short box and tetrahedron scenarios are held through a push; the too-heavy one
stops at the forces and the pushed-too-hard one is dropped, each with why."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import trimesh

from executor.cli import main

ROOT = Path(__file__).resolve().parents[3]
OBJECTS = ROOT / "scenarios" / "objects"


def _short(tmp_path: Path, mesh: str, extra: str = "", execution: str = "") -> Path:
    path = tmp_path / f"{Path(mesh).stem}.toml"
    path.write_text(
        f'name = "short"\n[object]\nmesh = "{(OBJECTS / mesh).as_posix()}"\n{extra}'
        f"[execution]\nhold_time = 0.3\nlift_height = 0.05\n{execution}"
    )
    return path


PUSH = "disturbances = [{force = [0.8, 0, 0], start = 0.05, duration = 0.15}]\n"
"""The shipped box scenario's lateral push (half its squeeze capacity), shortened."""


@pytest.fixture(scope="module")
def box_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("box")
    out = tmp / "out"
    code = main(["run", str(_short(tmp, "box.obj", execution=PUSH)), "--out", str(out)])
    return code, out


def test_box_is_held_and_every_file_is_written(box_run):
    code, out = box_run
    assert code == 0
    for name in ("plan.json", "reach.json", "forces.json", "result.json", "log.jsonl",
                 "grasp.png"):  # fmt: skip
        assert (out / name).stat().st_size > 0, name
    # PyBullet's binary state logs only when the scenario asks (execution.state_logs)
    assert not (out / "pybullet_robot.bin").exists()
    assert not (out / "pybullet_contacts.bin").exists()
    result = json.loads((out / "result.json").read_text())
    assert result["schema"] == 1 and result["held"] is True and result["reason"] is None
    assert set(result["phases"]) == {"settle", "close", "squeeze", "lift", "hold"}
    # it rests on its own bottom face, not on a collision margin (it rose 1 mm)
    assert result["phases"]["settle"]["object_displacement"] < 1e-4
    # the object rose with the hand and stayed in it
    assert result["phases"]["lift"]["object_displacement"] == pytest.approx(0.05, abs=0.005)
    assert result["phases"]["hold"]["relative_to_hand"] < 0.002
    assert {"f1_tip", "f2_tip", "th_tip"} <= set(result["touched_links"])
    (push,) = result["disturbances"]
    assert 0 < push["load_squeeze"] < 1  # within what the planned forces resist
    assert 0 < push["max_relative_to_hand"] < 0.005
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
    # The box's grasp 0 puts the palm under the table as planned; swapped, it is reached
    # before grasp 1 (grasp 1 as planned was executed when every grasp came first).
    assert reach["grasp_index"] == 0 and reach["fingers_swapped"] is True
    assert reach["tried_swapped"] == [t["fingers_swapped"] for t in reach["tried"]]
    assert forces["status"] == "optimal" and len(forces["fingers"]) == 3
    assert plan["grasps"] and plan["mu"] == 0.5


def test_a_mesh_defect_is_warned_of_once(tmp_path, capsys):
    # Reach loads the mesh again: "fixed inconsistent triangle winding" was printed twice.
    box = trimesh.creation.box(extents=[0.06, 0.04, 0.03])
    box.apply_translation([0, 0, 0.015])
    triangles = box.faces.copy()
    triangles[[0, 3, 5]] = triangles[[0, 3, 5], ::-1]
    mesh = tmp_path / "flipped.obj"
    trimesh.Trimesh(box.vertices, triangles, process=False).export(mesh)
    scenario = tmp_path / "flipped.toml"  # too heavy for f_max: it stops after reach
    scenario.write_text(f'[object]\nmesh = "{mesh.as_posix()}"\nmass = 2.0\n[hand]\nf_max = 1.0\n')
    assert main(["run", str(scenario), "--out", str(tmp_path / "out")]) == 1
    captured = capsys.readouterr()
    assert "forces infeasible" in captured.out
    assert captured.err == f"fcgrasp: warning: {mesh}: fixed inconsistent triangle winding\n"


def test_too_heavy_scenario_is_infeasible_with_the_reason(tmp_path, capsys):
    code = main(["run", str(ROOT / "scenarios" / "too_heavy.toml"), "--out", str(tmp_path)])
    assert code == 1
    printed = capsys.readouterr().out
    assert "infeasible" in printed and "f_max" in printed
    result = json.loads((tmp_path / "result.json").read_text())
    assert result["held"] is False and result["stage"] == "forces"
    assert "too low" in result["reason"]


def test_a_default_mass_too_heavy_for_the_qp_stops_before_the_output_exists(tmp_path, capsys):
    # The 5 cm cube scaled x200 is 1000 m^3: 7e5 kg of wood, 6.9e6 N > the QP's 1e6 N.
    scenario = _short(tmp_path, "cube.stl", extra="scale = 200\n")
    out = tmp_path / "out"
    code = main(["run", str(scenario), "--out", str(out)])
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "the default mass (1000 m^3 of wood): 700000 kg weighs 6.867e+06 N" in err
    assert not out.exists()


def test_tetrahedron_is_held_by_its_fingertips_alone(tmp_path):
    """The thumb's distal joint is 4 deg from its limit at the grasp: the approach must not
    swing the thumb round (it once started 83 mm from its contact and swept its distal
    phalanx through the object, which was then pushed out of the hand)."""
    push = "disturbances = [{force = [0, 0.2, 0], start = 0.05, duration = 0.15}]\n"
    path = _short(tmp_path, "tetrahedron.stl", execution=push)
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 0
    result = json.loads((tmp_path / "out" / "result.json").read_text())
    assert result["held"] and set(result["touched_links"]) == {"f1_tip", "f2_tip", "th_tip"}
    approach = result["approach"]
    assert approach["ok"] and min(approach["retraction_mm"]) > 5.0
    assert approach["stopped"][2] != "retracted"  # the thumb cannot open the full 20 mm
    assert result["phases"]["close"]["relative_to_hand"] < 1e-4  # nothing touched it closing


def test_l_extrusion_is_touched_by_the_fingertips_alone(tmp_path):
    """Finger 1's distal phalanx is 1.4 mm from the L at the grasp: PyBullet once saw 2 mm
    less (collision margins) and the phalanx pressed on the object from the squeeze on."""
    path = _short(tmp_path, "l_extrusion.obj")
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 0
    result = json.loads((tmp_path / "out" / "result.json").read_text())
    assert result["grasp"]["index"] == 0 and not result["grasp"]["fingers_swapped"]
    assert set(result["touched"]) == {"f1_tip", "f2_tip", "th_tip"}
    assert {link["first_phase"] for link in result["touched"].values()} == {"squeeze"}


def test_a_grasp_without_a_clear_approach_is_rejected_at_reach():
    """Fingers that cannot open 15 cm out of their contacts: the reach stage says so."""
    from executor.hand.model import default_hand
    from executor.plans.reader import from_planner
    from executor.scenario.run import reach_and_approach, support_faces_at
    from executor.sim.types import SimSettings
    from fcgrasp.loading import load_polyhedron
    from fcgrasp.planner import plan

    polyhedron = load_polyhedron(OBJECTS / "tetrahedron.stl")
    polyhedron = polyhedron.with_support_faces(support_faces_at(polyhedron, np.eye(4)))
    settings = SimSettings(open_distance=0.15, approach_gap=0.15)
    planned = from_planner(plan(polyhedron, 0.5), scale=1.0)
    chosen, tried, *_ = reach_and_approach(default_hand(), planned, None, settings)
    assert chosen is None
    first = tried[0]
    assert not first.fingers_swapped
    assert first.reason.startswith("no clear approach: finger 1 retracts only")
    # Each grasp as planned, then swapped, before the next grasp.
    assert [r.fingers_swapped for r in tried] == [False, True] * (len(tried) // 2)
    assert [r.grasp_index for r in tried] == [k for k in range(len(tried) // 2) for _ in "ab"]


def test_pushed_too_hard_the_box_is_dropped_with_the_reason(tmp_path, capsys):
    code = main(["run", str(ROOT / "scenarios" / "push_too_hard.toml"), "--out", str(tmp_path)])
    assert code == 1
    captured = capsys.readouterr()
    assert "dropped" in captured.out
    (warning,) = captured.err.splitlines()  # one line, the CLI's form of a project warning
    assert warning.startswith("fcgrasp: warning: scenario 'push_too_hard': execution.disturb")
    result = json.loads((tmp_path / "result.json").read_text())
    assert "it fell: it ended on the table" in result["reason"]
    assert result["stage"] == "simulate" and not result["held"]
    (push,) = result["disturbances"]
    assert push["load_squeeze"] > 50  # 54 times what the planned squeeze resists
    assert push["load_limit"] > 1  # and more than any squeeze within f_max would
    assert push["max_relative_to_hand"] > 0.01
    assert result["phases"]["lift"]["relative_to_hand"] < 0.002  # held until the push


@pytest.mark.parametrize(
    ("scenario", "warned"),
    [
        ("box.toml", []),  # both disturbances at half the squeeze capacity
        ("push_too_hard.toml", ["execution.disturbances[0] (force [0, 0, -25] N, torque [0, 0, "
                                "0] N m) is 53.9 times what the planned squeeze resists"]),
    ],
)  # fmt: skip
def test_a_disturbance_the_squeeze_cannot_resist_is_warned_of_before_the_simulation(
    tmp_path, monkeypatch, scenario, warned
):
    # The run's first word of it was "dropped: ... relative to the hand", after the simulation.
    import warnings

    import executor.sim.run_loop
    from executor.forces.disturbance_margin import DisturbanceWarning
    from executor.scenario.file import load_scenario
    from executor.scenario.run import run_scenario

    class Simulated(Exception):
        """The simulation was reached: stop there, with the warnings issued so far."""

    def simulate(*args, **kwargs):
        raise Simulated([str(w.message) for w in caught if w.category is DisturbanceWarning])

    monkeypatch.setattr(executor.sim.run_loop, "simulate", simulate)
    with warnings.catch_warnings(record=True) as caught, pytest.raises(Simulated) as reached:
        warnings.simplefilter("always")
        run_scenario(load_scenario(ROOT / "scenarios" / scenario), tmp_path)
    (before,) = reached.value.args
    assert len(before) == len(warned)
    for message, expected in zip(before, warned, strict=True):
        assert message.startswith(f"scenario {Path(scenario).stem!r}: {expected}")


def test_a_run_removes_the_previous_runs_files_and_nothing_else(tmp_path, capsys):
    # A run that stopped earlier left the last run's grasp.png, logs and a result saying held.
    out = tmp_path / "out"
    out.mkdir()
    (out / "result.json").write_text('{"schema": 1, "held": true}\n')
    for name in ("grasp.png", "log.jsonl", "pybullet_robot.bin", "pybullet_contacts.bin"):
        (out / name).write_text("old run\n")
    (out / "notes.txt").write_text("mine\n")
    (out / "grasp.png.bak").write_text("mine\n")
    code = main(["run", str(ROOT / "scenarios" / "too_heavy.toml"), "--out", str(out)])
    assert code == 1  # stops at the forces: no simulation files of its own
    result = json.loads((out / "result.json").read_text())
    assert result["held"] is False and result["stage"] == "forces"
    for name in ("grasp.png", "log.jsonl", "pybullet_robot.bin", "pybullet_contacts.bin"):
        assert not (out / name).exists(), name
    assert {p.name for p in out.iterdir()} == {
        "plan.json", "reach.json", "forces.json", "result.json", "notes.txt", "grasp.png.bak",
    }  # fmt: skip
    (out / "grasp.png").mkdir()  # a directory where a run writes a file: not removed
    assert main(["run", str(ROOT / "scenarios" / "too_heavy.toml"), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "grasp.png is a directory" in err


@pytest.mark.parametrize(
    ("pose", "message"),
    [
        # 10 s of IK, then a 3 KB "unreachable" reason
        ("[0, 0, -0.1, 0, 0, 0]", "lowest point 100.0 mm below the table z = 0"),
        # it fell in the settle and was reported "dropped"
        ("[0, 0, 0.05, 0, 0, 0]", "lowest point 50.0 mm above the table z = 0"),
        # R = Rz(yaw) Ry(pitch) Rx(roll): pitched 90 deg the box's 5 cm half-length is vertical
        ("[0, 0, 0.03, 0, 1.5707963267948966, 0]", "lowest point 20.0 mm below the table"),
    ],
)
def test_a_pose_off_the_table_exits_2_before_any_work(tmp_path, capsys, pose, message):
    path = _short(tmp_path, "box.obj", extra=f"pose = {pose}\n")
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out)]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.count("\n") == 1
    assert f"scenario key 'object.pose': puts the object's {message}" in captured.err
    assert not out.exists()


@pytest.mark.parametrize(
    ("pose", "touches", "off"),
    [
        # tilted 0.2 rad onto an edge: it toppled in the settle and was reported held
        ("[0, 0, 0.005960079923851837, 0.2, 0, 0]", "along one edge", 25.4),
        # on a corner
        ("[0, 0, 0.031, 0.6, 0.3, 0]", "at one vertex", 40.2),
    ],
)
def test_a_pose_that_would_topple_exits_2_before_any_work(tmp_path, capsys, pose, touches, off):
    path = _short(tmp_path, "box.obj", extra=f"pose = {pose}\n")
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and not out.exists()
    assert (
        f"scenario key 'object.pose': not statically stable: the object touches the table "
        f"{touches} and its centre of mass is not strictly over it ({off:.1f} mm outside;"
    ) in err


def test_a_pose_within_a_millimetre_of_the_table_is_taken_with_its_support_face(tmp_path):
    from executor.scenario.file import load_scenario
    from executor.scenario.run import TABLE_TOLERANCE, object_pose, support_faces_at
    from fcgrasp.loading import load_polyhedron

    polyhedron = load_polyhedron(OBJECTS / "box.obj")  # 10 x 6 x 4 cm, z from 0 to 0.04
    for pose in ("[0.1, 0, 0.0008, 0, 0, 0.3]", "[0, 0, 0.0498, 0, 1.5707963267948966, 0]"):
        scenario = load_scenario(_short(tmp_path, "box.obj", extra=f"pose = {pose}\n"))
        placed = object_pose(scenario, polyhedron)
        (face,) = support_faces_at(polyhedron, placed, tolerance=TABLE_TOLERANCE)
        assert (placed[:3, :3] @ polyhedron.faces[face].normal)[2] == pytest.approx(1.0)


def test_the_scenarios_angle_tolerance_reaches_the_mesh_loader(tmp_path, monkeypatch):
    import fcgrasp.loading
    from fcgrasp.errors import InputError
    from fcgrasp.faces import DEFAULT_ANGLE_TOLERANCE

    seen = []

    def loader(path, scale=1.0, angle_tolerance=None):
        seen.append(angle_tolerance)
        raise InputError("stop here")

    monkeypatch.setattr(fcgrasp.loading, "load_polyhedron", loader)
    for extra in ("angle_tolerance = 5\n", ""):
        path = _short(tmp_path, "box.obj", extra=extra)
        assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    assert seen == [pytest.approx(np.radians(5.0)), DEFAULT_ANGLE_TOLERANCE]


def test_the_summary_gives_the_rise_from_the_resting_pose_not_the_frames_height():
    # It printed "rose to z = 0.314 m" for a mesh whose origin stood 0.21 m up after a
    # 0.1 m lift: the height of the mesh frame's origin, not how far the object rose.
    from executor.cli.run import summary_line
    from executor.scenario.run import RunOutcome

    pose = [[1, 0, 0, 0.5], [0, 1, 0, 0.3], [0, 0, 1, 0.214], [0, 0, 0, 1]]
    hold = {"object_xyz_end": [0.5, 0.3, 0.314]}
    hold.update(max_relative_to_hand=0.00011, max_relative_to_hand_deg=8.34)
    lift = {"max_relative_to_hand": 0.0002, "max_relative_to_hand_deg": 1.0}
    phases = {"lift": lift, "hold": hold}
    result = {"grasp": {"index": 0}, "phases": phases, "object_pose": pose}
    result["timing"] = {"total": 3.0}
    line = summary_line("floating", RunOutcome(0, True, None, result))
    # The peaks over lift and hold against the limits: a turn of 8.3 of 10 deg shows.
    assert line == (
        "floating: held (grasp 0, object moved up to 0.20 mm and 8.3 deg in the hand during "
        "lift and hold, limits 10 mm, 10 deg; 100 mm above where it rested at the end; run "
        "3.00 s)"
    )


def _issue19_tetrahedron(tmp_path: Path, mass: float, hold_time: float) -> Path:
    """Issue 19's regular tetrahedron (edge 14 cm, on a face), μ 0.5, f_max 20 N."""
    vertices = 0.05 * np.array([(1, 1, 1), (1, -1, -1), (-1, 1, -1), (-1, -1, 1)], dtype=float)
    trimesh.convex.convex_hull(vertices).export(tmp_path / "regular.stl")
    path = tmp_path / "regular.toml"
    path.write_text(
        f'[object]\nmesh = "regular.stl"\nmu = 0.5\nmass = {mass}\n[hand]\nf_max = 20.0\n'
        f"[execution]\nhold_time = {hold_time}\n"
    )
    return path


def test_the_regular_tetrahedron_squeezed_near_f_max_stays_still_in_the_hand(tmp_path):
    # Issue 19: at 0.1 kg the QP keeps its margin with 18.1 N a finger; with fingertips of
    # 116 N/m across the finger the object turned in the hand about the palm normal from the
    # lift on (x2.7 every 0.2 s: 8 mm and 9.7 deg 0.5 s into the hold) and fell at 0.8 s.
    path = _issue19_tetrahedron(tmp_path, 0.1, 0.7)
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 0
    result = json.loads((tmp_path / "out" / "result.json").read_text())
    forces = json.loads((tmp_path / "out" / "forces.json").read_text())
    assert forces["margin_used"] == 0.2
    assert min(f["planned_normal"] for f in result["fingers"]) > 17.0  # near f_max
    hold = result["phases"]["hold"]
    assert hold["max_relative_to_hand"] < 1e-3 and hold["max_relative_to_hand_deg"] < 1.0


def test_forces_without_the_friction_margin_are_warned_of_before_the_simulation(
    tmp_path, monkeypatch
):
    # At 0.15 kg the tetrahedron's margin 0.2 needs more than f_max: the QP keeps margin 0.
    import warnings

    import executor.sim.run_loop
    from executor.forces.disturbance_margin import MarginWarning
    from executor.scenario.file import load_scenario
    from executor.scenario.run import run_scenario

    class Simulated(Exception):
        """The simulation was reached."""

    def simulate(*args, **kwargs):
        raise Simulated([str(w.message) for w in caught if w.category is MarginWarning])

    monkeypatch.setattr(executor.sim.run_loop, "simulate", simulate)
    path = _issue19_tetrahedron(tmp_path, 0.15, 0.5)
    with warnings.catch_warnings(record=True) as caught, pytest.raises(Simulated) as reached:
        warnings.simplefilter("always")
        run_scenario(load_scenario(path), tmp_path / "out")
    (before,) = reached.value.args
    assert before == [
        "scenario 'regular': no fingertip forces within f_max keep the friction margin 0.2 of "
        "mu = 0.5; the planned forces keep 0, on the edge of slipping: the object may slip in "
        "the hand"
    ]


def test_the_squeeze_is_chosen_for_the_scenarios_push_where_f_max_allows(tmp_path):
    # Pushed down with 1.5 times its weight the box was dropped: the least squeeze resisted
    # 0.46 N of it (load_squeeze 5.39). Chosen for the push it resists it with room.
    push = "disturbances = [{force = [0, 0, -2.5], start = 0.05, duration = 0.2}]\n"
    path = _short(tmp_path, "box.obj", extra="mu = 0.5\n", execution=push)
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 0
    result = json.loads((tmp_path / "out" / "result.json").read_text())
    (load,) = result["disturbances"]
    assert load["load_squeeze"] < 1.0 and load["max_relative_to_hand"] < 2e-3
