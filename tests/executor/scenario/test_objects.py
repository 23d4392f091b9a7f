"""Objects as users have them in a run (issue 16): ``object.urdf``, the URDF's mass, the
fingertip radius passed to the planner, the next grasp when forces fail, and the note
when the run rests the object on other faces than ``fcgrasp plan`` would."""

from __future__ import annotations

import json
import os
import warnings
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import trimesh

from executor.cli import main
from executor.scenario.file import load_scenario
from fcgrasp.errors import FcgraspWarning, InputError

ROOT = Path(__file__).resolve().parents[3]
OBJECTS = ROOT / "scenarios" / "objects"
SHORT = "[execution]\nhold_time = 0.3\nlift_height = 0.05\n"

URDF = """<robot name="box">
  <link name="box">
    <inertial>
      <origin xyz="{com}"/>
      <mass value="{mass}"/>
      <inertia ixx="{inertia}" ixy="0" ixz="0" iyy="{inertia}" iyz="0" izz="{inertia}"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><mesh filename="box.obj" scale="0.01 0.01 0.01"/></geometry>
    </collision>
  </link>
</robot>
"""


def box_urdf(folder: Path, mass=0.2, inertia=1.0, com="0.005 0 0.02") -> Path:
    """A 10 x 6 x 4 cm box: an OBJ in centimetres about its centre, a URDF of scale 0.01
    whose origin stands it on z = 0, its centre of mass 5 mm off the middle."""
    trimesh.creation.box(extents=[10.0, 6.0, 4.0]).export(folder / "box.obj")
    path = folder / "box.urdf"
    path.write_text(URDF.format(com=com, mass=mass, inertia=inertia))
    return path


def scenario_file(folder: Path, object_lines: str, rest: str = SHORT) -> Path:
    path = folder / "s.toml"
    path.write_text(f'name = "s"\n[object]\n{object_lines}\n{rest}')
    return path


# --- object.urdf in the scenario file -------------------------------------------------


def test_object_urdf_is_the_objects_file(tmp_path):
    urdf = box_urdf(tmp_path)
    scenario = load_scenario(scenario_file(tmp_path, 'urdf = "box.urdf"'))
    assert scenario.mesh == urdf.resolve() and scenario.mesh_key == "object.urdf"
    assert scenario.object_urdf == urdf.resolve() and scenario.mass is None
    mesh = load_scenario(scenario_file(tmp_path, f'mesh = "{(OBJECTS / "box.obj").as_posix()}"'))
    assert mesh.mesh_key == "object.mesh" and mesh.object_urdf is None


@pytest.mark.parametrize(
    ("lines", "message"),
    [
        ('urdf = "box.urdf"\nmesh = "box.obj"', "'object.mesh' and 'object.urdf' are both given"),
        ("mu = 0.5", "'object.mesh' is missing (a mesh file; or 'object.urdf', an object URDF)"),
        ('urdf = "box.obj"', "scenario key 'object.urdf': expected a .urdf file, got box.obj"),
        ('mesh = "box.urdf"', "scenario key 'object.mesh': box.urdf is a URDF"),
        ('urdf = "none.urdf"', "scenario key 'object.urdf': no such file"),
    ],
)
def test_a_bad_object_file_exits_2_with_one_line_naming_the_keys(tmp_path, capsys, lines, message):
    box_urdf(tmp_path)
    path = scenario_file(tmp_path, lines)
    with pytest.raises(InputError, match="object"):
        load_scenario(path)
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err
    assert not (tmp_path / "out").exists()


def test_a_urdf_without_a_mesh_exits_2_naming_the_key(tmp_path, capsys):
    (tmp_path / "p.urdf").write_text(
        '<robot name="p"><link name="p"><collision><geometry><box size="1 1 1"/></geometry>'
        "</collision></link></robot>"
    )
    path = scenario_file(tmp_path, 'urdf = "p.urdf"')
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "scenario key 'object.urdf':" in err and "box" in err


# --- mass and inertia -----------------------------------------------------------------


def test_the_mass_is_the_scenarios_else_the_urdfs_else_wood(tmp_path):
    from executor.scenario.object_mass import run_mass
    from fcgrasp.loading import load_polyhedron
    from fcgrasp.urdf import read_urdf

    urdf_path = box_urdf(tmp_path, mass=0.25)
    polyhedron = load_polyhedron(urdf_path)
    urdf = read_urdf(urdf_path)
    given = load_scenario(scenario_file(tmp_path, 'urdf = "box.urdf"\nmass = 0.4'))
    assert run_mass(given, polyhedron, urdf) == (0.4, "scenario")
    from_urdf = load_scenario(scenario_file(tmp_path, 'urdf = "box.urdf"'))
    assert run_mass(from_urdf, polyhedron, urdf) == (0.25, "urdf")
    no_inertial = SimpleNamespace(mass=None, path=urdf_path)
    mass, source = run_mass(from_urdf, polyhedron, no_inertial)
    assert source == "wood" and mass == pytest.approx(0.1 * 0.06 * 0.04 * 700.0)
    too_light = read_urdf(box_urdf(tmp_path, mass=1e-5))
    with pytest.raises(InputError, match=r"object.urdf.*<inertial> mass .*less than the least"):
        run_mass(from_urdf, polyhedron, too_light)


def test_the_body_takes_the_urdfs_centre_of_mass_and_the_solids_inertia_about_it(tmp_path):
    from executor.sim.object_body import mass_properties
    from fcgrasp.loading import load_polyhedron

    polyhedron = load_polyhedron(box_urdf(tmp_path, mass=0.2))
    np.testing.assert_allclose(polyhedron.center_of_mass, [0.005, 0, 0.02])
    centred = mass_properties(polyhedron.mesh, 0.2)
    moved = mass_properties(polyhedron.mesh, 0.2, polyhedron.center_of_mass)
    np.testing.assert_allclose(moved.center_of_mass, [0.005, 0, 0.02])
    # a box's principal moments m (b² + c²) / 12 ..., plus m d² about the two axes across d
    a, b, c, m, d = 0.1, 0.06, 0.04, 0.2, 0.005
    solid = m / 12 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])
    np.testing.assert_allclose(np.sort(centred.principal_moments), np.sort(solid), rtol=1e-9)
    np.testing.assert_allclose(
        np.sort(moved.principal_moments),
        np.sort(solid + np.array([0, m * d * d, m * d * d])),
        rtol=1e-9,
    )


@pytest.mark.parametrize(("inertia", "warned"), [(1.0, True), (1e-4, False), (1e-7, True)])
def test_a_urdf_inertia_ten_times_off_the_solids_is_warned_of_naming_both(
    tmp_path, inertia, warned
):
    from executor.scenario.object_mass import warn_urdf_inertia
    from executor.sim.object_body import mass_properties
    from fcgrasp.loading import load_polyhedron
    from fcgrasp.urdf import read_urdf

    path = box_urdf(tmp_path, mass=0.2, inertia=inertia)  # the solid's trace is 1.5e-4
    properties = mass_properties(load_polyhedron(path).mesh, 0.2)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        warn_urdf_inertia(read_urdf(path), properties, 1.0, "s")
    messages = [str(w.message) for w in caught if w.category is FcgraspWarning]
    assert len(messages) == int(warned)
    if warned:
        (message,) = messages
        assert f"ixx, iyy, izz = {inertia:.3g}, {inertia:.3g}, {inertia:.3g} kg m^2" in message
        assert "principal moments" in message and message.endswith("the run uses the solid's")


# --- the fingertip radius -------------------------------------------------------------


class Planned(Exception):
    """The planner was called: stop the run there, with its arguments."""


@pytest.mark.parametrize(
    ("pose", "up"), [("auto", [0, 0, 1]), ([0, 0, 0.05, 0, 1.5707963267948966, 0], [-1, 0, 0])]
)
def test_the_run_passes_the_fingertip_radius_and_its_up_to_the_planner(
    tmp_path, monkeypatch, pose, up
):
    import fcgrasp.planner
    from executor.hand.model import default_hand
    from executor.scenario.run import run_scenario

    def plan(polyhedron, mu, **options):
        raise Planned(options["tip_radius"], options["up"])

    monkeypatch.setattr(fcgrasp.planner, "plan", plan)
    pose = json.dumps(pose)
    path = scenario_file(tmp_path, f'mesh = "{(OBJECTS / "box.obj").as_posix()}"\npose = {pose}')
    with pytest.raises(Planned) as planned:
        run_scenario(load_scenario(path), tmp_path / "out")
    # Turned a quarter about y (pitch), world z is the object's -x: heights along it.
    tip, passed_up = planned.value.args
    assert tip == default_hand().tip_radius == pytest.approx(0.01)
    assert passed_up == pytest.approx(up, abs=1e-12)


def test_a_contact_too_low_for_the_fingertip_to_clear_the_table_is_skipped():
    from executor.scenario.choice import low_contact

    # Inward normals: contact 2 on a wall (needs r), contact 3 under an overhang (needs 2r).
    grasp = SimpleNamespace(
        points=np.array([[0, 0, 0.03], [0.05, 0, 0.006], [0, 0.1, 0.015]]),
        normals=np.array([[0, 0, -1.0], [-1.0, 0, 0], [0, 0, 1.0]]),
    )
    pose = np.eye(4)
    assert low_contact(grasp, pose, 0.0, 0.005) is None
    reason = low_contact(grasp, pose, 0.0, 0.01)
    assert reason == (
        "contact 2 is 6 mm above the table at the run's pose, lower than its fingertip "
        "(radius 10 mm) needs to clear the table (10 mm)"
    )
    pose[2, 3] = 0.01  # the object 1 cm higher, its lowest point too: the same heights
    assert low_contact(grasp, pose, 0.01, 0.01) == reason
    grasp.points[1, 2] = 0.01  # contact 2 now clears; the overhang's 15 mm is short of 20
    assert "contact 3 is 15 mm above the table" in low_contact(grasp, np.eye(4), 0.0, 0.01)
    assert "(20 mm)" in low_contact(grasp, np.eye(4), 0.0, 0.01)


# --- the next grasp when the forces fail ----------------------------------------------


def test_when_a_grasps_forces_are_infeasible_the_next_reachable_grasp_is_executed():
    from executor.forces.problem import ForceProblem
    from executor.hand.model import default_hand
    from executor.plans.reader import from_planner
    from executor.scenario.choice import choose
    from executor.scenario.run import support_faces_at
    from executor.sim.types import SimSettings
    from fcgrasp.loading import load_polyhedron
    from fcgrasp.planner import plan

    polyhedron = load_polyhedron(OBJECTS / "box.obj")
    polyhedron = polyhedron.with_support_faces(support_faces_at(polyhedron, np.eye(4)))
    planned = from_planner(plan(polyhedron, 0.5, top_k=3, tip_radius=0.01), scale=1.0)
    assert len(planned.grasps) >= 2

    def problem(grasp):  # grasp 0 "needs" more than f_max: 2 kg on 1 N fingers
        heavy = grasp.index == 0
        return ForceProblem(
            grasp.points, grasp.normals, 0.5, polyhedron.center_of_mass,
            mass=2.0 if heavy else 0.1, gravity=np.array([0, 0, -9.81]), f_min=0.0,
            f_max=1.0 if heavy else 20.0,
        )  # fmt: skip

    choice = choose(default_hand(), planned, None, SimSettings(), problem, 0.01, 0.0)
    assert choice.stop is None and choice.grasp.index == 1
    first = choice.skipped[:2]
    assert [(s["grasp"], s["fingers_swapped"], s["stage"]) for s in first] == [
        (0, False, "forces"),
        (0, True, "forces"),
    ]
    assert first[0]["reason"].startswith("forces infeasible: f_max = 1 N is too low")
    assert all(s["grasp"] == 1 and s["stage"] == "reach" for s in choice.skipped[2:])
    assert choice.solution.ok and choice.torques.within_limits
    # reach.json lists the reach attempts only: grasp 0 never cost an IK solve
    assert {r.grasp_index for r in choice.tried} == {1}


def test_the_reason_when_every_grasp_is_skipped():
    from executor.scenario.choice import stop_reason

    reach = [
        {"grasp": 0, "fingers_swapped": False, "stage": "reach", "reason": "palm low"},
        {"grasp": 0, "fingers_swapped": True, "stage": "plan", "reason": "contact 2 low"},
    ]
    assert stop_reason(reach) == (
        "reach", "unreachable: grasp 0: palm low; grasp 0 swapped: contact 2 low", 1
    )  # fmt: skip
    forces = {"grasp": 1, "fingers_swapped": False, "stage": "forces", "reason": "forces x"}
    assert stop_reason([forces]) == ("forces", "forces x", 1)
    assert stop_reason([*reach, forces]) == (
        "forces", "forces x (grasp 1; 2 other grasp orders skipped too, result.json 'skipped')", 1
    )  # fmt: skip


# --- end to end -----------------------------------------------------------------------


def test_a_urdf_box_is_held_with_the_urdfs_mass_and_centre_of_mass(tmp_path, capsys):
    box_urdf(tmp_path, mass=0.2, inertia=1.0)
    path = scenario_file(tmp_path, 'urdf = "box.urdf"')
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 0
    captured = capsys.readouterr()
    (warning,) = captured.err.splitlines()
    assert warning.startswith("fcgrasp: warning: scenario 's': object.urdf's <inertial> inertia")
    result = json.loads((tmp_path / "out" / "result.json").read_text())
    assert result["held"] and result["mass"] == 0.2 and result["mass_source"] == "urdf"
    assert result["support_faces"]["run"] == result["support_faces"]["as_it_stands"]
    assert "rests the object" not in captured.out
    plan = json.loads((tmp_path / "out" / "plan.json").read_text())
    assert plan["tip_radius"] == result["tip_radius"] == pytest.approx(0.01)
    np.testing.assert_allclose(plan["object"]["center_of_mass"], [0.005, 0, 0.02], atol=1e-12)
    for grasp in plan["grasps"]:  # no contact lower than the fingertip above the table
        assert min(c["point"][2] for c in grasp["contacts"]) >= 0.01


def test_a_pybullet_random_urdf_object_runs_with_notes_of_its_resting_face(tmp_path, capsys):
    pybullet_data = pytest.importorskip("pybullet_data")
    urdf = os.path.join(pybullet_data.getDataPath(), "random_urdfs/009/009.urdf")
    path = scenario_file(tmp_path, f'urdf = "{Path(urdf).as_posix()}"')
    code = main(["run", str(path), "--out", str(tmp_path / "out")])
    captured = capsys.readouterr()
    result = json.loads((tmp_path / "out" / "result.json").read_text())
    assert code == 0 and result["held"], result["reason"]
    assert result["mass"] == 0.1 and result["mass_source"] == "urdf"
    # its ixx = iyy = 1 kg m² (izz = 0) is some 10⁴ times the solid's: warned, not used
    assert "object.urdf's <inertial> inertia (ixx, iyy, izz = 1, 1, 0 kg m^2)" in captured.err
    # as given it stands on no face; the run rests it on its most stable one, and says so
    support = result["support_faces"]
    assert support["as_it_stands"] == [] and len(support["run"]) == 1
    (note,) = [n for n in result["notes"] if "rests the object" in n]
    assert f"on face(s) {support['run']} (object.pose: its most stable resting pose)" in note
    assert f"note: {note}" in captured.out
    # grasps skipped before the executed one are named with their stage and reason
    for entry in result["skipped"]:
        assert entry["stage"] in ("plan", "forces", "reach", "torques") and entry["reason"]
