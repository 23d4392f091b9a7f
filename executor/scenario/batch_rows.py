"""One job run in a worker, and the row it leaves: the outcome word, exit code, numbers.

The outcome words and their exit codes are the same in the progress lines, summary.csv
and summary.json (:data:`OUTCOMES`): "held" 0; "dropped", "unreachable", "no grasp",
"infeasible" 1 (``fcgrasp run``'s negative answers, by the stage that gave them);
"refused" 2 (bad input: ``fcgrasp run`` would print one line); "timeout" 124 (the batch
ended the run after ``--timeout`` seconds, as GNU ``timeout`` exits); "crashed" 3 (an
internal error: an exception that is no answer about the grasp, or the force solvers
failing). The same job gives the same row on any backend, but for :data:`TIMING_FIELDS`.
"""

from __future__ import annotations

import json
import time
import warnings
from pathlib import Path

from executor.scenario.batch_jobs import Job

OUTCOMES = {
    "held": 0,
    "dropped": 1,
    "unreachable": 1,
    "no grasp": 1,
    "infeasible": 1,
    "refused": 2,
    "timeout": 124,
    "crashed": 3,
}
"""Every outcome word of a row and its exit code, in the order summaries count them."""
COLUMNS = (
    "name",
    "outcome",
    "exit",
    "stage",
    "grasp",
    "epsilon",
    "plan_seconds",
    "seconds",
    "input",
    "reason",
)
"""summary.csv's columns; summary.json's rows have these and ``warnings``."""
TIMING_FIELDS = ("plan_seconds", "seconds")
"""The fields that differ between two runs of the same job (wall-clock times)."""
OUTCOME_OF_STAGE = {"plan": "no grasp", "reach": "unreachable", "forces": "infeasible"}
"""The word of a negative answer (exit 1) by the stage that gave it; "simulate": dropped."""


def outcome_word(code: int, stage: str) -> str:
    """The outcome of a finished run from its exit code and stage."""
    if code == 0:
        return "held"
    if code == 1:
        return OUTCOME_OF_STAGE.get(stage, "dropped")
    return "refused" if code == 2 else "crashed"


def new_row(job: Job, outcome: str, stage: str = "", reason: str = "") -> dict:
    """A row with every column, for ``outcome``."""
    return {
        "name": job.name,
        "outcome": outcome,
        "exit": OUTCOMES[outcome],
        "stage": stage,
        "grasp": "",
        "epsilon": "",
        "plan_seconds": "",
        "seconds": "",
        "input": job.source,
        "reason": reason,
        "warnings": [],
    }


def _epsilon(out: Path, grasp: int | str) -> float | str:
    """ε of the executed grasp, else of the best planned one, from plan.json ("" if none)."""
    try:
        grasps = json.loads((out / "plan.json").read_text())["grasps"]
    except (OSError, ValueError, KeyError):
        return ""
    if not grasps:
        return ""
    return grasps[grasp if isinstance(grasp, int) else 0].get("epsilon", "")


def run_job(job: Job) -> dict:
    """Run one job in this process; its row (errors become rows, nothing is raised).

    The project's warnings are kept in the row (``warnings``), so that the batch prints
    them with the object's name instead of a worker writing them at any time.
    """
    from executor.scenario.batch_jobs import load_job
    from executor.scenario.run import run_scenario
    from fcgrasp.errors import FcgraspError, FcgraspWarning

    started = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            outcome = run_scenario(load_job(job), job.out)
            result = outcome.result
            stage = result.get("stage", "")
            row = new_row(job, outcome_word(outcome.code, stage), stage, outcome.reason or "")
            row["grasp"] = (result.get("grasp") or {}).get("index", "")
            row["epsilon"] = _epsilon(Path(job.out), row["grasp"])
            plan_time = (result.get("timing") or {}).get("plan")
            row["plan_seconds"] = "" if plan_time is None else round(plan_time, 3)
        except FcgraspError as error:
            row = new_row(job, "refused", "input", str(error))
        except Exception as error:  # a crash of one run is reported, the batch goes on
            row = new_row(job, "crashed", "error", f"{type(error).__name__}: {error}")
    row["warnings"] = [str(w.message) for w in caught if issubclass(w.category, FcgraspWarning)]
    row["seconds"] = round(time.perf_counter() - started, 3)
    return row


def warm_up() -> None:
    """Import what every run needs, once per worker (Pinocchio, PyBullet, the planner), so
    that no object's time or timeout pays for it."""
    import executor.scenario.run
    import executor.sim.run_loop  # noqa: F401
    import fcgrasp.planner  # noqa: F401
