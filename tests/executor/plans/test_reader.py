"""executor.plans.reader: the one plan reader, whose Plan every command takes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import fcgrasp.loading
from executor.cli import main
from executor.forces.from_plan import force_problem
from executor.plans.reader import from_planner, read_plan
from fcgrasp import load_polyhedron, plan

CUBE = Path(__file__).resolve().parents[3] / "scenarios" / "objects" / "cube.stl"


@pytest.fixture
def cube_plan(tmp_path, capsys) -> Path:
    assert main(["plan", str(CUBE), "--mu", "0.5", "--top", "2", "--json"]) == 0
    path = tmp_path / "plan.json"
    path.write_text(capsys.readouterr().out)
    return path


@pytest.mark.parametrize(
    "argv", [["check"], ["forces", "--mass", "0.1"], ["reach"]], ids=lambda a: a[0]
)
def test_each_command_loads_the_plans_mesh_once(cube_plan, monkeypatch, capsys, argv):
    # check read a plan twice (its own reader, then reach's for the mesh check).
    loaded = []
    load = fcgrasp.loading.load_polyhedron

    def counting(*args, **kwargs):
        loaded.append(args[0])
        return load(*args, **kwargs)

    monkeypatch.setattr(fcgrasp.loading, "load_polyhedron", counting)
    assert main([argv[0], str(cube_plan), *argv[1:]]) == 0
    assert len(loaded) == 1


def test_a_file_and_the_planner_give_the_same_plan(cube_plan):
    read = read_plan(cube_plan)
    made = from_planner(plan(load_polyhedron(CUBE), 0.5, top_k=2), scale=1.0)
    assert read.polyhedron is not None and made.polyhedron is not None
    assert read.mu == made.mu == 0.5 and read.support_faces == made.support_faces
    np.testing.assert_allclose(read.center_of_mass, made.center_of_mass, atol=1e-12)
    np.testing.assert_allclose(read.gravity, made.gravity, atol=1e-12)
    for a, b in zip(read.grasps, made.grasps, strict=True):
        np.testing.assert_allclose(a.points, b.points, atol=1e-12)
        np.testing.assert_allclose(a.normals, b.normals, atol=1e-12)
        assert a.faces == b.faces and a.epsilon == pytest.approx(b.epsilon, abs=1e-12)
    one, other = (force_problem(p, mass=0.1) for p in (read, made))
    np.testing.assert_allclose(one.load(), other.load(), atol=1e-12)
