"""Bad input that once got through (issue 19, part 3), and more of the same kind.

Every case exits 2 with one line on stderr that names the file (and the key or
field where there is one), writes nothing to stdout (captured at the file
descriptor, so that a Fortran library's message would show), and leaves no
output directory behind.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from executor.cli import main

OBJECTS = Path(__file__).resolve().parents[3] / "scenarios" / "objects"
TETRAHEDRON = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"


def _run(argv: list, capfd) -> tuple[int, str, str]:
    try:
        code = main([str(a) for a in argv])
    except SystemExit as stop:
        code = stop.code
    out, err = capfd.readouterr()
    return code, out, err


def _refused(argv: list, capfd, *fragments: str) -> None:
    code, out, err = _run(argv, capfd)
    assert (code, out) == (2, ""), err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    for fragment in fragments:
        assert fragment in err, err


@pytest.fixture(scope="module")
def plan_document(tmp_path_factory) -> dict:
    """The paper example's plan, as ``fcgrasp plan --json`` writes it."""
    import contextlib
    import io

    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        assert main(["plan", str(OBJECTS / "paper_example.obj"), "--mu", "0.36", "--json"]) == 0
    return json.loads(buffer.getvalue())


def _edited(tmp_path: Path, document: dict, edit, name: str = "plan.json") -> Path:
    changed = json.loads(json.dumps(document))
    edit(changed)
    path = tmp_path / name
    path.write_text(json.dumps(changed))
    return path


def _every_grasp(edit):
    def apply(document):
        for grasp in [document["grasp"], *document["grasps"]]:
            edit(grasp)

    return apply


# --- the cases of the issue ---------------------------------------------------------------------


@pytest.mark.parametrize("command", ["check", "reach", "forces"])
def test_a_plan_nested_100000_deep_is_refused(tmp_path, capfd, command):
    path = tmp_path / "deep.json"
    path.write_text("[" * 100_000)
    extra = ["--mass", "0.1"] if command == "forces" else []
    _refused([command, path, *extra], capfd, "deep.json: not valid JSON (", "nested too deeply")


@pytest.mark.parametrize(
    "command, center",
    [
        ("reach", [1e308, 0, 0]),
        ("check", [1e308, 0, 0]),  # was "** On entry to DLASCL ..." on stdout
        ("forces", [10.0, 0, 0]),  # was "f_max = 20 N is too low ... needs 625.7 N"
        ("check", [0.0, 0.0, -0.001]),  # 1 mm under the paper example's base
    ],
)
def test_a_centre_of_mass_outside_the_mesh_hull_is_refused(
    tmp_path, capfd, plan_document, command, center
):
    path = _edited(
        tmp_path, plan_document, lambda d: d["object"].__setitem__("center_of_mass", center)
    )
    extra = ["--mass", "0.1"] if command == "forces" else []
    _refused(
        [command, path, *extra],
        capfd,
        "plan.json: object.center_of_mass",
        "outside the convex hull",
    )


def test_a_plans_nan_mu_is_named_with_its_file(tmp_path, capfd, plan_document):
    path = _edited(tmp_path, plan_document, lambda d: d.__setitem__("mu", float("nan")))
    _refused(["check", path], capfd, "plan.json: mu must be a positive number")


@pytest.mark.parametrize("mu", [0, -0.5, 1e400])
def test_a_grasp_files_mu_is_positive_as_a_plans_and_named_with_its_file(tmp_path, capfd, mu):
    document = {
        "mu": mu,
        "center_of_mass": [0, 0, 0],
        "contacts": [{"point": [0, 0, 0.01], "normal": [0, 0, -1]}],
    }
    path = tmp_path / "grasp.json"
    path.write_text(json.dumps(document).replace("Infinity", "1e400"))
    _refused(["check", path], capfd, "grasp.json: mu must be a positive number up to 1000")


def test_editing_only_grasp_names_the_field_that_differs(tmp_path, capfd, plan_document):
    path = _edited(tmp_path, plan_document, lambda d: d["grasp"]["contacts"][0].__setitem__(
        "face", 999))  # fmt: skip
    _refused(["check", path], capfd, "grasp.contacts[0].face is 999, grasps[0].contacts[0].face")


# --- more of the same kind ----------------------------------------------------------------------


def test_a_number_of_5000_digits_is_refused(tmp_path, capfd):
    path = tmp_path / "big.json"
    path.write_text('{"schema": ' + "9" * 5000 + "}")
    _refused(["check", path], capfd, "big.json: not valid JSON (a number of over 4,300 digits)")


def test_a_grasp_file_of_too_many_contacts_is_refused(tmp_path, capfd):
    contact = {"point": [0.01, 0, 0], "normal": [-1, 0, 0]}
    path = tmp_path / "many.json"
    path.write_text(
        json.dumps({"mu": 0.5, "center_of_mass": [0, 0, 0], "contacts": [contact] * 65})
    )
    _refused(["check", path], capfd, "many.json: 'contacts' has 65 contacts; at most 64")


@pytest.mark.parametrize(
    "edit, fragments",
    [
        (lambda d: d.__setitem__("grasps", 5), ["grasps must be a list of objects, got 5"]),
        (_every_grasp(lambda g: g["contacts"][0].__setitem__("face", -1)),
         ["grasps[0] finger 1: face -1 does not exist (faces are 0..8)"]),
        (_every_grasp(lambda g: g["contacts"][0].__setitem__("point", [float("nan"), 0, 0])),
         ["grasps[0]: contact points and normals must be finite"]),
        (lambda d: d.__setitem__("schema", "fcgrasp.plan/99"), ["unsupported schema"]),
        (lambda d: d["object"].__setitem__("source", "/nonexistent/x.obj"),
         ["object.source /nonexistent/x.obj: no such file"]),
        (lambda d: d["object"].__setitem__("scale", "1"), ["object.scale must be a number"]),
        (lambda d: d["object"].__setitem__("center_of_mass", [0, 0]),
         ["object.center_of_mass must be a list of 3 numbers"]),
        (lambda d: d.__setitem__("grasps", []), ["'grasps' is empty but 'grasp' is not null"]),
    ],
)  # fmt: skip
def test_a_malformed_plan_names_its_file_and_field(tmp_path, capfd, plan_document, edit, fragments):
    path = _edited(tmp_path, plan_document, edit)
    for command in (["check"], ["reach"]):
        _refused([*command, path], capfd, "plan.json: ", *fragments)


def _urdf(tmp_path: Path, mesh: str = "tet.obj", scale: str = "0.1 0.1 0.1", inertial: str = ""):
    (tmp_path / "tet.obj").write_text(TETRAHEDRON)
    path = tmp_path / "object.urdf"
    path.write_text(
        f'<robot name="r"><link name="a">{inertial}<collision><geometry>'
        f'<mesh filename="{mesh}" scale="{scale}"/></geometry></collision></link></robot>'
    )
    return path


@pytest.mark.parametrize(
    "kwargs, fragment",
    [
        ({"mesh": "object.urdf"}, "its mesh object.urdf has an unknown format"),
        ({"scale": "1e400 1 1"}, "the collision mesh scale must be 3 finite number(s)"),
        ({"inertial": '<inertial><origin xyz="nan 0 0"/><mass value="1"/></inertial>'},
         "the inertial origin xyz must be 3 finite number(s)"),
        ({"inertial": '<inertial><mass value="-1"/></inertial>'},
         "the inertial mass must be positive, got -1.0"),
        ({"inertial": '<inertial><origin xyz="0.2 0.2 0.2"/><mass value="1"/></inertial>'},
         "lies outside the object's convex hull"),
        ({"mesh": "package://objects/missing.obj"}, "its mesh 'missing.obj' is not a file"),
    ],
)  # fmt: skip
def test_a_bad_urdf_names_its_file_and_element(tmp_path, capfd, kwargs, fragment):
    _refused(["plan", _urdf(tmp_path, **kwargs), "--mu", "0.5"], capfd, "object.urdf: ", fragment)


def test_a_truncated_urdf_is_refused(tmp_path, capfd):
    path = _urdf(tmp_path)
    path.write_text(path.read_text()[:-20])
    _refused(["faces", path], capfd, "object.urdf: cannot read the URDF (")


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("", "the file is empty"),
        ("v 0 0 0\nv 1e308 0 0\nv 0 1e308 0\nv 0 0 1e308\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
         "the mesh is 1e+308 m across"),
    ],
)  # fmt: skip
def test_a_bad_mesh_file_is_refused(tmp_path, capfd, text, fragment):
    path = tmp_path / "mesh.obj"
    path.write_text(text)
    _refused(["plan", path, "--mu", "0.5"], capfd, "mesh.obj: ", fragment)


def test_a_json_file_in_utf16_is_refused(tmp_path, capfd):
    path = tmp_path / "grasp.json"
    path.write_bytes('{"mu": 0.5}'.encode("utf-16"))
    _refused(["check", path], capfd, "grasp.json: cannot read (")


@pytest.mark.parametrize(
    "body, fragment",
    [
        ('mu = true\n', "scenario key 'object.mu': expected an integer or a number, got True"),
        ("pose = [0, 0, 0, 0, 0]\n", "scenario key 'object.pose': expected a list of 6 numbers"),
        ("mass = " + "[" * 100_000 + "\n", "not valid TOML (arrays or tables nested too deeply)"),
        ('mass = "heavy"\n', "scenario key 'object.mass': expected an integer or a number"),
    ],
)  # fmt: skip
def test_a_bad_scenario_names_its_file_and_key(tmp_path, capfd, body, fragment):
    path = tmp_path / "bad.toml"
    path.write_text(f'[object]\nmesh = "{OBJECTS / "cube.stl"}"\n{body}')
    out = tmp_path / "out"
    _refused(["run", path, "--out", out], capfd, "bad.toml: ", fragment)
    assert not out.exists()


def test_an_empty_scenario_names_its_file(tmp_path, capfd):
    path = tmp_path / "empty.toml"
    path.write_text("")
    _refused(["run", path, "--out", tmp_path / "out"], capfd, "empty.toml: ", "'object.mesh'")


def test_a_run_into_a_file_is_refused(tmp_path, capfd):
    (tmp_path / "taken").write_text("")
    _refused(
        ["run", Path(__file__).resolve().parents[3] / "scenarios" / "cube.toml", "--out",
         tmp_path / "taken"], capfd, "cube.toml: output directory", "exists and is not a directory"
    )  # fmt: skip
