"""``fcgrasp reach`` and executor.reaching: reachable grasps on the shipped objects, reasons."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from test_reach_plans import GRASPS, OBJECTS, plan_document, write_plan

from executor.cli import main
from executor.plans.reader import parse_plan
from executor.reaching.ik import IKOptions


def _reach(capsys, path, *extra) -> tuple[int, dict]:
    code = main(["reach", str(path), "--json", *extra])
    return code, json.loads(capsys.readouterr().out)


@pytest.mark.parametrize("name", sorted(GRASPS))
def test_shipped_objects_have_a_reachable_grasp_on_target_without_collision(tmp_path, capsys, name):
    path = write_plan(tmp_path, "plan.json", plan_document(OBJECTS / name, GRASPS[name]))
    code, doc = _reach(capsys, path)
    assert code == 0 and doc["schema"] == 1 and doc["reachable"] and doc["reason"] is None
    assert doc["grasp_index"] == 0 and doc["collisions"] == []
    assert [f["finger"] for f in doc["fingers"]] == [1, 2, 3]
    for finger in doc["fingers"]:
        assert finger["error_mm"] < 0.5 and finger["pad_angle_deg"] < 60.0
        gap = np.linalg.norm(np.subtract(finger["tip"], finger["target"])) * 1e3
        assert gap == pytest.approx(finger["error_mm"], abs=1e-6)
    assert set(doc["joints"]) == {
        f"{d}_{j}" for d in ("f1", "f2", "th") for j in ("abd", "prox", "dist")
    }
    assert len(doc["wrist_pose"]["xyz"]) == 3
    assert np.linalg.norm(doc["wrist_pose"]["quat_xyzw"]) == pytest.approx(1.0)
    # The palm is above the object (wrist higher than every target).
    assert doc["wrist_pose"]["xyz"][2] > max(f["target"][2] for f in doc["fingers"])


def test_targets_are_sphere_centres_off_the_contacts_in_the_world(tmp_path, capsys):
    points, normals = GRASPS["cube.stl"][0]
    path = write_plan(
        tmp_path, "plan.json", plan_document(OBJECTS / "cube.stl", [(points, normals)])
    )
    pose = [0.1, -0.05, 0.0, 0.0, 0.0, 0.6]
    code, doc = _reach(capsys, path, "--object-pose", *map(str, pose))
    assert code == 0
    assert doc["object_pose"]["xyz"] == pytest.approx(pose[:3], abs=1e-15)
    assert doc["object_pose"]["rpy"] == pytest.approx(pose[3:], abs=1e-15)
    c, s = np.cos(0.6), np.sin(0.6)
    rotation = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    for finger, p, n in zip(doc["fingers"], points, normals, strict=True):
        expected = rotation @ (np.asarray(p) - 0.01 * np.asarray(n)) + pose[:3]
        np.testing.assert_allclose(finger["target"], expected, atol=1e-12)


def test_grasp_wider_than_the_hand_is_unreachable_with_that_reason(tmp_path, capsys):
    # box.obj scaled 4x: 40 x 24 x 16 cm; grasp across its 40 cm length.
    points = [[0.2, -0.03, 0.08], [0.2, 0.03, 0.08], [-0.2, 0.0, 0.08]]
    normals = [[-1, 0, 0], [-1, 0, 0], [1, 0, 0]]
    document = plan_document(OBJECTS / "box.obj", [(points, normals)], scale=4.0)
    code, doc = _reach(capsys, write_plan(tmp_path, "plan.json", document))
    assert code == 1 and not doc["reachable"] and doc["grasp_index"] is None
    assert "span" in doc["tried"][0]["reason"] and "none of the 1" in doc["reason"]


def test_grasps_are_tried_in_rank_order_and_the_first_reachable_is_reported(tmp_path, capsys):
    # (a 60 cm wide grasp of the 5 cm cube was the first one: contacts off the mesh are
    # bad input now, plan_mesh.check_contacts)
    # Grasp 0 has two fingertips 12 mm apart: unreachable in either finger order.
    close = (
        [[0.025, -0.006, 0.03], [0.025, 0.006, 0.03], [-0.025, 0.0, 0.03]],
        [[-1, 0, 0], [-1, 0, 0], [1, 0, 0]],
    )
    document = plan_document(OBJECTS / "cube.stl", [close, GRASPS["cube.stl"][0]])
    code, doc = _reach(capsys, write_plan(tmp_path, "plan.json", document))
    assert code == 0 and doc["grasp_index"] == 1 and not doc["fingers_swapped"]
    tried = [(t["grasp_index"], t["fingers_swapped"], t["reachable"]) for t in doc["tried"]]
    assert tried == [(0, False, False), (0, True, False), (1, False, True)]


def test_fingers_that_put_the_palm_under_the_table_are_rejected_before_the_ik(tmp_path, capsys):
    """Fingers 1 and 2 swapped on the box: the palm would come from below the table. Rejected
    with that reason and no IK iteration (the IK spent 200 on it); the five IK starts do
    find nothing either."""
    from executor.hand.model import default_hand
    from executor.reaching.ik import Targets, solve_grasp_ik
    from executor.reaching.reach import scene_for

    points, normals = GRASPS["box.obj"][0]
    mirrored = ([points[1], points[0], points[2]], [normals[1], normals[0], normals[2]])
    document = plan_document(OBJECTS / "box.obj", [mirrored, GRASPS["box.obj"][0]])
    code, doc = _reach(capsys, write_plan(tmp_path, "plan.json", document))
    # Grasp 0 swapped is the box's grasp: tried before grasp 1 (executor.reaching.reach.candidates).
    assert code == 0 and doc["grasp_index"] == 0 and doc["fingers_swapped"]
    assert [(t["grasp_index"], t["fingers_swapped"]) for t in doc["tried"]] == [
        (0, False),
        (0, True),
    ]
    first = doc["tried"][0]
    assert first["reason"].startswith("palm under the table: fingers 1 and 2 in this order")
    assert first["report"]["iterations"] == 0
    plan = parse_plan(document)
    pose, scene = scene_for(plan, None)
    grasp = plan.grasps[0]
    hand = default_hand()
    targets = Targets.from_contacts(
        [pose.act(p) for p in grasp.points], grasp.normals @ pose.rotation.T, hand.tip_radius
    )
    assert not solve_grasp_ik(hand, targets, scene).best.feasible(IKOptions())


def test_without_grasps_list_the_single_grasp_is_used(tmp_path, capsys):
    document = plan_document(OBJECTS / "cube.stl", GRASPS["cube.stl"][:1])
    del document["grasps"]
    code, doc = _reach(capsys, write_plan(tmp_path, "plan.json", document))
    assert code == 0 and doc["grasp_index"] == 0


def test_fingers_too_close_together_collide_and_are_unreachable(tmp_path, capsys):
    # Two 20 mm fingertips 12 mm apart on the same face must overlap: rejected before the
    # IK (which spent 200 iterations on it), 12 + 2 x 0.5 - 20 = -7 mm apart at best.
    points = [[0.025, -0.006, 0.03], [0.025, 0.006, 0.03], [-0.025, 0.0, 0.03]]
    normals = [[-1, 0, 0], [-1, 0, 0], [1, 0, 0]]
    document = plan_document(OBJECTS / "cube.stl", [(points, normals)])
    code, doc = _reach(capsys, write_plan(tmp_path, "plan.json", document))
    tried = doc["tried"][0]
    assert code == 1 and tried["report"]["iterations"] == 0
    assert tried["reason"].startswith("collision whatever the IK: f1_tip vs f2_tip (-7.00 mm)")


def test_a_cube_too_small_for_the_fingertips_is_unreachable_before_any_ik(tmp_path, capsys):
    """The shipped cube at a third of its size (15 mm): a side contact is 7.5 mm above the
    table, so a 10 mm fingertip on it is below the table whatever the IK does. Every
    candidate is rejected before the IK; the IK spent 321 iterations (3 s) on them."""
    from executor.json_output import to_jsonable
    from fcgrasp.loading import load_polyhedron
    from fcgrasp.planner import plan
    from fcgrasp.report import plan_document as planner_document

    cube = load_polyhedron(OBJECTS / "cube.stl", scale=0.3).with_support_faces([4])
    result = plan(cube, 0.5, top_k=5)
    document = to_jsonable({"schema": 1, **planner_document(result, scale=0.3)})
    code, doc = _reach(capsys, write_plan(tmp_path, "plan.json", document))
    assert code == 1 and not doc["reachable"] and len(doc["tried"]) == 10
    assert all(t["report"]["iterations"] == 0 for t in doc["tried"])
    reasons = [t["reason"] for t in doc["tried"]]
    forced = [r for r in reasons if r.startswith("collision whatever the IK: ")]
    assert len(forced) == 6 and all("_tip vs table (-2.00 mm)" in r for r in forced)
    assert all(r in forced or r.startswith("palm under the table") for r in reasons)


@pytest.mark.parametrize(
    "mutate, message",
    [
        (lambda d: d["grasps"][0]["contacts"].pop(), "needs fingers 1, 2 and 3, got [1, 2]"),
        (lambda d: d.update(schema=7), "schema"),
        (lambda d: d.pop("schema"), "missing key 'schema'"),
        (lambda d: d["grasps"][0]["contacts"][0].update(normal=[0, 0, 0]), "normal"),
        # JSON types are not converted: finger 1.7 was read as finger 1, "0.1" as 0.1.
        (
            lambda d: d["grasps"][0]["contacts"][0].update(finger=1.7),
            "grasps[0].contacts[0].finger must be an integer, got 1.7",
        ),
        (
            lambda d: d["grasps"][0]["contacts"][0].update(point=["0.1", 0, 0]),
            "grasps[0].contacts[0].point must be a number",
        ),
        (lambda d: d["object"].update(scale="2"), "object.scale must be a number"),
        (lambda d: d["object"].update(scale=-1), "object.scale must be a positive finite number"),
        # Infinity and NaN were refused in two wordings, by two checks
        (
            lambda d: d["object"].update(scale=math.inf),
            "object.scale must be a positive finite number, got Infinity",
        ),
        (
            lambda d: d["object"].update(scale=math.nan),
            "object.scale must be a positive finite number, got NaN",
        ),
        # 1.0 was taken for 1 while true was refused
        (lambda d: d.update(schema=1.0), "unsupported schema 1.0, expected 1"),
        # a face "x" was accepted; a face that is not the contact's was not looked at
        (
            lambda d: d["grasps"][0]["contacts"][0].update(face="x"),
            'grasps[0].contacts[0].face must be an integer, got "x"',
        ),
        (
            lambda d: d["grasps"][0]["contacts"][0].update(face=9),
            "grasps[0] finger 1: face 9 does not exist (faces are 0..5)",
        ),
        (
            lambda d: d["grasps"][0]["contacts"][0].update(face=0),
            "grasps[0] finger 1: the contact [0.025, -0.012, 0.03] with normal [-1.0, 0.0, 0.0] "
            "is not on its face of the mesh at scale 1 (face 0: 13 mm off it, normal 90 deg",
        ),
        # contacts planned at scale 1 read at scale 2: "unreachable" (exit 1) before
        (
            lambda d: d["object"].update(scale=2.0),
            "is not on any face of the mesh at scale 2 (face 1: 25 mm off it, normal 0 deg",
        ),
        # [-5, 0, 0] was made unit silently
        (
            lambda d: d["grasps"][0]["contacts"][0].update(normal=[-5, 0, 0]),
            "grasps[0]: the normal of finger 1 has length 5; a unit vector (within 0.001)",
        ),
        # reach answered plans that check and forces refuse (exit 0)
        (
            lambda d: d["object"].update(center_of_mass=[0.0, float("nan"), 0.0]),
            "plan.json: the centre of mass must be finite numbers",
        ),
        (lambda d: d.update(mu=0), "plan.json: mu must be a positive number up to 1000, got 0"),
        (lambda d: d.update(mu="0.5"), "'mu' must be a number"),
        # A null source was looked up as the file "None".
        (lambda d: d["object"].update(source=None), "object.source must be a mesh file name"),
        (lambda d: d.update(grasps={"a": 1}), "grasps must be a list of objects"),
    ],
)
def test_bad_plans_are_one_line_errors_with_exit_2(tmp_path, capsys, mutate, message):
    document = plan_document(OBJECTS / "cube.stl", GRASPS["cube.stl"][:1])
    mutate(document)
    code = main(["reach", str(write_plan(tmp_path, "plan.json", document))])
    err = capsys.readouterr().err
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1


def test_bad_object_pose_is_a_usage_error(tmp_path, capsys):
    path = write_plan(
        tmp_path, "plan.json", plan_document(OBJECTS / "cube.stl", GRASPS["cube.stl"])
    )
    with pytest.raises(SystemExit) as exit_info:
        main(["reach", str(path), "--object-pose", "0", "0", "0"])
    assert exit_info.value.code == 2


def test_object_pose_far_from_the_origin_is_exit_2(tmp_path, capsys):
    # At 1e300 m the IK printed thousands of eigen warnings, then answered "unreachable".
    path = write_plan(
        tmp_path, "plan.json", plan_document(OBJECTS / "cube.stl", GRASPS["cube.stl"])
    )
    code = main(["reach", str(path), "--object-pose", "1e300", "0", "0", "0", "0", "0"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert "--object-pose: the position is 1e+300 m from the origin; at most 1000 m" in err


def test_a_plan_made_on_a_side_face_is_reached_with_the_object_on_that_face(tmp_path, capsys):
    # A run rests the prism on its side face 2 and plans with it as the support face.
    # Reach placed the mesh as given (on its end, face 3): the palm went under the table
    # for every grasp (exit 1). It now rests the object on the plan's support face.
    from executor.json_output import to_jsonable
    from fcgrasp.loading import load_polyhedron
    from fcgrasp.planner import plan
    from fcgrasp.report import plan_document as planner_document

    prism = load_polyhedron(OBJECTS / "triangular_prism.ply").with_support_faces([2])
    document = to_jsonable({"schema": 1, **planner_document(plan(prism, 0.5, top_k=3))})
    assert document["object"]["support_faces"] == [2]
    path = write_plan(tmp_path, "plan.json", document)
    code, doc = _reach(capsys, path)
    assert code == 0 and doc["reachable"] and doc["collisions"] == []
    pose, _ = scene_for_plan(path)
    assert pose.rotation @ prism.faces[2].normal == pytest.approx([0.0, 0.0, 1.0], abs=1e-12)


def scene_for_plan(path):
    from executor.reaching.reach import scene_for

    return scene_for(parse_plan(json.loads(path.read_text())), None)


@pytest.mark.parametrize(
    ("support", "message"),
    [
        ("2", "object.support_faces must be a list of face ids"),
        ([1.5], "object.support_faces[0] must be an integer"),
    ],
)
def test_malformed_support_faces_are_refused(tmp_path, capsys, support, message):
    document = plan_document(OBJECTS / "box.obj", GRASPS["box.obj"])
    document["object"]["support_faces"] = support
    code = main(["reach", str(write_plan(tmp_path, "plan.json", document))])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and message in err


@pytest.mark.parametrize("pose", [[], ["--object-pose", "0", "0", "0.05", "0", "0", "0"]])
def test_a_support_face_the_mesh_does_not_have_is_refused(tmp_path, capsys, pose):
    # Only the first id was checked, and none with --object-pose.
    document = plan_document(OBJECTS / "box.obj", GRASPS["box.obj"])
    document["object"]["support_faces"] = [4, 99]
    code = main(["reach", str(write_plan(tmp_path, "plan.json", document)), *pose])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "support face 99 does not exist" in err


def test_a_support_face_the_object_cannot_rest_on_is_refused(tmp_path, capsys):
    # The L extrusion's face 2 is inside its notch: turned down, it stays 50 mm up.
    document = plan_document(OBJECTS / "l_extrusion.obj", GRASPS["l_extrusion.obj"])
    document["object"]["support_faces"] = [2]
    code = main(["reach", str(write_plan(tmp_path, "plan.json", document))])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert "cannot rest on its support faces [2]: face 2 stays 50.0 mm above the table" in err


def test_support_faces_that_include_the_mesh_bottom_keep_the_mesh_as_it_stands():
    from executor.plans.reader import Plan
    from executor.reaching.reach import scene_for

    for support in ((), (4,)):
        pose, _ = scene_for(Plan(str(OBJECTS / "box.obj"), 1.0, (), support), None)
        assert np.array_equal(pose.rotation, np.eye(3))
    turned, _ = scene_for(Plan(str(OBJECTS / "box.obj"), 1.0, (), (0,)), None)
    assert not np.allclose(turned.rotation, np.eye(3))


@pytest.mark.parametrize(
    ("support", "message"),
    [
        # side face 0 with the bottom 4 was accepted: with the bottom among them the mesh
        # stood as it is and no face was checked
        ([0, 4], "support faces [0, 4]: face 0 stays 40.0 mm above the table"),
        # reported as [0, 5], sorted, though the first one (5, the top) decides the turn
        ([5, 0], "support faces [5, 0]: face 0 stays 40.0 mm above the table"),
    ],
)
def test_every_support_face_must_lie_on_the_table(tmp_path, capsys, support, message):
    document = plan_document(OBJECTS / "box.obj", [])
    document["object"]["support_faces"] = support
    code = main(["reach", str(write_plan(tmp_path, "plan.json", document))])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and message in err


@pytest.mark.parametrize(
    ("pose", "below"),
    [(["0", "0", "-0.01", "0", "0", "0"], 10.0), (["0", "0", "0.02", "0", "1.5707963", "0"], 5.0)],
)
def test_an_object_pose_into_the_table_exits_2(tmp_path, capsys, pose, below):
    path = write_plan(
        tmp_path, "plan.json", plan_document(OBJECTS / "cube.stl", GRASPS["cube.stl"])
    )
    code = main(["reach", str(path), "--object-pose", *pose])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert f"puts the object's lowest point {below:.1f} mm below the table z = 0" in err


def _plan_file(capsys, tmp_path, mesh, *extra) -> Path:
    code = main(["plan", str(mesh), "--mu", "0.5", "--top", "3", "--json", *extra])
    assert code == 0
    path = tmp_path / "plans" / "plan.json"
    path.parent.mkdir(exist_ok=True)
    path.write_text(capsys.readouterr().out)
    return path


def test_a_plan_made_with_a_relative_mesh_path_is_read_from_anywhere(tmp_path, capsys, monkeypatch):
    # The plan recorded the path as typed ("scenarios/objects/box.obj"); read from another
    # directory, reach looked for it there and beside the plan, and exited 2.
    monkeypatch.chdir(OBJECTS.parents[1])
    path = _plan_file(capsys, tmp_path, Path("scenarios/objects/box.obj"))
    monkeypatch.chdir(tmp_path)
    assert json.loads(path.read_text())["object"]["source"] == str(OBJECTS / "box.obj")
    code, doc = _reach(capsys, path)
    assert code == 0 and doc["reachable"]


def test_a_plan_whose_mesh_is_gone_names_the_places_looked_in(tmp_path, capsys):
    document = plan_document("gone/box.obj", GRASPS["box.obj"])
    path = write_plan(tmp_path, "plan.json", document)
    code = main(["reach", str(path)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert f"object.source gone/box.obj: no such file (nor {tmp_path / 'gone/box.obj'})" in err


def test_reach_reloads_the_mesh_with_the_plans_angle_tolerance(tmp_path, capsys):
    # A side folded by 0.5 deg: 7 faces at the default tolerance, 6 at 1 deg. The plan's
    # face ids are those of the 6; reach reloaded 7 and rested the prism on a side face.
    from fcgrasp import shapes

    rise = 0.04 * math.tan(math.radians(0.5) / 2)  # the two halves of the y side 0.5 deg apart
    outline = np.array([[0, 0], [0.08, 0], [0.08, 0.04], [0.04, 0.04 + rise], [0, 0.04]])
    mesh = tmp_path / "bent.stl"
    shapes.prism(outline, 0.03).export(mesh)
    path = _plan_file(capsys, tmp_path, mesh, "--angle-tolerance", "1")
    document = json.loads(path.read_text())
    assert document["object"]["angle_tolerance"] == pytest.approx(math.radians(1.0))
    assert len(document["object"]["faces"]) == 6
    plan = parse_plan(document)
    pose, _ = scene_for_plan(path)
    assert np.array_equal(pose.rotation, np.eye(3))  # it stands on its own bottom
    code, doc = _reach(capsys, path)
    assert code == 0 and doc["reachable"]
    assert plan.angle_tolerance == pytest.approx(math.radians(1.0))


def test_a_plan_without_a_grasp_is_told_as_check_and_forces_tell_it(tmp_path, capsys):
    # An empty table header, then "unreachable: no grasp in the plan" without the plan's reason.
    document = plan_document(OBJECTS / "box.obj", [])
    document["reason"] = "no set of faces allows a force-closure grasp with mu = 0.3"
    document["object"]["center_of_mass"] = [0.0, 0.0, 0.02]  # check reads it
    path = write_plan(tmp_path, "plan.json", document)
    expected = f"the plan has no grasp ({document['reason']})"
    assert main(["reach", str(path)]) == 1
    assert capsys.readouterr().out == f"no grasp: {expected}\n"
    code, doc = _reach(capsys, path)
    assert code == 1 and doc["reason"] == expected and doc["tried"] == []
    assert main(["check", str(path)]) == 1
    assert capsys.readouterr().out == f"no grasp: {expected}\n"


def test_plan_text_numbers_the_grasps_from_0_as_the_json_and_reach_do(capsys):
    # The text said "grasp 1, 2" for what the JSON, reach and run call grasps 0, 1.
    assert main(["plan", str(OBJECTS / "box.obj"), "--mu", "0.5", "--top", "2"]) == 0
    out = capsys.readouterr().out
    assert "\ngrasp 0: faces" in out and "\ngrasp 1: faces" in out and "grasp 2:" not in out
    assert "sets pass the orientation test of §3.1" in out


def _prism(path: Path, sides: int, height: float, radius: float = 0.03) -> Path:
    """An OBJ regular prism on z = 0, a vertex on +x, faces wound outwards."""
    angles = np.arange(sides) * 2 * np.pi / sides
    ring = [(radius * np.cos(a), radius * np.sin(a)) for a in angles]
    n = sides
    lines = [f"v {x:.17g} {y:.17g} {z:g}" for z in (0.0, height) for x, y in ring]
    lines += [f"f 1 {i + 2} {i + 1}" for i in range(1, n - 1)]  # bottom, facing down
    lines += [f"f {n + 1} {n + i + 1} {n + i + 2}" for i in range(1, n - 1)]  # top, facing up
    for i in range(n):
        j = (i + 1) % n
        lines += [f"f {i + 1} {j + 1} {j + n + 1}", f"f {i + 1} {j + n + 1} {i + n + 1}"]
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.parametrize("yaw", [0.25, 0.5, 1.0, 2.0, -1.0])
def test_a_turn_about_the_vertical_does_not_change_reachability(tmp_path, capsys, yaw):
    """The table is unchanged and the wrist free, so the IK turns with the object.

    The fingertip task was pink's FrameTask, whose position error depends on the
    tip frame's rotation relative to the world axes: grasp 0 of this prism was
    reachable at yaw 0 and "contact off the pad: finger 1 108 deg" at 0.25.
    """
    mesh = _prism(tmp_path / "hexprism.obj", 6, 0.06)
    half = 0.03 * np.sqrt(3) / 2
    side = (np.cos(np.pi / 6), np.sin(np.pi / 6))
    points = [
        [half * side[0], half * side[1], 0.03],
        [-half * side[0], half * side[1], 0.03],
        [0.0, -half, 0.03],
    ]
    normals = [[-side[0], -side[1], 0.0], [side[0], -side[1], 0.0], [0.0, 1.0, 0.0]]
    path = write_plan(tmp_path, "plan.json", plan_document(mesh, [(points, normals)]))
    reports = []
    for turn in (0.0, yaw):
        code, doc = _reach(capsys, path, "--object-pose", "0", "0", "0", "0", "0", str(turn))
        reports.append(doc["tried"][0])
    assert code == 0 and reports[0]["reachable"] and reports[1]["reachable"]
    for report in reports:
        assert report["reason"] is None and not report["fingers_swapped"]
    np.testing.assert_allclose(
        reports[1]["report"]["pad_angles_deg"], reports[0]["report"]["pad_angles_deg"], atol=1e-6
    )


@pytest.mark.parametrize("yaw", [0.7, -2.1])
def test_a_turn_about_the_vertical_does_not_move_a_phalanx_across_its_clearance(
    tmp_path, capsys, yaw
):
    """The IK kept the phalanges exactly at the check's 1 mm object clearance, so OSQP's
    inexact steps decided the verdict: an octagonal prism's grasp 0 failed with
    "f1_distal vs object (0.997 mm)" at yaw 0 and passed at -2.1. The IK keeps
    IKOptions.clearance_margin more; the pads still differ by OSQP's inexactness."""
    mesh = _prism(tmp_path / "octprism.obj", 8, 0.05)
    apothem = 0.03 * np.cos(np.pi / 8)
    side = np.array([np.cos(np.radians(202.5)), np.sin(np.radians(202.5)), 0.0])
    points = [list(apothem * side + [0, 0, 0.025]), [0.0, 0.0, 0.05]]
    points.append(list(-apothem * side + [0, 0, 0.025]))
    normals = [list(-side), [0.0, 0.0, -1.0], list(side)]
    path = write_plan(tmp_path, "plan.json", plan_document(mesh, [(points, normals)]))
    docs = []
    for turn in (0.0, yaw):
        code, doc = _reach(capsys, path, "--object-pose", "0", "0", "0", "0", "0", str(turn))
        assert code == 0 and doc["grasp_index"] == 0 and not doc["fingers_swapped"]
        docs.append(doc)
    pads = [[f["pad_angle_deg"] for f in doc["fingers"]] for doc in docs]
    np.testing.assert_allclose(pads[1], pads[0], atol=1.0)
