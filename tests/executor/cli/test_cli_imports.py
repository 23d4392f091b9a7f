"""What each command loads: planning commands start without the simulator, IK or plotting.

Each case runs the command in a fresh interpreter and reads ``sys.modules`` after it
(issue 17): ``plan``, ``faces`` and ``check`` load no Pinocchio, PyBullet or
matplotlib, and building the parser (``fcgrasp --help``) loads not even NumPy.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
MESH = ROOT / "scenarios/objects/paper_example.obj"
SIMULATION = ("pinocchio", "pybullet", "matplotlib", "coal", "pink")

PROBE = """
import json, sys
from executor.cli import main
try:
    code = main(sys.argv[1:])
except SystemExit as stop:
    code = stop.code
sys.stdout.flush()
loaded = sorted({name.split(".")[0] for name in sys.modules})
sys.stderr.write("\\nLOADED " + json.dumps({"code": code, "loaded": loaded}) + "\\n")
"""


def loaded_by(*argv: str) -> tuple[int, set[str]]:
    """The exit code of ``fcgrasp ARGV`` and the top-level packages it loaded."""
    done = subprocess.run(
        [sys.executable, "-c", PROBE, *argv], capture_output=True, text=True, timeout=120
    )
    line = done.stderr.rsplit("LOADED ", 1)[-1]
    report = json.loads(line)
    return report["code"], set(report["loaded"])


@pytest.fixture(scope="module")
def plan_file(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("plan") / "plan.json"
    done = subprocess.run(
        [sys.executable, "-m", "executor.cli", "plan", str(MESH), "--mu", "0.36", "--json"],
        capture_output=True, text=True, timeout=120, check=True,
    )  # fmt: skip
    path.write_text(done.stdout)
    return path


@pytest.mark.parametrize(
    "argv",
    [("plan", str(MESH), "--mu", "0.36"), ("faces", str(MESH)), ("plan", str(MESH), "--help")],
    ids=["plan", "faces", "plan-help"],
)
def test_planning_commands_load_no_simulator(argv):
    code, loaded = loaded_by(*argv)
    assert code == 0
    assert not loaded & set(SIMULATION), sorted(loaded & set(SIMULATION))


def test_check_of_a_plan_loads_no_simulator(plan_file):
    code, loaded = loaded_by("check", str(plan_file))
    assert code == 0  # the paper example's best grasp is force-closure
    assert "fcgrasp" in loaded
    assert not loaded & set(SIMULATION), sorted(loaded & set(SIMULATION))


def test_the_parser_loads_not_even_numpy():
    code, loaded = loaded_by("--help")
    assert code == 0
    assert "executor" in loaded  # the probe did run the command line
    assert not loaded & {"numpy", "scipy", "trimesh", "shapely", *SIMULATION}


def test_a_run_does_load_the_simulator(tmp_path):
    """The probe sees what a command loads: a run's own imports are there."""
    code, loaded = loaded_by("run", str(ROOT / "scenarios/too_heavy.toml"), "--out", str(tmp_path))
    assert code == 1  # too heavy: the force QP answers no before any simulation
    assert {"pinocchio", "numpy"} <= loaded
