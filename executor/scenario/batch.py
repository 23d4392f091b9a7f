"""Many scenarios in parallel processes; one row per scenario, one failure stops nothing.

A row's ``exit`` is what ``fcgrasp run`` exits with for that scenario (0 held, 1
a negative answer, 2 bad input, 3 the force solvers failed, stage "forces"), or
:data:`EXIT_CRASHED` (3) when the run raised anything else: a bug, not an answer
about the grasp, which ``fcgrasp run`` would end with a traceback; its stage is
"error" and its reason the exception's type and message.
"""

from __future__ import annotations

import csv
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from fcgrasp.errors import InputError
from fcgrasp.output_dir import make_output_dir

COLUMNS = ("scenario", "exit", "held", "stage", "grasp", "seconds", "reason")
REASON_WIDTH = 200
"""Characters of a reason in the printed summary table; summary.csv keeps it whole."""


def short_reason(reason: str, width: int = REASON_WIDTH) -> str:
    """``reason`` cut after ``width - 1`` characters for the table, then a note that the CSV
    has the rest (12 unreachable attempts made a 1,500-character row and separator)."""
    if len(reason) <= width:
        return reason
    return reason[: width - 1].rstrip() + "… (whole reason in summary.csv)"


EXIT_CRASHED = 3
"""A row's exit when its run crashed (neither an answer, 1, nor bad input, 2)."""


def run_one(path: str, out: str) -> dict:
    """Run one scenario in this process; the summary row (errors become rows too)."""
    from executor.scenario.file import load_scenario
    from executor.scenario.run import run_scenario
    from fcgrasp.errors import FcgraspError

    started = time.perf_counter()
    row = {"scenario": Path(path).stem, "grasp": "", "stage": "", "held": False}
    try:
        scenario = load_scenario(path)
        outcome = run_scenario(scenario, Path(out) / Path(path).stem)
        grasp = outcome.result.get("grasp") or {}
        row.update(exit=outcome.code, held=outcome.held, stage=outcome.result.get("stage", ""),
                   grasp=grasp.get("index", ""), reason=outcome.reason or "")  # fmt: skip
    except FcgraspError as error:
        row.update(exit=2, stage="input", reason=str(error))
    except Exception as error:  # a crash of one run is reported, the batch goes on
        row.update(exit=EXIT_CRASHED, stage="error", reason=f"{type(error).__name__}: {error}")
    row["seconds"] = round(time.perf_counter() - started, 2)
    return row


def _check_distinct_names(paths: list[str]) -> None:
    """Each scenario writes into out/<file stem>: two with one stem would overwrite each other."""
    seen: dict[str, str] = {}
    for path in map(str, paths):
        stem = Path(path).stem
        if stem in seen:
            raise InputError(
                f"scenarios {seen[stem]} and {path} would share the output directory {stem!r}"
            )
        seen[stem] = path


def _check_some_scenario_loads(paths: list[str]) -> None:
    """A batch none of whose scenarios loads has nothing to run: bad input, one line.

    When at least one loads, the others become rows with exit 2 (one failure stops nothing).
    """
    from executor.scenario.file import load_scenario
    from fcgrasp.errors import FcgraspError

    errors = []
    for path in paths:
        try:
            load_scenario(path)
            return
        except FcgraspError as error:
            message = str(error)  # most name their file; a mesh's or URDF's names the key
            errors.append(message if message.startswith(str(path)) else f"{path}: {message}")
    more = f" (none of the {len(errors)} scenarios loads)" if len(errors) > 1 else ""
    raise InputError(f"{errors[0]}{more}")


def run_batch(paths: list[str], out: str | Path, jobs: int = 2, progress=None) -> list[dict]:
    """Run every scenario with ``jobs`` processes; rows in input order, summary.csv in ``out``.

    Progress lines go to ``progress`` (default: sys.stderr at the time of the call).
    """
    progress = sys.stderr if progress is None else progress
    _check_distinct_names(paths)
    out = make_output_dir(out, "output directory")
    _check_some_scenario_loads(paths)
    rows: dict[str, dict] = {}
    # Never more processes than scenarios: with fork, the pool starts all of them up front.
    with ProcessPoolExecutor(max_workers=max(1, min(jobs, len(paths)))) as pool:
        futures = {pool.submit(run_one, str(p), str(out)): str(p) for p in paths}
        for done, future in enumerate(as_completed(futures), start=1):
            path = futures[future]
            rows[path] = future.result()
            row = rows[path]
            verdict = "held" if row["held"] else ("error" if row["exit"] > 1 else "not held")
            progress.write(f"[{done}/{len(paths)}] {row['scenario']}: {verdict}\n")
            progress.flush()
    ordered = [rows[str(p)] for p in paths]
    with open(out / "summary.csv", "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(ordered)
    return ordered
