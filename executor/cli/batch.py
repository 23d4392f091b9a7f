"""``fcgrasp batch [SCENARIO...] [--objects PATH_OR_GLOB...] --out DIR [options]``: many runs.

Each scenario file, and each object file (a URDF or a mesh, run with the scenario
--template, by default a scenario of the object alone; its mass from the URDF's <inertial>,
else wood), runs plan -> reach -> forces -> PyBullet into DIR/<name>/ on persistent
worker processes (--jobs) or Ray tasks (--backend ray). A progress bar counts the
outcomes; one line per finished run; warnings carry the run's name. Outcome words and
their exit codes, the same in the progress lines, summary.csv and summary.json: held 0;
dropped, unreachable, no grasp, infeasible 1; refused (bad input) 2; crashed (an internal
error) 3; timeout (--timeout) 124. Run again with the same --out to skip what finished
(--force reruns everything). Ctrl-C: no new run starts, the running ones are ended, the
summary of what finished is written, exit 130. Writes DIR/summary.csv, summary.json,
summary.png. Exit 0 when every run held, 1 otherwise (one failure doesn't stop the
batch), 2 with one line and nothing written when no input loads.
"""

from __future__ import annotations

import argparse
from pathlib import Path

TABLE_ROWS = 50
"""Most rows printed as a table at the end; a larger batch prints its counts (the rows are
in summary.csv)."""


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "batch", help="run many scenarios or objects (local pool or Ray), resumable",
        description=__doc__,
    )  # fmt: skip
    parser.add_argument("scenarios", nargs="*", type=Path, help="scenario files (TOML)")
    parser.add_argument(
        "--objects", nargs="+", default=[], metavar="PATH_OR_GLOB",
        help="object files, URDF or mesh (quote globs: '<dir>/*/*.urdf')",
    )  # fmt: skip
    parser.add_argument("--out", type=Path, required=True, metavar="DIR", help="output directory")
    parser.add_argument(
        "--template", type=Path, metavar="SCENARIO.toml",
        help="scenario each object runs, its object set to the file (default: defaults only)",
    )  # fmt: skip
    parser.add_argument("--mu", type=float, help="friction coefficient of every object")
    parser.add_argument(
        "--jobs", type=int, default=None,
        help="workers (default: local min(4, CPU count); Ray: its CPUs)",
    )  # fmt: skip
    parser.add_argument(
        "--timeout", type=float, metavar="S", help="seconds a run may take (default: no limit)"
    )
    parser.add_argument("--backend", choices=("local", "ray"), default="local")
    parser.add_argument(
        "--ray-address", metavar="ADDR", help="a Ray cluster to join (default: start one here)"
    )
    parser.add_argument("--force", action="store_true", help="rerun runs that have a result")
    parser.set_defaults(run=run)


def _check(args: argparse.Namespace) -> None:
    """One-line errors for values argparse lets through."""
    import math

    from fcgrasp.errors import InputError

    if not args.scenarios and not args.objects:
        raise InputError("batch: give scenario files or --objects PATH_OR_GLOB...")
    if args.jobs is not None and args.jobs < 1:
        raise InputError(f"--jobs must be at least 1, got {args.jobs}")
    if args.timeout is not None and not (math.isfinite(args.timeout) and args.timeout > 0):
        raise InputError(f"--timeout must be a positive number of seconds, got {args.timeout}")
    if args.mu is not None and not (math.isfinite(args.mu) and args.mu > 0):
        raise InputError(f"--mu must be a positive number, got {args.mu}")
    if args.ray_address and args.backend != "ray":
        raise InputError("--ray-address needs --backend ray")
    if (args.template or args.mu is not None) and not args.objects:
        raise InputError("--template and --mu apply to --objects; scenario files have their own")


def run(args: argparse.Namespace) -> int:
    import os
    import sys

    from executor.cli import EXIT_INTERRUPTED
    from executor.cli.output import format_table
    from executor.scenario.batch import COLUMNS, bar_counts, run_batch, short_reason

    _check(args)
    jobs = args.jobs
    if jobs is None and args.backend == "local":
        jobs = min(4, os.cpu_count() or 1)
    result = run_batch(
        [str(p) for p in args.scenarios], args.out, jobs, objects=args.objects,
        template=args.template, mu=args.mu, timeout=args.timeout, backend=args.backend,
        ray_address=args.ray_address, force=args.force,
    )  # fmt: skip
    rows = result.rows
    if len(rows) <= TABLE_ROWS:
        columns = [c for c in COLUMNS if c != "input"]
        table = [{**row, "reason": short_reason(row["reason"])} for row in rows]
        print(format_table(columns, [[row[c] for c in columns] for row in table]))
    skipped = f" ({result.skipped} from an earlier batch)" if result.skipped else ""
    print(f"{len(rows)} of {result.total} finished{skipped}: {bar_counts(rows)}")
    print(f"summary: {args.out / 'summary.csv'}, summary.json, summary.png")
    if result.interrupted:
        sys.stderr.write(
            f"fcgrasp: interrupted: {len(rows)} of {result.total} finished; run the same "
            "command again to go on\n"
        )
        return EXIT_INTERRUPTED
    return 0 if rows and all(row["outcome"] == "held" for row in rows) else 1
