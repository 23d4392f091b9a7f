"""Plans do not change under a rigid motion and a float32 STL round trip (issue 19, part 2).

A corpus of solids (prisms of 3 to 12 sides with irregular outlines, frusta,
extrusions with pockets, random convex hulls, and pybullet_data random_urdfs
objects) is planned in its own pose, in double precision, and again after a
random rotation and translation written to an STL file (float32 vertices) and
read back. The face sets of §3.1 with their verdicts, the ranking's order and
reasons, and the chosen grasps must come out the same.

Face ids: the loader numbers a face by its first triangle in the file, and an STL
keeps the triangle order, so the moved solid's ids are the original's; the test
checks that (by the moved centroids) rather than assuming it. The URDF objects'
faces are planar patches merged from a tessellation, and that merge (upstream of
the planner) depends on the tessellation, which a motion through float32 changes: for
those, the loaded model itself is moved, with float32 coordinates, and keeps its faces
and ids.
"""

from __future__ import annotations

import dataclasses
import tempfile
import warnings
from functools import cache
from pathlib import Path

import numpy as np
import pytest
import trimesh
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from fcgrasp import shapes
from fcgrasp.loading import load_polyhedron, polyhedron_from_arrays
from fcgrasp.planner import plan
from fcgrasp.polyhedron import Polyhedron

MUS = (0.3, 0.5, 0.8)
URDF_OBJECTS = tuple(range(20))
"""pybullet_data random_urdfs 000-019 (issue 19's 20 objects; 000-039 all plan the same), each
loaded and planned twice, about 0.1-4.5 s an object."""


def _outline(rng: np.random.Generator, sides: int) -> np.ndarray:
    """An irregular simple outline: a regular polygon with its corners moved in and around."""
    angles = 2 * np.pi * (np.arange(sides) + rng.uniform(-0.25, 0.25, sides)) / sides
    radii = 0.04 * rng.uniform(0.75, 1.0, sides)
    return np.column_stack([radii * np.cos(angles), radii * np.sin(angles)])


def _prism(seed: int) -> trimesh.Trimesh:
    rng = np.random.default_rng(seed)
    sides = 3 + seed % 10
    outline = _outline(rng, sides) if seed >= 10 else shapes.regular_polygon(sides, 0.04)
    return shapes.prism(outline, rng.uniform(0.03, 0.1))


def _frustum(seed: int) -> trimesh.Trimesh:
    rng = np.random.default_rng(100 + seed)
    sides = 3 + seed % 6
    bottom = _outline(rng, sides) if seed % 2 else shapes.regular_polygon(sides, 0.04)
    top = rng.uniform(0.4, 0.8) * bottom
    height = rng.uniform(0.03, 0.08)
    points = np.vstack([np.column_stack([bottom, np.zeros(sides)]),
                        np.column_stack([top, np.full(sides, height)])])  # fmt: skip
    return trimesh.convex.convex_hull(points)


def _pocket(seed: int) -> trimesh.Trimesh:
    """An extrusion of a rectangle with a rectangular notch cut into one side (a U or an L)."""
    rng = np.random.default_rng(200 + seed)
    w, d = rng.uniform(0.06, 0.1), rng.uniform(0.04, 0.07)
    a, b = sorted(rng.uniform(0.15, 0.85, 2) * w)
    depth = rng.uniform(0.3, 0.7) * d
    if seed % 2:  # an L: the notch at a corner
        outline = [(0, 0), (w, 0), (w, d - depth), (a, d - depth), (a, d), (0, d)]
    else:
        outline = [(0, 0), (w, 0), (w, d), (b, d), (b, d - depth), (a, d - depth), (a, d), (0, d)]
    return shapes.prism(np.array(outline, dtype=float), rng.uniform(0.03, 0.08))


def _hull(seed: int) -> trimesh.Trimesh:
    rng = np.random.default_rng(300 + seed)
    points = rng.normal(size=(8 + 2 * seed, 3)) * [0.05, 0.04, 0.03]
    return trimesh.convex.convex_hull(points)


MESHES = (
    [("prism", _prism, seed) for seed in range(20)]
    + [("frustum", _frustum, seed) for seed in range(8)]
    + [("pocket", _pocket, seed) for seed in range(6)]
    + [("hull", _hull, seed) for seed in range(8)]
)


@cache
def _mesh(index: int) -> trimesh.Trimesh:
    _, build, seed = MESHES[index]
    return build(seed)


def _motion(seed: int) -> np.ndarray:
    """A random rigid motion (4 x 4): any rotation, a translation up to 0.5 m."""
    rng = np.random.default_rng(seed)
    transform = np.eye(4)
    transform[:3, :3] = Rotation.random(random_state=rng).as_matrix()
    transform[:3, 3] = rng.uniform(-0.5, 0.5, 3)
    return transform


def _through_stl(vertices: np.ndarray, triangles: np.ndarray) -> Polyhedron:
    """The solid written to a binary STL (float32) and read back by the loader."""
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "moved.stl"
        trimesh.Trimesh(vertices, triangles, process=False).export(path)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return load_polyhedron(path)


def _matching(original: Polyhedron, moved: Polyhedron, transform: np.ndarray) -> dict[int, int]:
    """Moved face id -> original face id, by the faces' centroids moved back (and areas)."""
    assert len(moved.faces) == len(original.faces), "the moved solid has other faces"
    rotation, shift = transform[:3, :3], transform[:3, 3]
    back = (np.array([f.centroid for f in moved.faces]) - shift) @ rotation
    ahead = np.array([f.centroid for f in original.faces])
    size = float(np.ptp(original.vertices, axis=0).max())
    distance = np.linalg.norm(back[:, None, :] - ahead[None, :, :], axis=2)
    nearest = distance.argmin(axis=1)
    assert (distance[np.arange(len(back)), nearest] < 1e-4 * size).all(), "a face has moved"
    assert len(set(nearest.tolist())) == len(nearest), "two faces match one"
    return {
        face.id: original.faces[int(k)].id for face, k in zip(moved.faces, nearest, strict=True)
    }


def _signature(polyhedron: Polyhedron, mu: float, rename: dict[int, int] | None = None):
    """Every §3.1 set with its verdict, the ranking (order and reasons) and the grasps' sets."""
    result = plan(polyhedron, mu, top_k=3)

    def ids(face_set) -> tuple[int, int, int]:
        return tuple(rename[i] for i in face_set.ids) if rename else face_set.ids

    sets = sorted((ids(s), s.kind, s.stage) for s in result.face_sets)
    ranking = [(ids(r.face_set), r.reason) for r in result.ranking]
    grasps = [ids(g.face_set) for g in result.grasps]
    failures = [(tuple(rename[i] for i in f) if rename else f, why) for f, why in result.failures]
    return {"sets": sets, "ranking": ranking, "grasps": grasps, "failures": failures}


def _assert_same(before: dict, after: dict) -> None:
    """Equal signatures, with the first difference named."""
    for key in before:
        if key == "sets":
            differ = sorted(set(before[key]) ^ set(after[key]))
            assert not differ, f"face sets differ: {differ[:6]}"
        else:
            assert before[key] == after[key], f"{key} differ: {before[key][:5]} -> {after[key][:5]}"


@cache
def _reference(index: int, mu: float):
    mesh = _mesh(index)
    polyhedron = polyhedron_from_arrays(mesh.vertices, mesh.faces, source=MESHES[index][0])
    return polyhedron, _signature(polyhedron, mu)


@settings(
    max_examples=40,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(
    index=st.integers(0, len(MESHES) - 1),
    mu=st.sampled_from(MUS),
    seed=st.integers(0, 2**31 - 1),
)
def test_plans_survive_a_rigid_motion_and_float32(index: int, mu: float, seed: int) -> None:
    original, before = _reference(index, mu)
    transform = _motion(seed)
    mesh = _mesh(index)
    moved = _through_stl(mesh.vertices @ transform[:3, :3].T + transform[:3, 3], mesh.faces)
    rename = _matching(original, moved, transform)
    assert all(k == v for k, v in rename.items()), "the loader numbered the moved faces otherwise"
    # The table is not moved with the object: it keeps resting on the same faces.
    moved = moved.with_support_faces([i for i in rename if rename[i] in original.support_faces])
    _assert_same(before, _signature(moved, mu))


def test_every_kind_of_the_corpus_is_covered() -> None:
    """The corpus holds every side count of 3 to 12, and each kind plans some accepted set."""
    sides = {3 + seed % 10 for name, _, seed in MESHES if name == "prism"}
    assert sides == set(range(3, 13))
    for kind in ("prism", "frustum", "pocket", "hull"):
        indices = [i for i, (name, _, _) in enumerate(MESHES) if name == kind]
        assert any(_reference(i, 0.5)[1]["grasps"] for i in indices), kind


def _urdf(number: int) -> Path:
    import pybullet_data

    return Path(pybullet_data.getDataPath()) / "random_urdfs" / f"{number:03d}/{number:03d}.urdf"


def _float32(points: np.ndarray) -> np.ndarray:
    return np.asarray(points, dtype=np.float32).astype(float)


def _moved_model(polyhedron: Polyhedron, transform: np.ndarray) -> Polyhedron:
    """The loaded model itself moved, each 3-D point stored as float32 (faces kept as merged).

    The loader's patch merge is not invariant under a motion (issue 19; its report): the
    moved mesh read again can merge other patches. Moving the model keeps the patches and
    tests the planner alone. Normals are turned in double precision and rounded to float32.
    """
    rotation, shift = transform[:3, :3], transform[:3, 3]

    def move(points):
        return _float32(np.asarray(points) @ rotation.T + shift)

    faces = []
    for face in polyhedron.faces:
        normal = _float32(rotation @ face.normal)
        normal /= np.linalg.norm(normal)
        centroid = move(face.centroid)
        faces.append(dataclasses.replace(
            face, vertices=move(face.vertices), holes=tuple(move(h) for h in face.holes),
            normal=normal, centroid=centroid, offset=float(normal @ centroid),
            triangles=move(face.triangles.reshape(-1, 3)).reshape(-1, 3, 3),
        ))  # fmt: skip
    return dataclasses.replace(
        polyhedron,
        vertices=move(polyhedron.vertices),
        faces=tuple(faces),
        center_of_mass=move(polyhedron.center_of_mass),
    )


@pytest.mark.parametrize("number", URDF_OBJECTS)
def test_random_urdf_plans_survive_a_rigid_motion(number: int) -> None:
    """A random_urdfs object's loaded model moved rigidly (float32) plans the same at μ 0.5."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        original = load_polyhedron(_urdf(number))
    moved = _moved_model(original, _motion(number))
    _assert_same(_signature(original, 0.5), _signature(moved, 0.5))
