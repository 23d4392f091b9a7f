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


CONSOLE_PROBE = """
import atexit, json, sys
from executor.cli import UNUSED_IMPORTS, console

def report():
    sys.stdout.flush()
    ran = sorted(n for n in UNUSED_IMPORTS
                 if n in sys.modules and type(sys.modules[n]).__name__ != "_Deferred")
    sys.stderr.write("\\nRAN " + json.dumps(ran) + "\\n")

atexit.register(report)
sys.argv[0] = "fcgrasp"
console()
"""


def console_run(*argv: str) -> tuple[int, str, list[str]]:
    """Exit code and stdout of the console script ``fcgrasp ARGV``, and which of the deferred
    modules (executor.cli.UNUSED_IMPORTS) ran."""
    done = subprocess.run(
        [sys.executable, "-c", CONSOLE_PROBE, *argv], capture_output=True, text=True, timeout=120
    )
    ran = json.loads(done.stderr.rsplit("RAN ", 1)[-1])
    return done.returncode, done.stdout, ran


def test_the_console_plan_runs_none_of_the_deferred_modules_and_prints_the_same():
    """A plan needs none of the deferred modules, and deferring them changes no output."""
    argv = ("plan", str(MESH), "--mu", "0.36", "--json")
    code, stdout, ran = console_run(*argv)
    assert code == 0
    assert ran == []
    by_main = "import sys; from executor.cli import main; sys.exit(main())"  # defers nothing
    plain = subprocess.run(
        [sys.executable, "-c", by_main, *argv], capture_output=True, text=True, timeout=120
    )
    assert (plain.returncode, plain.stdout) == (code, stdout)
    assert json.loads(stdout)["grasps"]  # the paper example has grasps: the output is a plan


def test_a_deferred_module_a_command_needs_runs_when_it_is_used(tmp_path):
    """`fcgrasp run` computes force capacities with scipy.optimize: deferred, it still runs."""
    code, _, ran = console_run(
        "run", str(ROOT / "scenarios/too_heavy.toml"), "--out", str(tmp_path)
    )
    assert code == 1  # too heavy: the force QP answers no before any simulation
    assert "scipy.optimize" in ran
