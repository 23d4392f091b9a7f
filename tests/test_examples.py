"""Every script in examples/ runs from the repository root, exits 0 and prints its answer."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def run_example(name: str, *argv) -> str:
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / name), *map(str, argv)],
        capture_output=True, text=True, cwd=ROOT, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stdout + done.stderr
    return done.stdout


def test_every_example_is_tested_and_short():
    tested = {"plan_mesh.py", "reach_poses.py", "force_analysis.py", "run_scenario.py"}
    assert {p.name for p in EXAMPLES.glob("*.py")} == tested
    for path in EXAMPLES.glob("*.py"):
        assert len(path.read_text().splitlines()) <= 60, path.name


def test_plan_mesh_prints_the_grasps():
    out = run_example("plan_mesh.py", ROOT / "scenarios" / "objects" / "box.obj", 0.5)
    assert "grasp 0: faces" in out and "finger 3: point" in out and "epsilon" in out


def test_reach_poses_reaches_the_cube():
    out = run_example("reach_poses.py", 1)
    assert out.startswith("yaw   0 deg: grasp 0") and "reachable" in out


def test_force_analysis_writes_its_picture(tmp_path):
    picture = tmp_path / "forces.png"
    out = run_example("force_analysis.py", picture)
    assert "capacity over 32 directions" in out and f"picture: {picture}" in out
    assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("scenario", ["cube.toml"])
def test_run_scenario_prints_the_result(tmp_path, scenario):
    out = run_example("run_scenario.py", ROOT / "scenarios" / scenario, tmp_path / "out")
    assert out.startswith("cube: held (exit code 0)") and "result.json" in out
    assert (tmp_path / "out" / "reach.json").is_file()
