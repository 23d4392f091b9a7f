"""executor.hand.collision: the palm against the digits (self-collision)."""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin
import pytest

from executor.hand import collision as hand_collision
from executor.hand.collision import (
    body_name,
    find_collisions,
    palm_digit_shapes,
    palm_object,
    placements,
)
from executor.hand.kinematics import update
from executor.hand.model import DIGITS, default_hand

# Half a metre above the table, so that no table rule fires.
HIGH = pin.SE3(np.eye(3), np.array([0.0, 0.0, 0.5]))


def _collisions(joints: dict[str, float] | None = None, wrist: pin.SE3 = HIGH) -> list:
    hand = default_hand()
    return find_collisions(hand, update(hand, hand.configuration(wrist, joints)), None)


def _palm_distance(joints: dict[str, float], body: str) -> float:
    """coal distance (m) between the palm box and one link's shape."""
    hand = default_hand()
    objects = hand.collision_model.geometryObjects
    poses = placements(hand, update(hand, hand.configuration(HIGH, joints)))
    palm = next(k for k, obj in enumerate(objects) if obj.name == palm_object(hand).name)
    shape = next(k for k in range(len(objects)) if body_name(hand, k) == body)
    return coal.distance(
        objects[palm].geometry,
        poses[palm],
        objects[shape].geometry,
        poses[shape],
        coal.DistanceRequest(),
        coal.DistanceResult(),
    )


def test_palm_is_checked_against_every_digit_shape_but_the_bases() -> None:
    hand = default_hand()
    names = {body_name(hand, k) for k in palm_digit_shapes(hand)}
    assert names == {f"{d}_{link}" for d in DIGITS for link in ("proximal", "distal", "tip")}


@pytest.mark.parametrize(
    "wrist",
    [HIGH, pin.SE3(pin.rpy.rpyToMatrix(0.3, -2.5, 1.0), np.array([0.1, -0.2, 0.4]))],
    ids=["upright", "turned"],
)
def test_initial_pose_has_no_self_collision(wrist: pin.SE3) -> None:
    assert _collisions(None, wrist) == []


@pytest.mark.parametrize("digit", DIGITS)
def test_digit_curled_into_the_palm_is_a_collision(digit: str) -> None:
    # Proximal and distal flexed 75 deg each (limits 90 deg): the distal phalanx
    # points back down into the palm box and the fingertip is inside it.
    joints = {f"{digit}_prox": np.radians(75.0), f"{digit}_dist": np.radians(75.0)}
    found = {(c.body, c.other): c.distance for c in _collisions(joints)}
    assert set(found) == {(f"{digit}_distal", "palm"), (f"{digit}_tip", "palm")}
    assert found[(f"{digit}_distal", "palm")] < -0.005
    assert found[(f"{digit}_tip", "palm")] < -0.010
    text = [str(c) for c in _collisions(joints)]
    assert any(t.startswith(f"{digit}_distal vs palm (") for t in text)


def test_fingertip_just_touching_the_palm_is_a_collision() -> None:
    # Proximal 60 deg, distal 85 deg: the fingertip sphere 0.27 mm into the palm.
    found = _collisions({"f1_prox": np.radians(60.0), "f1_dist": np.radians(85.0)})
    assert [(c.body, c.other) for c in found] == [("f1_tip", "palm")]
    assert found[0].distance == pytest.approx(-0.27e-3, abs=0.02e-3)


def test_palm_rule_keeps_the_self_margin(monkeypatch: pytest.MonkeyPatch) -> None:
    # Proximal 60 deg, distal 80 deg: the fingertip 1.86 mm clear of the palm.
    joints = {"f1_prox": np.radians(60.0), "f1_dist": np.radians(80.0)}
    assert _collisions(joints) == []
    monkeypatch.setattr(hand_collision, "SELF_MARGIN", 0.002)
    found = [c for c in _collisions(joints) if c.other == "palm"]
    assert [c.body for c in found] == ["f1_tip"]
    assert found[0].distance == pytest.approx(1.86e-3, abs=0.01e-3)


@pytest.mark.parametrize("digit", DIGITS)
def test_proximal_stays_clear_of_the_palm_over_a_grid_of_its_range(digit: str) -> None:
    # Why the proximal phalanx is checked without being excluded: over a 5 x 19 grid of
    # its abduction x flexion range it stays 6 mm (15 mm joint height - 9 mm radius) clear.
    hand = default_hand()
    names = list(hand.joint_names)
    abd, prox = names.index(f"{digit}_abd"), names.index(f"{digit}_prox")
    distances = [
        _palm_distance({f"{digit}_abd": a, f"{digit}_prox": p}, f"{digit}_proximal")
        for a in np.linspace(hand.lower[abd], hand.upper[abd], 5)
        for p in np.linspace(hand.lower[prox], hand.upper[prox], 19)
    ]
    assert min(distances) == pytest.approx(0.006, abs=1e-6)


def _tip_collisions(found: list) -> set[tuple[str, str]]:
    return {(c.body, c.other) for c in found if c.body.endswith("_tip")}


def test_forced_collisions_are_found_by_every_configuration_near_the_targets() -> None:
    """Soundness of the pre-IK rejection: a configuration whose fingertips are within the
    tolerance of targets has every collision forced_collisions names for those targets
    (worst case: each target the tolerance away from its fingertip), and it is not vacuous."""
    hand = default_hand()
    rng = np.random.default_rng(5)
    tolerance = 0.0005
    fired = 0
    for _ in range(400):
        wrist = pin.SE3(pin.exp3(rng.normal(size=3)), rng.uniform([-0.1, -0.1, 0.0], 0.12))
        q = hand.configuration(wrist, rng.uniform(hand.lower, hand.upper))
        data = update(hand, q)
        tips = np.array([data.oMf[i].translation for i in hand.tip_frame_ids])
        away = rng.normal(size=(3, 3))
        targets = tips + tolerance * away / np.linalg.norm(away, axis=1, keepdims=True)
        forced = _tip_collisions(hand_collision.forced_collisions(hand, targets, tolerance))
        assert forced <= _tip_collisions(find_collisions(hand, data, None))
        fired += bool(forced)
    assert fired > 40


@pytest.mark.parametrize(("offset", "forced"), [(-1e-6, True), (1e-6, False)])
def test_a_fingertip_target_is_forced_below_the_table_from_r_minus_the_tolerance(
    offset: float, forced: bool
) -> None:
    hand = default_hand()
    z = hand.tip_radius - 0.0005 + offset
    targets = np.array([[0.0, 0.0, z], [0.05, 0.0, 0.05], [0.0, 0.05, 0.05]])
    found = hand_collision.forced_collisions(hand, targets, 0.0005)
    assert [(c.body, c.other) for c in found] == ([("f1_tip", "table")] if forced else [])
    if forced:
        assert found[0].distance == pytest.approx(offset, abs=1e-12)


@pytest.mark.parametrize(("offset", "forced"), [(-1e-6, True), (1e-6, False)])
def test_fingertip_targets_are_forced_to_overlap_closer_than_2r_minus_twice_the_tolerance(
    offset: float, forced: bool
) -> None:
    hand = default_hand()
    gap = 2 * hand.tip_radius - 2 * 0.0005 + offset
    targets = np.array([[0.0, 0.0, 0.05], [0.0, gap, 0.05], [0.1, 0.0, 0.05]])
    found = hand_collision.forced_collisions(hand, targets, 0.0005)
    assert [(c.body, c.other) for c in found] == ([("f1_tip", "f2_tip")] if forced else [])


def test_distances_are_printed_with_the_digits_that_tell_them_from_their_limit():
    """0.998 mm against the 1 mm object clearance read "(1.00 mm)"; a retraction "-0.0 mm"."""
    from executor.reaching.approach import Approach

    collision = hand_collision.Collision(
        "f1_distal", "object", 0.000998, hand_collision.OBJECT_MARGIN
    )
    assert str(collision) == "f1_distal vs object (0.998 mm)"
    assert (
        str(hand_collision.Collision("f1_tip", "f2_tip", -0.007)) == "f1_tip vs f2_tip (-7.00 mm)"
    )
    assert hand_collision.millimetres(0.0019999, 0.002, 1) == "1.9999"
    approach = Approach(
        np.zeros((1, 16)), np.array([0.003, 0.003, -1e-12]), 0, ("free", "free", "collision"), 0.002
    )
    assert approach.reason == "no clear approach: finger 3 retracts only 0.0 mm (collision) < 2 mm"


def _scene_of(mesh) -> hand_collision.Scene:
    return hand_collision.Scene.from_mesh(mesh.vertices, mesh.faces)


def test_the_inside_test_skips_only_points_outside_the_bounding_box() -> None:
    import trimesh

    mesh = trimesh.creation.icosphere(subdivisions=2, radius=0.05)
    mesh.apply_translation([0.01, -0.02, 0.05])
    scene = _scene_of(mesh)
    points = np.random.default_rng(3).uniform(-0.08, 0.12, size=(400, 3))
    inside = scene.contains(points)
    assert np.array_equal(inside, scene._winding_inside(points))  # every point tested
    assert np.array_equal(inside, mesh.contains(points))
    assert 0 < inside.sum() < len(points)


def test_the_bounding_box_distance_is_a_lower_bound_of_the_distance_to_the_object() -> None:
    import trimesh

    mesh = trimesh.creation.box((0.04, 0.06, 0.08))
    mesh.apply_transform(trimesh.transformations.rotation_matrix(0.5, [1, 2, 3]))
    scene = _scene_of(mesh)
    points = np.random.default_rng(4).uniform(-0.15, 0.15, size=(300, 3))
    true = np.abs(trimesh.proximity.signed_distance(mesh, points))
    bound = scene.box_distance(points)
    assert np.all(bound <= true + 1e-12)
    assert np.all(bound[mesh.contains(points)] == 0.0)


@pytest.mark.parametrize("shape", ["box", "cylinder", "sphere"])
def test_a_shape_lies_inside_its_bounding_sphere(shape: str) -> None:
    geometry = {
        "box": coal.Box(0.1, 0.08, 0.02),
        "cylinder": coal.Cylinder(0.009, 0.055),
        "sphere": coal.Sphere(0.01),
    }[shape]
    radius = hand_collision.bounding_radius(geometry)
    probe = coal.Sphere(1e-9)
    for direction in np.random.default_rng(5).normal(size=(50, 3)):
        direction /= np.linalg.norm(direction)
        at = coal.Transform3s(np.eye(3), direction * (radius + 1e-6))
        request, result = coal.DistanceRequest(), coal.DistanceResult()
        assert coal.distance(geometry, coal.Transform3s(), probe, at, request, result) > 0
