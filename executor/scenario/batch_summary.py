"""A batch's files in its output folder: the rows kept as they come, and the summaries.

``rows.jsonl`` gets one line per finished job the moment it ends (a run stopped by Ctrl-C,
or killed, loses no finished row); a batch run again with the same output folder skips
the jobs it holds (:func:`finished_rows`). ``batch.json`` records the settings the rows
were made with, so that a rerun with another template or ``--mu`` is refused rather than
mixed in. summary.csv (:data:`executor.scenario.batch_rows.COLUMNS`), summary.json (the
rows with their warnings, the counts, the settings) and summary.png (outcome counts,
histograms of ε and of plan time) are written at the end, after an interrupt too.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

from executor.scenario.batch_rows import COLUMNS, OUTCOMES
from fcgrasp.errors import InputError

SCHEMA = 1
ROWS_FILE = "rows.jsonl"
SETTINGS_FILE = "batch.json"


def check_settings(out: Path, settings: dict, force: bool) -> None:
    """Record ``settings`` in ``out``; refuse (one line) a folder holding another batch's
    rows, unless ``force`` (which starts it afresh)."""
    path = out / SETTINGS_FILE
    if not force and path.exists() and (out / ROWS_FILE).exists():
        try:
            recorded = json.loads(path.read_text()).get("settings")
        except (OSError, ValueError, AttributeError):
            recorded = None
        if recorded != settings:
            raise InputError(
                f"output directory {out}: holds a batch run with other settings (template or "
                "--mu); give another --out, or --force to run every object again"
            )
    if force:
        (out / ROWS_FILE).unlink(missing_ok=True)
    path.write_text(json.dumps({"schema": SCHEMA, "settings": settings}, indent=2) + "\n")


def finished_rows(out: Path) -> dict[str, dict]:
    """The rows ``rows.jsonl`` holds, by name (a later line wins; a line cut short by a
    killed batch is ignored)."""
    rows: dict[str, dict] = {}
    try:
        lines = (out / ROWS_FILE).read_text().splitlines()
    except FileNotFoundError:
        return rows
    for line in lines:
        try:
            row = json.loads(line)
        except ValueError:
            continue
        if isinstance(row, dict) and "name" in row:
            rows[row["name"]] = row
    return rows


class RowLog:
    """``rows.jsonl``, open for appending: each row is written and flushed as it ends."""

    def __init__(self, out: Path) -> None:
        self._file = open(out / ROWS_FILE, "a")  # noqa: SIM115 - closed by close()

    def add(self, row: dict) -> None:
        self._file.write(json.dumps(row) + "\n")
        self._file.flush()

    def close(self) -> None:
        self._file.close()


def counts(rows: list[dict]) -> dict[str, int]:
    """How many rows have each outcome word, in :data:`OUTCOMES` order."""
    return {word: sum(row["outcome"] == word for row in rows) for word in OUTCOMES}


def write_summaries(out: Path, rows: list[dict], meta: dict) -> None:
    """summary.csv, summary.json and summary.png of ``rows`` (in input order)."""
    with open(out / "summary.csv", "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=COLUMNS, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    document = {"schema": SCHEMA, **meta, "counts": counts(rows), "rows": rows}
    (out / "summary.json").write_text(json.dumps(document, indent=2) + "\n")
    write_figure(out / "summary.png", rows)


def write_figure(path: Path, rows: list[dict]) -> None:
    """Three panels: outcome counts, the histogram of ε, the histogram of plan time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tally = counts(rows)
    epsilons = [row["epsilon"] for row in rows if row["epsilon"] != ""]
    plan_times = [row["plan_seconds"] for row in rows if row["plan_seconds"] != ""]
    figure, (left, middle, right) = plt.subplots(1, 3, figsize=(13, 3.8))
    left.bar(list(tally), list(tally.values()), color="tab:blue")
    left.set_title(f"outcomes ({len(rows)} objects)")
    left.tick_params(axis="x", labelrotation=45)
    for axes, values, label in (
        (middle, epsilons, "ε of the executed (else best planned) grasp"),
        (right, plan_times, "plan time (s)"),
    ):
        axes.hist(values, bins=20, color="tab:gray")
        axes.set_xlabel(label)
        axes.set_ylabel("objects")
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)
