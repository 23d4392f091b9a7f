"""``fcgrasp batch SCENARIO... --out DIR [--jobs N]``: run many scenarios in parallel.

Each scenario runs in its own process into DIR/<scenario name>/; a progress
line per finished run, then a summary table (also DIR/summary.csv) whose
`exit` column is each run's exit code: 0 held, 1 a negative answer, 2 bad
input, 3 the run crashed (stage "error", the exception in `reason`) or its force
solvers failed (stage "forces"). The table cuts a reason to 200 characters;
summary.csv keeps it whole. Exit 0
when every object was held, 1 otherwise (one failure doesn't stop the batch),
2 with one line and nothing run when no scenario file loads.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "batch", help="run many scenarios in parallel, summary CSV", description=__doc__
    )
    parser.add_argument("scenarios", nargs="+", type=Path, help="scenario files (TOML)")
    parser.add_argument("--out", type=Path, required=True, metavar="DIR", help="output directory")
    parser.add_argument(
        "--jobs", type=int, default=min(4, os.cpu_count() or 1), help="processes (CPU count)"
    )
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from executor.cli.output import format_table
    from executor.scenario.batch import COLUMNS, run_batch, short_reason
    from fcgrasp.errors import InputError

    if args.jobs < 1:
        raise InputError(f"--jobs must be at least 1, got {args.jobs}")
    rows = run_batch([str(p) for p in args.scenarios], args.out, args.jobs)
    table = [{**row, "reason": short_reason(row["reason"])} for row in rows]
    print(format_table(COLUMNS, [[row[c] for c in COLUMNS] for row in table]))
    print(f"summary: {args.out / 'summary.csv'}")
    return 0 if all(row["held"] for row in rows) else 1
