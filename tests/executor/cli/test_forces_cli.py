"""``fcgrasp forces``: plan files written by hand, exit codes, JSON and text output."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
import trimesh

from executor.cli import main
from executor.forces.from_plan import force_problem
from executor.forces.solve import solve_forces
from executor.json_output import to_jsonable
from executor.plans.reader import Plan, read_plan
from fcgrasp.errors import InputError

A = 0.05
CONTACTS = [
    {"finger": 2, "face": 1, "point": [A, 0, 0], "normal": [-1, 0, 0]},
    {"finger": 1, "face": 0, "point": [-A, 0, 0], "normal": [1, 0, 0]},
    {"finger": 3, "face": 2, "point": [0, -A, 0], "normal": [0, 1, 0]},
]

OBJECTS = Path(__file__).resolve().parents[3] / "scenarios" / "objects"


OUTWARD = [(-1, 0, 0), (1, 0, 0), (0, -1, 0), (0, 1, 0), (0, 0, -1), (0, 0, 1)]
"""The cube's faces in id order: 0 at x = -A, 1 at x = +A, 2 at y = -A (as CONTACTS name them)."""


def write_cube(directory: Path) -> None:
    """cube.obj, the plans' mesh: 2 A wide, centred on the origin, faces numbered as OUTWARD."""
    cube = trimesh.creation.box(extents=[2 * A] * 3)
    side = [OUTWARD.index(tuple(n)) for n in np.rint(cube.face_normals).astype(int).tolist()]
    order = np.argsort(side, kind="stable")  # a face's id is the rank of its first triangle
    trimesh.Trimesh(cube.vertices, cube.faces[order], process=False).export(directory / "cube.obj")


def write_plan(tmp_path, grasp="default", **changes):
    grasp = {"contacts": CONTACTS} if grasp == "default" else grasp
    write_cube(tmp_path)  # object.source, found beside the plan as fcgrasp reach finds it
    document = {
        "schema": 1,
        "object": {"source": "cube.obj", "scale": 1.0, "center_of_mass": [0, 0, 0]},
        "mu": 0.5,
        "grasp": grasp,
        "grasps": [] if grasp is None else [grasp],  # as fcgrasp plan writes them
        **changes,
    }
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(document))
    return path


def run_json(capsys, *argv):
    code = main(["forces", *map(str, argv), "--json"])
    return code, json.loads(capsys.readouterr().out)


def test_json_forces_of_the_cube_follow_the_closed_form(tmp_path, capsys):
    code, document = run_json(capsys, write_plan(tmp_path), "--mass", 0.2)
    assert code == 0 and document["schema"] == 1 and document["status"] == "optimal"
    fingers = document["fingers"]
    assert [f["finger"] for f in fingers] == [1, 2, 3]  # sorted by finger, not file order
    weight, f_min, mu_s = 0.2 * 9.81, 0.5, 0.5 * 0.8
    normal = (weight / 2 + f_min / 2 * np.tan(np.pi / 8)) / mu_s
    np.testing.assert_allclose(fingers[0]["force"], [normal, -0.25, weight / 2], atol=1e-6)
    np.testing.assert_allclose(fingers[2]["force"], [0, 0.5, 0], atol=1e-6)
    assert document["residual"] < 1e-6 and document["capacity"] is None
    assert document["gravity"] == [0, 0, -9.81] and document["external_wrench"] == [0] * 6


def test_wrench_and_capacity_and_plot(tmp_path, capsys):
    plot = tmp_path / "capacity.png"
    code, document = run_json(
        capsys,
        write_plan(tmp_path),
        "--mass", 0.2, "--wrench", 0.5, 0, 0, 0, 0, 0.01, "--capacity",
        "--directions", 8, "--plot", plot, "--f-max", 15,
    )  # fmt: skip
    assert code == 0 and document["external_wrench"] == [0.5, 0, 0, 0, 0, 0.01]
    forces = np.array([f["force"] for f in document["fingers"]])
    np.testing.assert_allclose(forces.sum(axis=0), [-0.5, 0, 0.2 * 9.81], atol=1e-6)
    capacity = document["capacity"]
    assert len(capacity["force"]) == 8 and capacity["min_force"] > 0
    assert plot.read_bytes()[:4] == b"\x89PNG"


def strict_json(text: str):
    """json.loads refusing NaN and Infinity, which Python writes and reads but JSON lacks."""

    def refuse(name):
        raise ValueError(f"{name} is not JSON")

    return json.loads(text, parse_constant=refuse)


def test_json_keeps_twelve_significant_digits_not_twelve_decimals(tmp_path, capsys):
    # round(value, 12) printed a residual of 3.9e-16 N and a mass of 1e-13 kg as 0.0.
    code, document = run_json(capsys, write_plan(tmp_path), "--mass", "1e-13", "--f-min", "0")
    assert code == 0 and document["mass"] == 1e-13
    weight = document["fingers"][0]["force"][2] + document["fingers"][1]["force"][2]
    assert weight == pytest.approx(1e-13 * 9.81, rel=1e-9)
    assert to_jsonable([np.float64(1 / 3), -0.0, 3.9e-16, 123456789.123456789]) == [
        0.333333333333, 0.0, 3.9e-16, 123456789.123,
    ]  # fmt: skip


def test_f_max_inf_is_no_limit_and_null_in_json(tmp_path, capsys):
    # docs/forces.md: f_max = inf is "no limit"; it was printed as Infinity, which is not JSON.
    argv = ["forces", str(write_plan(tmp_path)), "--mass", "0.2", "--f-max", "inf"]
    assert main([*argv, "--capacity", "--directions", "8", "--json"]) == 0
    document = strict_json(capsys.readouterr().out)
    assert document["f_max"] == [None, None, None] and document["f_min"] == [0.5, 0.5, 0.5]
    capacity = document["capacity"]
    assert capacity["min_force"] is None  # unbounded: no finite force breaks it
    # limit_scale was 0.0 and a "weakest" direction was named among unbounded ones.
    assert capacity["limit_scale"] is None and capacity["min_force_direction"] is None
    assert capacity["holds_load"] is True


def test_plot_alone_draws_without_printing_the_capacity(tmp_path, capsys):
    plot = tmp_path / "c.png"
    argv = ["forces", str(write_plan(tmp_path)), "--mass", "0.2", "--directions", "8"]
    assert main([*argv, "--plot", str(plot)]) == 0
    out = capsys.readouterr().out
    assert plot.exists() and "direction" not in out and out.count("\n") == 7  # + "plot: ..."
    code, document = run_json(capsys, *argv[1:], "--plot", plot)
    assert code == 0 and document["capacity"] is None


def test_osqps_native_prints_stay_out_of_the_json(tmp_path, capfd):
    # All three fingers on the bottom face pushing up: OSQP's C code printed "Polishing not
    # needed - no active set detected at optimal point" to fd 1, before the JSON document.
    bottom = [[0.01, 0, -A], [-0.01, 0.01, -A], [-0.01, -0.01, -A]]
    contacts = [{"finger": i + 1, "point": p, "normal": [0, 0, 1]} for i, p in enumerate(bottom)]
    path = write_plan(tmp_path, grasp={"contacts": contacts})
    argv = ["forces", str(path), "--mass", "0.1", "--f-min", "0", "--f-max", "inf", "--json"]
    assert main(argv) == 0
    captured = capfd.readouterr()
    assert strict_json(captured.out)["status"] == "optimal" and captured.err == ""


@pytest.mark.parametrize(
    ("argv", "key", "value"),
    [
        (["--wrench", "0", "0", "-1e-1", "0", "0", "-2E-3"], "external_wrench",
         [0, 0, -0.1, 0, 0, -0.002]),
        (["--gravity", "0", "0", "-9.81e0"], "gravity", [0, 0, -9.81]),
        (["--gravity", "-.5", "0", "-9.81"], "gravity", [-0.5, 0, -9.81]),
    ],
)  # fmt: skip
def test_negative_numbers_in_any_notation_are_values(tmp_path, capsys, argv, key, value):
    # argparse read -1e-1 and -9.81e0 as options: "expected 6 arguments".
    code, document = run_json(capsys, write_plan(tmp_path), "--mass", 0.2, *argv)
    assert code == 0 and document[key] == value


def test_minus_inf_is_a_value_and_an_option_is_still_an_option(tmp_path, capsys):
    from executor.cli import build_parser

    # The widened pattern lives in argparse's private _negative_number_matcher: still read?
    forces = build_parser()._subparsers._group_actions[0].choices["forces"]
    assert forces._negative_number_matcher.match("-1e4")
    assert main(["forces", str(write_plan(tmp_path)), "--mass", "0.2", "--f-max", "-inf"]) == 2
    assert "argument" not in capsys.readouterr().err  # refused by the QP's check, not argparse
    with pytest.raises(SystemExit) as raised:
        main(["forces", str(write_plan(tmp_path)), "--mass", "0.2", "-e4"])
    assert raised.value.code == 2 and "unrecognized arguments: -e4" in capsys.readouterr().err


def test_f_max_too_low_exits_1_with_the_reason(tmp_path, capsys):
    code = main(["forces", str(write_plan(tmp_path)), "--mass", "0.2", "--f-max", "1"])
    out = capsys.readouterr().out
    assert code == 1 and out.startswith("infeasible: f_max = 1 N is too low")


def test_solvers_that_give_up_exit_3_not_1(tmp_path, capsys, monkeypatch):
    # "failed" (no solver answered a feasible problem) exited 1 like a valid "infeasible".
    import executor.forces.solve

    monkeypatch.setattr(
        executor.forces.solve, "_qpsolvers_solve", lambda *args: (None, "not found")
    )
    code, document = run_json(capsys, write_plan(tmp_path), "--mass", 0.2)
    assert code == 3 and document["status"] == "failed"
    assert document["reason"].startswith("solvers osqp and daqp did not find the forces")
    assert [a["solver"] for a in document["attempts"]] == ["osqp", "daqp", "osqp", "daqp"]


def test_plan_without_a_grasp_exits_1(tmp_path, capsys):
    code, document = run_json(capsys, write_plan(tmp_path, grasp=None), "--mass", 1)
    assert code == 1 and document["reason"] == "the plan has no grasp"


def test_plan_without_a_grasp_gives_the_plans_reason_as_check_does(tmp_path, capsys):
    # forces said "infeasible: the plan has no grasp", check "no grasp: ... (<its reason>)".
    # The regular tetrahedron at mu = 0.3: no set passes the orientation test (sin phi = 1/3).
    assert main(["plan", str(OBJECTS / "tetrahedron.stl"), "--mu", "0.3", "--json"]) == 1
    path = tmp_path / "plan.json"
    path.write_text(capsys.readouterr().out)
    expected = f"the plan has no grasp ({json.loads(path.read_text())['reason']})"
    assert (
        expected
        == "the plan has no grasp (no set of faces allows a force-closure grasp with mu = 0.3)"
    )
    assert main(["forces", str(path), "--mass", "0.1"]) == 1
    assert capsys.readouterr().out == f"no grasp: {expected}\n"
    code, document = run_json(capsys, path, "--mass", 0.1)
    assert code == 1 and document["status"] == "infeasible" and document["reason"] == expected
    assert main(["check", str(path)]) == 1
    assert capsys.readouterr().out == f"no grasp: {expected}\n"


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--mass", "-5"], "the mass must be a non-negative number of kg, got -5.0"),
        (["--f-min", "3", "--f-max", "2"], "f_min 3 N exceeds f_max 2 N"),
        (["--grasp", "1"], "--grasp 1: the plan has 0 grasp(s)"),
        (["--solver", "nope"], "QP solver 'nope' is not installed"),
        (["--plot", "absent/c.png"], "absent is not an existing directory"),
    ],
)
def test_plan_without_a_grasp_still_checks_the_input(tmp_path, capsys, argv, message):
    # A plan without a grasp exited 1 "the plan has no grasp" whatever the rest said.
    argv = [str(tmp_path / a) if a.startswith("absent") else a for a in argv]
    code = main(["forces", str(write_plan(tmp_path, grasp=None)), "--mass", "0.1", *argv])
    err = capsys.readouterr().err
    assert code == 2 and message in err and err.count("\n") == 1


@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs Linux's /proc")
def test_plot_path_that_cannot_be_created_is_exit_2_before_solving(tmp_path, capsys):
    # Permission bits do not tell (root writes anywhere but in /proc): the path is tried.
    for grasp in ("default", None):
        argv = ["forces", str(write_plan(tmp_path, grasp=grasp)), "--mass", "0.1"]
        assert main([*argv, "--plot", "/proc/fcgrasp-capacity.png"]) == 2
        err = capsys.readouterr().err
        assert err.startswith("fcgrasp: error: --plot /proc/fcgrasp-capacity.png: cannot write")
    plot = tmp_path / "kept-out.png"
    assert main([*argv, "--plot", str(plot)]) == 1 and not plot.exists()  # the probe cleans up


@pytest.mark.parametrize("normal", [[0, 0, 2], [0, 0, 0.5]])
def test_support_face_gravity_is_9_81_whatever_the_normals_length(tmp_path, capsys, normal):
    # [0, 0, 2] doubled g and [0, 0, 0] made the object weightless, silently.
    obj = {
        "source": "cube.obj",
        "center_of_mass": [0, 0, 0],
        "support_faces": [4],
        "faces": [{"id": 4, "normal": normal}],
    }
    code, document = run_json(capsys, write_plan(tmp_path, object=obj), "--mass", 0.2)
    assert code == 0 and document["gravity"] == [0.0, 0.0, -9.81]


def test_support_face_without_a_direction_is_exit_2(tmp_path, capsys):
    obj = {
        "source": "cube.obj",
        "center_of_mass": [0, 0, 0],
        "support_faces": [4],
        "faces": [{"id": 4, "normal": [0, 0, 0]}],
    }
    code = main(["forces", str(write_plan(tmp_path, object=obj)), "--mass", "0.2"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert "object.faces[0].normal must be a non-zero finite normal, got [0.0, 0.0, 0.0]" in err


def test_a_script_builds_the_clis_problem_from_the_plan(tmp_path, capsys):
    # Scripts had to call executor.cli.forces.problem_from_plan (the CLI's private helper).
    path = write_plan(tmp_path)
    problem = force_problem(read_plan(path), mass=0.2, f_max=15.0)
    _, document = run_json(capsys, path, "--mass", 0.2, "--f-max", 15)
    forces = [f["force"] for f in document["fingers"]]
    np.testing.assert_allclose(solve_forces(problem).forces, forces, atol=1e-12)
    assert problem.fingers == (1, 2, 3) and problem.f_max.tolist() == [15.0] * 3
    assert force_problem(read_plan(write_plan(tmp_path, grasp=None)), mass=1) is None
    with pytest.raises(InputError, match="plan: missing key 'mu'"):
        force_problem(Plan(str(tmp_path / "cube.obj"), 1.0, ()), mass=0.2)


def test_a_script_overrides_the_plans_mu_and_centre_of_mass(tmp_path):
    # A sweep over mu: "TypeError: ForceProblem.__init__() got multiple values for argument 'mu'".
    plan = read_plan(write_plan(tmp_path))
    problem = force_problem(plan, mass=0.2, mu=0.8, center_of_mass=[0, 0, 0.01])
    assert problem.mu == 0.8 and problem.center_of_mass.tolist() == [0, 0, 0.01]
    assert force_problem(plan, mass=0.2, mu=None).mu == 0.5  # None: the plan's
    with pytest.raises(InputError, match="mu must be a number, got 'x'"):
        force_problem(plan, mass=0.2, mu="x")


@pytest.mark.parametrize(
    ("setting", "message"),
    [
        ({"points": [[0, 0, 0]] * 3}, "points come from the plan's grasp, not a setting"),
        ({"fingers": (3, 2, 1)}, "problem.replace(fingers=...) changes them"),
        ({"mus": 0.8}, "unknown setting(s) mus; the settings are mu, center_of_mass, mass"),
    ],
)
def test_a_script_setting_that_is_no_setting_is_an_input_error(tmp_path, setting, message):
    plan = read_plan(write_plan(tmp_path))
    with pytest.raises(InputError, match=re.escape(message)):
        force_problem(plan, mass=0.2, **setting)


def test_text_table_lists_the_fingers(tmp_path, capsys):
    code = main(["forces", str(write_plan(tmp_path)), "--mass", "0.2", "--solver", "daqp"])
    out = capsys.readouterr().out
    assert code == 0 and out.startswith("optimal (daqp")
    assert out.count("\n") == 6  # summary, header, rule, three fingers


def test_text_table_of_a_finger_that_does_not_press(tmp_path, capsys):
    # With --f-min 0 the thumb carries nothing: its row read "7.479e-17 ... -4.255e-17  None".
    code = main(["forces", str(write_plan(tmp_path)), "--mass", "0.2", "--f-min", "0"])
    table = capsys.readouterr().out.splitlines()[1:]
    assert code == 0 and re.split(r"\s{2,}", table[-1]) == [
        "3", "[0, 0, 0]", "0", "0", "0", "n/a (f_n = 0)",
    ]  # fmt: skip
    assert not any("None" in line or "e-" in line for line in table)


@pytest.mark.parametrize(
    ("plan_changes", "argv", "message"),
    [
        ({"mu": "lots"}, [], "malformed"),
        ({"object": {"source": "cube.obj"}}, [], "missing key 'center_of_mass'"),
        ({"schema": 2}, [], "plan.json: unsupported schema 2, expected 1"),
        ({"schema": None}, [], "unsupported schema null"),
        ({}, ["--f-min", "5", "--f-max", "2"], "f_min 5 N exceeds f_max 2 N"),
        # Against the default f_max: the message blamed f_max and gave only its values.
        ({}, ["--f-min", "30"], "fcgrasp: error: f_min 30 N exceeds f_max 20 N\n"),
        ({}, ["--f-max", "-1"], "f_max must be positive, got -1 N"),
        # np.ptp of [-inf, -inf, -inf] is NaN: "got [-inf, -inf, -inf] N".
        ({}, ["--f-max=-inf"], "fcgrasp: error: f_max must be positive, got -inf N\n"),
        # "reaches 1e+06 N ... at most 1e+06" for a load just above the limit.
        ({}, ["--wrench", "1000000.981", "0", "0", "0", "0", "0"], "reaches 1000000.981 N"),
        ({}, ["--solver", "nope"], "not installed"),
        ({}, ["--directions", "2", "--capacity"], "--directions"),
        # JSON numbers only: "0.5" and true were converted to 0.5 and 1.0.
        ({"mu": "0.5"}, [], "malformed value: 'mu' must be a number, got \"0.5\""),
        ({"mu": True}, [], "'mu' must be a number, got true"),
        ({"object": {"center_of_mass": [0, 0, "0"]}}, [], "object.center_of_mass must be a"),
        ({"grasps": [[1, 2]]}, [], "grasps must be a list of objects, got [[1, 2]]"),
        # Out of the QP's range: OSQP raised (a traceback) on these.
        ({"mu": 1e100}, [], "mu must be a positive number up to 1000, got 1e+100"),
        ({}, ["--mass", "1e300"], "the load (weight and external wrench) reaches 9.81e+300 N"),
        ({}, ["--wrench", "1e300", "0", "0", "0", "0", "0"], "the force QP takes at most 1e+06"),
        ({}, ["--cone-sides", "1000"], "the friction pyramid's sides must be an integer >= 3 and"),
        # 100000 directions ran for many minutes.
        ({}, ["--directions", "5000", "--capacity"], "--directions must be from 4 to 4096"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, plan_changes, argv, message):
    path = write_plan(tmp_path, **plan_changes)
    code = main(["forces", str(path), "--mass", "0.2", *argv])
    err = capsys.readouterr().err
    assert code == 2 and message in err and err.count("\n") == 1


def test_wrong_fingers_and_missing_file_are_exit_2(tmp_path, capsys):
    grasp = {"contacts": [{**c, "finger": 1} for c in CONTACTS]}
    assert main(["forces", str(write_plan(tmp_path, grasp=grasp)), "--mass", "1"]) == 2
    assert main(["forces", str(tmp_path / "none.json"), "--mass", "1"]) == 2
    assert "no such file" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            {"point": [A + 0.005, 0, 0]},
            "the contact [0.055, 0.0, 0.0] with normal [-1.0, 0.0, 0.0] is not on its face of "
            "the mesh at scale 1 (face 1: 5 mm off it, normal 0 deg from its inward normal",
        ),
        ({"point": [A, 0.07, 0]}, "is not on its face of the mesh at scale 1 (face 1: 20 mm"),
        ({"normal": [-0.99, 0.141, 0]}, "normal 8.11 deg from its inward normal; at most"),
        ({"face": 2}, "is not on its face of the mesh at scale 1 (face 2: 50 mm off it"),
        ({"face": 9}, "grasps[0] finger 2: face 9 does not exist (faces are 0..5)"),
    ],
)
def test_a_contact_off_the_mesh_is_exit_2_as_in_reach(tmp_path, capsys, change, message):
    # A plan edited by hand, its fingertip off the object, got forces (exit 0); reach said
    # this (executor.plans.mesh.check_contacts), forces now loads the plan's mesh too.
    path = write_plan(tmp_path, grasp={"contacts": [{**CONTACTS[0], **change}, *CONTACTS[1:]]})
    code = main(["forces", str(path), "--mass", "0.2"])
    captured = capsys.readouterr()
    assert code == 2 and captured.out == "" and captured.err.count("\n") == 1
    assert captured.err.startswith(f"fcgrasp: error: {path}: grasps[0] finger 2: ")
    assert message in captured.err


def test_a_plan_is_read_as_reach_reads_it_its_normals_unit(tmp_path, capsys):
    # The QP normalised [-2, 0, 0]; reach refuses it, and forces checks the plan as reach.
    path = write_plan(
        tmp_path, grasp={"contacts": [{**CONTACTS[0], "normal": [-2, 0, 0]}, *CONTACTS[1:]]}
    )
    assert main(["forces", str(path), "--mass", "0.2"]) == 2
    err = capsys.readouterr().err
    assert "grasps[0]: the normal of finger 2 has length 2; a unit vector" in err


def test_a_plan_at_another_scale_than_its_mesh_is_exit_2(tmp_path, capsys):
    obj = {"source": "cube.obj", "scale": 2.0, "center_of_mass": [0, 0, 0]}
    code = main(["forces", str(write_plan(tmp_path, object=obj)), "--mass", "0.2"])
    err = capsys.readouterr().err
    assert code == 2 and "finger 1: the contact [-0.05, 0.0, 0.0]" in err
    assert "is not on its face of the mesh at scale 2 (face 0: 50 mm off it" in err


@pytest.mark.parametrize("grasp", ["default", None])
def test_a_plan_whose_mesh_is_missing_is_exit_2_as_in_reach(tmp_path, capsys, grasp):
    # Without the mesh nothing says the contacts are on the object: bad input, reach's line,
    # with a grasp or without one (bad input is exit 2 before any answer).
    path = write_plan(tmp_path, grasp=grasp)
    (tmp_path / "cube.obj").unlink()
    code = main(["forces", str(path), "--mass", "0.2"])
    err = capsys.readouterr().err
    assert code == 2 and err == (
        f"fcgrasp: error: {path}: object.source cube.obj: no such file (nor {tmp_path}/cube.obj)\n"
    )
    assert main(["reach", str(path)]) == 2 and capsys.readouterr().err == err


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"finger": 1.7}, "grasps[0].contacts[1].finger must be an integer, got 1.7"),
        ({"finger": "2"}, 'grasps[0].contacts[1].finger must be an integer, got "2"'),
        ({"finger": True}, "grasps[0].contacts[1].finger must be an integer, got true"),
        ({"point": [0, 0, "0"]}, 'contacts[1].point must be a number, got "0" at point[2]'),
        ({"point": [[0, 0, 0]]}, "grasps[0].contacts[1].point must be a list of 3 numbers"),
        ({"normal": [1e300, 1e300, 0]}, "a contact normal is too long to normalise"),
    ],
)
def test_malformed_contacts_are_one_line_and_exit_2(tmp_path, capsys, change, message):
    contacts = [CONTACTS[0], {**CONTACTS[1], **change}, CONTACTS[2]]
    path = write_plan(tmp_path, grasp={"contacts": contacts})
    code = main(["forces", str(path), "--mass", "0.2"])
    err = capsys.readouterr().err
    assert code == 2 and message in err and err.count("\n") == 1 and "Traceback" not in err


def test_plot_into_a_directory_or_a_missing_one_is_exit_2(tmp_path, capsys):
    path = write_plan(tmp_path)
    for plot, message in [
        (tmp_path, "is a directory, expected a picture file name"),
        (tmp_path / "absent" / "c.png", "absent is not an existing directory"),
    ]:
        code = main(["forces", str(path), "--mass", "0.2", "--plot", str(plot)])
        err = capsys.readouterr().err
        assert code == 2 and message in err and err.count("\n") == 1


@pytest.mark.parametrize(
    ("name", "magic"),
    [
        ("c.jpg", b"\xff\xd8\xff"),
        ("c.JPEG", b"\xff\xd8\xff"),
        ("c.pdf", b"%PDF"),
        ("c.svg", b"<?xml"),
    ],
)
def test_plot_format_follows_the_suffix(tmp_path, capsys, name, magic):
    # A PNG was written into c.jpg whatever the suffix said.
    plot = tmp_path / name
    argv = ["forces", str(write_plan(tmp_path)), "--mass", "0.2", "--directions", "8"]
    assert main([*argv, "--plot", str(plot)]) == 0
    assert plot.read_bytes().startswith(magic)
    assert capsys.readouterr().out.endswith(f"plot: {plot}\n")


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("c.xyz", "c.xyz: cannot write a '.xyz' picture; use .png, .jpg, .jpeg, .pdf or .svg"),
        ("c.raw", "cannot write a '.raw' picture"),  # matplotlib's raw RGBA: no picture
        ("c", "c: no suffix to name the format; use .png"),
    ],
)
def test_plot_with_another_suffix_is_exit_2_before_solving(tmp_path, capsys, name, message):
    plot = tmp_path / name
    code = main(["forces", str(write_plan(tmp_path)), "--mass", "0.2", "--plot", str(plot)])
    captured = capsys.readouterr()
    assert code == 2 and captured.out == "" and not plot.exists()
    assert captured.err.startswith("fcgrasp: error: --plot ") and message in captured.err
    assert captured.err.count("\n") == 1


def _planned(tmp_path, capsys, mesh: str, *extra) -> Path:
    assert main(["plan", str(OBJECTS / mesh), "--mu", "0.5", "--top", "3", "--json", *extra]) == 0
    path = tmp_path / "plan.json"
    path.write_text(capsys.readouterr().out)
    return path


def test_grasp_k_solves_the_plans_kth_grasp(tmp_path, capsys):
    # forces always solved the plan's best grasp, whichever one reach had found reachable.
    path = _planned(tmp_path, capsys, "box.obj")
    plan = json.loads(path.read_text())
    code, document = run_json(capsys, path, "--mass", 0.2, "--grasp", 1)
    assert code == 0
    planned = {c["finger"]: c["point"] for c in plan["grasps"][1]["contacts"]}
    for finger in document["fingers"]:
        assert finger["point"] == pytest.approx(planned[finger["finger"]])
    assert main(["forces", str(path), "--mass", "0.2", "--grasp", "3"]) == 2
    assert "--grasp 3: the plan has 3 grasp(s), numbered 0..2" in capsys.readouterr().err


def test_gravity_follows_the_plans_support_face(tmp_path, capsys):
    # The wedge planned resting on its slope (face 1), as its scenario's "auto" pose puts
    # it: forces took gravity along the mesh's -z, not the one the run balances.
    path = _planned(tmp_path, capsys, "wedge.off", "--support-face", "1")
    plan = json.loads(path.read_text())
    (slope,) = [face for face in plan["object"]["faces"] if face["id"] == 1]
    code, document = run_json(capsys, path, "--mass", 0.0672)
    assert code == 0
    assert document["gravity"] == pytest.approx([-9.81 * n for n in slope["normal"]])
    code, given = run_json(capsys, path, "--mass", 0.0672, "--gravity", 0, 0, -9.81)
    assert given["gravity"] == [0.0, 0.0, -9.81]


def test_the_fallback_named_is_the_one_at_the_margin_that_answered():
    # osqp and daqp both failed at margin 0.2, then osqp solved at margin 0: the text said
    # "osqp: solved after daqp: not found", of a daqp that never ran at that margin.
    from types import SimpleNamespace

    from executor.cli.forces import _fallback

    attempts = ((0.2, "osqp", "not found"), (0.2, "daqp", "not found"), (0.0, "osqp", "solved"))
    relaxed = SimpleNamespace(attempts=attempts, solver="osqp", margin_used=0.0)
    assert _fallback(relaxed) == ""
    rescued = SimpleNamespace(
        attempts=((0.2, "osqp", "maximum iterations reached"), (0.2, "daqp", "solved")),
        solver="daqp",
        margin_used=0.2,
    )
    assert _fallback(rescued) == " after osqp: maximum iterations reached"
