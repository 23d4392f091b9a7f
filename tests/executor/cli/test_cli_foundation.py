"""The foundation commands `fcgrasp faces` and `fcgrasp check`: output, exit codes, bad input."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

from executor.cli import main

OBJECTS = Path(__file__).resolve().parents[3] / "scenarios" / "objects"
CUBE = OBJECTS / "cube.stl"

# A 5 cm cube centred at the origin: an antipodal pair on x = +-0.025 and a thumb on y = -0.025,
# all inward normals; with mu = 0.5 this is force-closure (tests/fcgrasp/test_closure.py).
CONTACTS3 = [
    {"point": [-0.025, 0, 0], "normal": [1, 0, 0]},
    {"point": [0.025, 0, 0], "normal": [-1, 0, 0]},
    {"point": [0, -0.025, 0], "normal": [0, 1, 0]},
]
CLOSING = {
    "mu": 0.5,
    "center_of_mass": [0, 0, 0],
    "contacts": CONTACTS3,
}


def run(argv: list[str], capsys) -> tuple[int, str, str]:
    """Run the CLI in-process: exit code (from a return or a SystemExit), stdout, stderr."""
    try:
        code = main([str(a) for a in argv])
    except SystemExit as stop:
        code = stop.code
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def grasp_file(tmp_path: Path, document, name: str = "grasp.json") -> Path:
    path = tmp_path / name
    path.write_text(document if isinstance(document, str) else json.dumps(document))
    return path


def assert_one_line_error(code: int, out: str, err: str, *fragments: str) -> None:
    assert code == 2
    assert out == ""
    assert err.count("\n") == 1 and err.endswith("\n")
    assert "Traceback" not in err
    for fragment in fragments:
        assert fragment in err


# --- fcgrasp faces ----------------------------------------------------------------------------


def test_faces_table(capsys):
    code, out, err = run(["faces", CUBE], capsys)
    assert code == 0 and err == ""
    lines = out.splitlines()
    assert lines[0] == (f"{CUBE}: 6 faces, volume 0.000125 m^3, centre of mass [0.0, 0.0, 0.025]")
    assert lines[1].split() == ["id", "inward", "normal", "centroid", "(m)", "area", "(m^2)",
                                "vertices", "support"]  # fmt: skip
    assert set(lines[2]) == {"-", " "}
    rows = lines[3:]
    assert len(rows) == 6
    # Face 4 is the bottom: inward normal +z, centroid at the origin, 5 x 5 cm, on the table.
    assert rows[4].split() == ["4", "[0,", "0,", "1]", "[0,", "0,", "0]", "0.0025", "4", "yes"]
    assert rows[5].split()[-1] == "4"  # the top is not a support face


def test_faces_json_schema_1(capsys):
    code, out, err = run(["faces", OBJECTS / "wedge.off", "--json"], capsys)
    assert code == 0 and err == ""
    document = json.loads(out)
    assert list(document) == [
        "schema", "source", "faces", "center_of_mass", "volume", "support_faces"
    ]  # fmt: skip
    assert document["schema"] == 1
    assert document["source"] == str(OBJECTS / "wedge.off")
    assert len(document["faces"]) == 5
    for index, face in enumerate(document["faces"]):
        assert list(face) == ["id", "normal", "centroid", "area", "vertices", "holes"]
        assert face["holes"] == []
        assert face["id"] == index
        assert np.linalg.norm(face["normal"]) == pytest.approx(1.0)
        assert all(len(vertex) == 3 for vertex in face["vertices"])
    # Hand values (tests/fcgrasp/test_faces.py): volume 0.08 * 0.04 / 2 * 0.06 = 9.6e-5 m^3,
    # centre of mass (0.08/3, 0, 0.04/3), bottom face 0 of 0.08 x 0.06 = 0.0048 m^2.
    assert document["volume"] == pytest.approx(9.6e-5)
    np.testing.assert_allclose(document["center_of_mass"], [0.08 / 3, 0, 0.04 / 3], atol=1e-9)
    assert document["support_faces"] == [0]
    assert document["faces"][0]["area"] == pytest.approx(0.0048)
    np.testing.assert_allclose(document["faces"][0]["normal"], [0, 0, 1])


def test_faces_scale_and_angle_tolerance(capsys):
    # --scale 100 makes the 5 cm cube 5 m: volume 125 m^3.
    code, out, _ = run(["faces", CUBE, "--scale", "100", "--json"], capsys)
    assert code == 0 and json.loads(out)["volume"] == pytest.approx(125.0, rel=1e-6)
    code, out, _ = run(["faces", CUBE, "--angle-tolerance", "1", "--json"], capsys)
    assert code == 0 and len(json.loads(out)["faces"]) == 6


def test_faces_reports_fixed_defects_as_warnings(tmp_path, capsys):
    # A tetrahedron with one triangle turned over: fixed, one warning line, exit 0.
    path = tmp_path / "flipped.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 2 3 4\nf 3 1 4\n")
    code, out, err = run(["faces", path], capsys)
    assert code == 0 and "4 faces" in out
    assert err == f"fcgrasp: warning: {path}: fixed inconsistent triangle winding\n"


@pytest.mark.parametrize(
    "argv, fragments",
    [
        (["faces", "missing.stl"], ["fcgrasp: error: missing.stl: no such file"]),
        (["faces", "mesh.xyz"], ["unknown mesh format '.xyz'"]),
        (["faces", CUBE, "--scale", "0"], ["scale must be a positive number"]),
        (["faces", CUBE, "--scale", "abc"], ["argument --scale: invalid float value: 'abc'"]),
        (
            ["faces", CUBE, "--angle-tolerance", "-1"],
            ["--angle-tolerance must be in [0, 90) degrees, got -1.0"],
        ),
        (["faces", CUBE, "--scale", "1e300"], ["the mesh is 5e+298 m across"]),
        (["faces", CUBE, "--bogus"], ["unrecognized arguments: --bogus"]),
        (["faces"], ["the following arguments are required: mesh"]),
        (["bogus", CUBE], ["argument command: invalid choice: 'bogus'"]),
        ([], ["the following arguments are required: command"]),
    ],
)
def test_faces_and_usage_errors_exit_2_with_one_line(argv, fragments, capsys):
    assert_one_line_error(*run(argv, capsys), *fragments)


def test_faces_bad_mesh_exits_2(tmp_path, capsys):
    path = tmp_path / "open.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\n")
    assert_one_line_error(*run(["faces", path], capsys), "not closed after vertex merging")


def test_help_exits_0(capsys):
    code, out, _ = run(["faces", "--help"], capsys)
    assert code == 0 and "--angle-tolerance" in out
    code, out, _ = run(["check", "--help"], capsys)
    assert code == 0 and "--cone-edges" in out


# --- fcgrasp check ----------------------------------------------------------------------------


def test_check_force_closure_exits_0(tmp_path, capsys):
    code, out, err = run(["check", grasp_file(tmp_path, CLOSING)], capsys)
    assert code == 0 and err == ""
    assert out.startswith("force-closure: epsilon = ")
    # Without torque_scale rho is the largest centre-of-mass-to-contact distance: 0.025 m.
    assert out.rstrip().endswith("(m = 8 cone edges, rho = 0.025 m)")


def test_check_json(tmp_path, capsys):
    path = grasp_file(tmp_path, {**CLOSING, "torque_scale": 0.05})
    code, out, _ = run(["check", path, "--json", "--cone-edges", "6"], capsys)
    document = json.loads(out)
    assert code == 0
    assert list(document) == ["schema", "epsilon", "force_closure", "closure"]
    assert document["schema"] == 1 and document["force_closure"] is True
    assert document["epsilon"] > 0
    assert document["closure"] == {"cone_edges": 6, "torque_scale": 0.05, "tolerance": 1e-9}


def test_check_not_force_closure_exits_1(tmp_path, capsys):
    # Three contacts on the face x = -0.025: their forces all push +x, none can pull back.
    same_face = [
        {"point": [-0.025, y, z], "normal": [1, 0, 0]}
        for y, z in ((0.0, 0.01), (0.01, -0.01), (-0.01, -0.01))
    ]
    path = grasp_file(tmp_path, {**CLOSING, "contacts": same_face})
    code, out, err = run(["check", path], capsys)
    assert code == 1 and err == ""
    assert out.startswith("not force-closure: epsilon = 0 ")
    code, out, _ = run(["check", path, "--json"], capsys)
    assert code == 1 and json.loads(out)["force_closure"] is False


CONTACT = {"point": [0.025, 0, 0], "normal": [-1, 0, 0]}


@pytest.mark.parametrize(
    "document, fragments",
    [
        ("{not json", ["grasp.json: not valid JSON (", ": line 1 column 2)"]),
        # "Unterminated string starting at at line 1": Python's msg ends in "at".
        (
            '{"mu": 0.5, "contact',
            ["grasp.json: not valid JSON (Unterminated string starting at: line 1 column 13)"],
        ),
        ("[1, 2]", ["grasp.json: expected a JSON object"]),
        ({"mu": 0.5, "contacts": [CONTACT]}, ["missing key 'center_of_mass'"]),
        ({"mu": 0.5, "center_of_mass": [0, 0, 0]}, ["missing key 'contacts'"]),
        ({"center_of_mass": [0, 0, 0], "contacts": [CONTACT]}, ["missing key 'mu'"]),
        (
            {"mu": 0.5, "center_of_mass": [0, 0, 0], "contacts": [{"point": [0, 0, 0]}]},
            ["missing key 'normal'"],
        ),
        ({**CLOSING, "mu": "lots"}, ["malformed value"]),
        ({**CLOSING, "mu": -0.5}, ["grasp.json: mu must be a positive number"]),
        ({**CLOSING, "mu": 0}, ["grasp.json: mu must be a positive number up to 1000, got 0"]),
        ({**CLOSING, "contacts": []}, ["contact points must be a non-empty list"]),
        ({**CLOSING, "contacts": [1, 2]}, ["malformed value"]),
        ({**CLOSING, "center_of_mass": [0, 0]}, ["'center_of_mass' must be a list of 3 numbers"]),
        (
            {**CLOSING, "contacts": [{"point": [1, 0], "normal": [-1, 0, 0]}]},
            ["malformed value: contacts[0].point must be a list of 3 numbers, got [1, 0]"],
        ),
        ({**CLOSING, "torque_scale": "big"}, ["malformed value"]),
        ({**CLOSING, "torque_scale": -1}, ["the torque scale must be positive"]),
        # JSON numbers only: a string or a boolean is not converted.
        ({**CLOSING, "mu": "0.5"}, ["malformed value: 'mu' must be a number, got \"0.5\""]),
        ({**CLOSING, "mu": True}, ["malformed value: 'mu' must be a number, got true"]),
        (
            {**CLOSING, "contacts": [{"point": ["0", 0, 0], "normal": [1, 0, 0]}]},
            ["contacts[0].point must be a number"],
        ),
        # The component is named: "normal must be a number, got true" did not say which.
        (
            {**CLOSING, "contacts": [{**CONTACTS3[0], "normal": [1, True, 0]}, *CONTACTS3[1:]]},
            ["malformed value: contacts[0].normal must be a number, got true at normal[1]"],
        ),
        (
            {**CLOSING, "center_of_mass": [0, 0, "0"]},
            ["'center_of_mass' must be a number, got \"0\" at center_of_mass[2]"],
        ),
        ({**CLOSING, "contacts": {"point": [0, 0, 0]}}, ["'contacts' must be a list of objects"]),
        ({**CLOSING, "schema": 2}, ["grasp.json: unsupported schema 2, expected 1"]),
        # Beyond 1000 the cones are half-spaces; at 1e100 Qhull answered "not force-closure".
        ({**CLOSING, "mu": 1e100}, ["grasp.json: mu must be a positive number up to 1000"]),
        # The normal's length overflows: it normalised to NaN.
        (
            {
                **CLOSING,
                "torque_scale": 0.05,
                "contacts": [{"point": [0, 0, 0], "normal": [1e300, 1e300, 0]}],
            },
            ["contacts[0].normal has length 1.41421e+300; a unit vector (within 0.001)"],
        ),
        # [0, -5, 0] was normalised silently (exit 0), where reach and forces refuse it.
        (
            {
                **CLOSING,
                "contacts": [{**c, "normal": [5 * v for v in c["normal"]]} for c in CONTACTS3],
            },
            ["grasp.json: contacts[0].normal has length 5; a unit vector (within 0.001) expected"],
        ),
        (
            {**CLOSING, "contacts": [*CONTACTS3[:2], {**CONTACTS3[2], "normal": [0, 1.002, 0]}]},
            ["contacts[2].normal has length 1.002"],
        ),
        (
            {**CLOSING, "contacts": [{**CONTACTS3[0], "normal": [0, 0, 0]}, *CONTACTS3[1:]]},
            ["grasp.json: contacts[0].normal has length 0"],
        ),
        # rho is derived from the contacts: all at the centre of mass, or overflowing.
        (
            {**CLOSING, "contacts": [{"point": [0, 0, 0], "normal": [1, 0, 0]}] * 3},
            ["no torque_scale given and rho", "is 0"],
        ),
        (
            {**CLOSING, "center_of_mass": [1e300, -1e300, 0]},
            ["no torque_scale given and rho", "is inf"],
        ),
    ],
)
def test_check_bad_input_exits_2_with_one_line(tmp_path, capsys, document, fragments):
    path = grasp_file(tmp_path, document)
    assert_one_line_error(*run(["check", path], capsys), *fragments)


def test_check_takes_any_number_of_contacts(tmp_path, capsys):
    # The closure test is not the hand's: a fourth finger opposite the third keeps the grasp
    # force-closure with a larger epsilon, a normal within 1e-3 of unit is taken.
    fourth = {"point": [0, 0.025, 0], "normal": [0, -1, 0]}
    near_unit = {**CONTACTS3[2], "normal": [0, 1.0009, 0]}
    three = json.loads(run(["check", grasp_file(tmp_path, CLOSING), "--json"], capsys)[1])
    grasp = {**CLOSING, "contacts": [*CONTACTS3[:2], near_unit, fourth]}
    code, out, _ = run(["check", grasp_file(tmp_path, grasp), "--json"], capsys)
    four = json.loads(out)
    assert code == 0 and four["force_closure"] and four["epsilon"] > three["epsilon"]


@pytest.mark.parametrize(
    "argv, fragments",
    [
        (["check", "absent.json"], ["absent.json: no such file"]),
        (["check", "{grasp}", "--cone-edges", "2"], ["cone edges must be an integer >= 3"]),
        # Qhull lost the hull of 3 x 256 edges: "not force-closure" for a closing grasp.
        (["check", "{grasp}", "--cone-edges", "256"], ["and <= 64, got 256"]),
        (["check", "{grasp}", "--cone-edges", "x"], ["argument --cone-edges: invalid int value"]),
        (["check", "{grasp}", "--fast"], ["unrecognized arguments: --fast"]),
    ],
)
def test_check_usage_errors_exit_2(tmp_path, capsys, argv, fragments):
    path = grasp_file(tmp_path, CLOSING)
    argv = [str(path) if a == "{grasp}" else a for a in argv]
    assert_one_line_error(*run(argv, capsys), *fragments)


# --- the console script -----------------------------------------------------------------------


def test_console_script_entry_point():
    script = shutil.which("fcgrasp", path=str(Path(sys.executable).parent))
    assert script is not None, "the fcgrasp console script is not installed next to python"
    done = subprocess.run(
        [script, "faces", str(CUBE), "--json"],
        capture_output=True,
        text=True,
        timeout=60,
        env={**os.environ, "PYTHONWARNINGS": "ignore"},
    )
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["support_faces"] == [4]


def test_a_closed_output_pipe_stops_quietly():
    script = shutil.which("fcgrasp", path=str(Path(sys.executable).parent))
    plan = subprocess.Popen(
        [script, "plan", str(OBJECTS / "paper_example.obj"), "--mu", "0.36", "--json"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    # The reader goes away before the plan is printed (the command needs a second to
    # start), as `| head -c 0` would; the output (a few kB) would otherwise fit the pipe.
    plan.stdout.close()
    _, stderr = plan.communicate(timeout=60)
    assert plan.returncode == 141
    assert stderr == b""


def _cylinder(tmp_path: Path, sides: int = 400) -> Path:
    """A mesh whose `faces --json` (~300 kB) is several times a pipe's 64 kB buffer."""
    import trimesh

    path = tmp_path / "cylinder.obj"
    trimesh.creation.cylinder(radius=0.05, height=0.1, sections=sides).export(path)
    return path


@pytest.mark.parametrize("unbuffered", ["1", None])
def test_a_large_json_document_to_a_pipe_closed_early_stops_with_141(tmp_path, unbuffered):
    # The reader leaves after 10 bytes (`| head -c 10`) while the document is being written.
    # With PYTHONUNBUFFERED the short write was not retried: the tail was dropped and exit 0.
    env = {key: value for key, value in os.environ.items() if key != "PYTHONUNBUFFERED"}
    if unbuffered:
        env["PYTHONUNBUFFERED"] = unbuffered
    entry = "import sys; from executor.cli import main; sys.exit(main())"
    faces = subprocess.Popen(
        [sys.executable, "-c", entry, "faces", str(_cylinder(tmp_path)), "--json"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        bufsize=0,
        env=env,
    )
    assert faces.stdout.read(10) == b'{\n  "schem'
    faces.stdout.close()
    _, stderr = faces.communicate(timeout=120)
    assert faces.returncode == 141, stderr
    assert stderr == b""


def test_print_json_retries_a_short_write_until_the_pipe_fails(monkeypatch):
    # What python -u puts behind sys.stdout: a text layer writing through to the raw file, which
    # takes 4096 bytes and then finds its reader gone. The short write used to pass unnoticed.
    import io

    from executor.cli.output import print_json

    class ClosingPipe(io.RawIOBase):
        def __init__(self):
            self.taken = b""

        def writable(self):
            return True

        def write(self, data):
            if self.taken:
                raise BrokenPipeError(32, "Broken pipe")
            self.taken = bytes(data[:4096])
            return len(self.taken)

    pipe = ClosingPipe()
    monkeypatch.setattr(sys, "stdout", io.TextIOWrapper(pipe, write_through=True))
    with pytest.raises(BrokenPipeError):
        print_json({"values": list(range(10_000))})
    assert pipe.taken.startswith(b'{\n  "schema": 1')


@pytest.mark.parametrize("value", [float("nan"), float("inf"), -float("inf")])
def test_print_json_refuses_what_json_cannot_hold(value, capsys):
    # json.dumps writes NaN and Infinity by default: output no JSON parser has to accept.
    from executor.cli.output import print_json

    with pytest.raises(ValueError, match="not JSON compliant"):
        print_json({"f_max": [20.0, value]})
    assert capsys.readouterr().out == ""


def test_ctrl_c_stops_with_one_line_and_130(monkeypatch, capsys):
    # A KeyboardInterrupt traceback ended a plan or a run stopped with Ctrl-C.
    import executor.cli.faces as faces_command

    def interrupted(args):
        raise KeyboardInterrupt

    monkeypatch.setattr(faces_command, "run", interrupted)
    assert main(["faces", str(CUBE)]) == 130
    assert capsys.readouterr().err == "fcgrasp: interrupted\n"


def test_check_reads_a_plan_and_finds_its_epsilon_again(tmp_path, capsys):
    # check took only hand-written grasp files ("missing key 'center_of_mass'" on a plan).
    assert main(["plan", str(CUBE), "--mu", "0.5", "--top", "2", "--json"]) == 0
    plan_path = tmp_path / "plan.json"
    plan_path.write_text(capsys.readouterr().out)
    plan = json.loads(plan_path.read_text())
    for k in (0, 1):
        code, out, _ = run(["check", plan_path, "--grasp", str(k), "--json"], capsys)
        document = json.loads(out)
        assert code == 0 and document["force_closure"] is True
        assert document["epsilon"] == pytest.approx(plan["grasps"][k]["epsilon"], rel=1e-9)
        assert document["planned_epsilon"] == plan["grasps"][k]["epsilon"]
        assert document["closure"]["torque_scale"] == plan["grasps"][k]["closure"]["torque_scale"]
    code, _, err = run(["check", plan_path, "--grasp", "2"], capsys)
    assert code == 2 and "--grasp 2: the plan has 2 grasp(s), numbered 0..1" in err


def test_check_of_a_plan_with_a_contact_off_its_mesh_is_exit_2(tmp_path, capsys):
    # A plan edited by hand, a fingertip 5 mm off the cube, was "force-closure" (exit 0);
    # reach refused it. check now loads the plan's mesh, as reach does.
    assert main(["plan", str(CUBE), "--mu", "0.5", "--top", "2", "--json"]) == 0
    plan = json.loads(capsys.readouterr().out)
    contact = plan["grasps"][1]["contacts"][0]
    contact["point"] = (np.array(contact["point"]) - 0.005 * np.array(contact["normal"])).tolist()
    plan_path = grasp_file(tmp_path, plan, "plan.json")
    for k in (0, 1):  # the whole plan is input, as for reach: grasp 0 is refused too
        code, out, err = run(["check", plan_path, "--grasp", str(k)], capsys)
        assert_one_line_error(code, out, err, f"{plan_path}: grasps[1] finger 1: the contact")
        assert f"is not on its face of the mesh at scale 1 (face {contact['face']}: 5 mm" in err
    plan["object"]["source"] = "absent.stl"
    plan_path = grasp_file(tmp_path, plan, "plan.json")
    code, out, err = run(["check", plan_path], capsys)
    message = f"{plan_path}: object.source absent.stl: no such file (nor {tmp_path}/absent.stl)"
    assert_one_line_error(code, out, err, message)


def test_check_of_a_plan_without_a_grasp_is_a_negative_answer(tmp_path, capsys):
    # A regular tetrahedron at mu = 0.3 has no grasp: its sides' phi is 19.5 deg, above
    # atan 0.3 (at mu = 4 it had none by float noise). check said "--grasp 0: the plan has
    # 0 grasp(s)" with exit 2, where reach and forces exit 1.
    tetrahedron = OBJECTS / "tetrahedron.stl"
    assert main(["plan", str(tetrahedron), "--mu", "0.3", "--json"]) == 1
    plan_path = tmp_path / "plan.json"
    plan_path.write_text(capsys.readouterr().out)
    reason = json.loads(plan_path.read_text())["reason"]
    code, out, _ = run(["check", plan_path], capsys)
    assert code == 1 and out == f"no grasp: the plan has no grasp ({reason})\n"
    code, out, _ = run(["check", plan_path, "--json"], capsys)
    assert code == 1 and json.loads(out)["force_closure"] is False
    code, _, err = run(["check", plan_path, "--grasp", "1"], capsys)
    assert code == 2 and "--grasp 1: the plan has 0 grasp(s)" in err


def test_faces_json_gives_a_cap_with_a_hole_its_hole(tmp_path, capsys):
    # The square tube's caps came out as full squares: the JSON had no holes.
    from shapely.geometry import Polygon

    ring = Polygon(
        [(-0.02, -0.02), (0.02, -0.02), (0.02, 0.02), (-0.02, 0.02)],
        [[(-0.01, -0.01), (0.01, -0.01), (0.01, 0.01), (-0.01, 0.01)]],
    )
    tube = trimesh.creation.extrude_polygon(ring, 0.03)
    path = tmp_path / "tube.stl"
    tube.export(path)
    code, out, _ = run(["faces", path, "--json"], capsys)
    assert code == 0
    caps = [f for f in json.loads(out)["faces"] if abs(f["normal"][2]) > 0.99]
    assert len(caps) == 2
    for cap in caps:
        (hole,) = cap["holes"]
        assert cap["area"] == pytest.approx(0.04**2 - 0.02**2)
        assert {tuple(np.round(point[:2], 6)) for point in hole} == {
            (-0.01, -0.01), (0.01, -0.01), (0.01, 0.01), (-0.01, 0.01)
        }  # fmt: skip


def test_an_unexpected_exception_exits_3_with_its_traceback(monkeypatch, capsys):
    # Python's own status for an uncaught exception is 1, the code of a valid negative answer.
    import executor.cli.faces

    def broken(args):
        raise ValueError("a bug")

    monkeypatch.setattr(executor.cli.faces, "run", broken)
    code, _, err = run(["faces", CUBE], capsys)
    assert code == 3 and "Traceback" in err and err.endswith("ValueError: a bug\n")
