"""A batch: many scenarios or objects, on local worker processes or Ray; resumable.

:func:`run_batch` makes the jobs (:mod:`executor.scenario.batch_jobs`), refuses a batch
none of whose inputs loads before anything is written, skips the jobs that the output
folder already has a row for (unless ``force``), runs the others on a backend
(:mod:`executor.scenario.batch_local`, :mod:`executor.scenario.batch_ray`), prints a
progress bar with the outcome counts and one line per finished job (each worker's
warnings with the job's name), and writes the summaries
(:mod:`executor.scenario.batch_summary`), after an interrupt too. One failure stops
nothing: every job ends in a row with an outcome word (:mod:`executor.scenario.batch_rows`).
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from pathlib import Path

from executor.scenario.batch_jobs import Job, check_some_job_loads, make_jobs
from executor.scenario.batch_rows import COLUMNS, OUTCOMES
from fcgrasp.output_dir import make_output_dir

__all__ = ["COLUMNS", "OUTCOMES", "BatchResult", "run_batch", "short_reason"]

BACKENDS = ("local", "ray")
REASON_WIDTH = 200
"""Characters of a reason in the printed summary table; summary.csv keeps it whole."""
LINE_REASON = 120
"""Characters of a reason in a progress line (refused, crashed, timeout)."""


def short_reason(reason: str, width: int = REASON_WIDTH) -> str:
    """``reason`` cut after ``width - 1`` characters for the table, then a note that the CSV
    has the rest (12 unreachable attempts made a 1,500-character row and separator)."""
    if len(reason) <= width:
        return reason
    return reason[: width - 1].rstrip() + "… (whole reason in summary.csv)"


@dataclass
class BatchResult:
    """The rows of the jobs that have one, in input order (``skipped`` of them from an
    earlier batch into the same folder); ``interrupted`` when Ctrl-C stopped the batch."""

    rows: list[dict]
    total: int
    skipped: int
    interrupted: bool
    out: Path


def bar_counts(rows) -> str:
    """The progress bar's counts: held / not held / no grasp / refused / crashed / timeout."""
    tally = {word: 0 for word in OUTCOMES}
    for row in rows:
        tally[row["outcome"]] += 1
    not_held = tally["dropped"] + tally["unreachable"] + tally["infeasible"]
    return (
        f"held {tally['held']}, not held {not_held}, no grasp {tally['no grasp']}, "
        f"refused {tally['refused']}, crashed {tally['crashed']}, timeout {tally['timeout']}"
    )


def _progress_line(done: int, total: int, row: dict) -> str:
    line = f"[{done}/{total}] {row['name']}: {row['outcome']}"
    if row["outcome"] in ("refused", "crashed", "timeout"):
        line += f" ({short_reason(row['reason'], LINE_REASON)})"
    return line


def run_batch(
    scenarios: list[str],
    out: str | Path,
    jobs: int | None = 2,
    progress=None,
    *,
    objects: list[str] | None = None,
    template: Path | None = None,
    mu: float | None = None,
    timeout: float | None = None,
    backend: str = "local",
    ray_address: str | None = None,
    force: bool = False,
) -> BatchResult:
    """Run every scenario file and object file; the rows, summaries in ``out``.

    Progress goes to ``progress`` (default: sys.stderr at the time of the call). ``jobs``
    is the number of workers (None with Ray: all its CPUs).
    """
    from tqdm import tqdm

    from executor.scenario.batch_summary import (
        RowLog,
        check_settings,
        finished_rows,
        write_summaries,
    )

    progress = sys.stderr if progress is None else progress
    out = Path(out)
    todo = make_jobs(list(map(str, scenarios)), list(objects or []), out, template, mu)
    check_some_job_loads(todo)  # before the folder is made: a batch of nothing leaves none
    if backend == "ray":
        from executor.scenario.batch_ray import _ray

        _ray()  # Ray missing is one line, before anything is written
    out = make_output_dir(out, "output directory")
    text = next((job.template for job in todo if job.kind == "object"), "")
    settings = {"template": text or None, "mu": mu}  # what the rows depend on, beyond inputs
    check_settings(out, settings, force)
    earlier = {} if force else finished_rows(out)
    rows = {
        job.name: earlier[job.name]
        for job in todo
        if job.name in earlier and earlier[job.name].get("input") == job.source
    }
    to_run = [job for job in todo if job.name not in rows]
    started = time.perf_counter()
    log = RowLog(out)
    bar = tqdm(total=len(todo), initial=len(rows), file=progress, unit="object", disable=None)
    bar.set_postfix_str(bar_counts(rows.values()))

    def on_row(row: dict) -> None:
        log.add(row)
        rows[row["name"]] = row
        for warning in row.get("warnings", []):
            bar.write(f"fcgrasp: warning: {row['name']}: {warning}", file=progress)
        bar.write(_progress_line(len(rows), len(todo), row), file=progress)
        bar.update(1)
        bar.set_postfix_str(bar_counts(rows.values()))

    try:
        interrupted = _run_backend(backend, to_run, jobs, timeout, on_row, ray_address)
    finally:
        bar.close()
        log.close()
    ordered = [rows[job.name] for job in todo if job.name in rows]
    meta = {
        "settings": {**settings, "timeout": timeout},
        "backend": backend,
        "jobs": jobs,
        "objects": len(todo),
        "finished": len(ordered),
        "skipped": len(todo) - len(to_run),
        "interrupted": interrupted,
        "wall_seconds": round(time.perf_counter() - started, 3),
    }
    write_summaries(out, ordered, meta)
    return BatchResult(ordered, len(todo), len(todo) - len(to_run), interrupted, out)


def _run_backend(backend: str, jobs: list[Job], workers, timeout, on_row, ray_address) -> bool:
    """Run ``jobs`` on the backend named; True when interrupted."""
    if not jobs:
        return False
    if backend == "ray":
        from executor.scenario.batch_ray import run_ray

        return run_ray(jobs, workers, timeout, on_row, ray_address)
    from executor.scenario.batch_local import run_local

    return run_local(jobs, workers or 1, timeout, on_row)
