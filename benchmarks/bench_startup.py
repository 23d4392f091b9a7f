"""CPU time of whole ``fcgrasp`` processes, start-up and exit included.

``python benchmarks/bench_startup.py [--baseline DIR] [--repeat N] [--run] [--floors]``.

Each command runs as its own process, ``--repeat`` times, and its CPU time (user +
system, from ``os.wait4``: imports, the work and the interpreter's exit) is the
median over the repeats. With ``--baseline DIR`` (a checkout of another commit,
e.g. ``git worktree add /tmp/base-exec 7766573``) the same commands run from that
tree too, alternating with this one, so that both see the same load; both use this
interpreter and its installed packages. The table gives the targets of issue 17.
``--run`` adds ``fcgrasp run scenarios/paper_example.toml`` (its files go to a temporary
directory). ``--floors`` adds what no change to the project's code can go below: the CPU
time of processes that only import the plan's libraries (``python -c "import X"``, the
same repeats), and where a plan process's import time goes, by top-level package
(``-X importtime``: the modules' own times summed, medians over the repeats).

    python benchmarks/bench_startup.py --baseline /tmp/base-exec --repeat 7 --run --floors
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PAPER_OBJECT = "scenarios/objects/paper_example.obj"

COMMANDS = {
    "fcgrasp --help": (["--help"], 0.15),
    "fcgrasp plan paper_example --mu 0.36": (["plan", PAPER_OBJECT, "--mu", "0.36"], 0.5),
    "fcgrasp faces paper_example": (["faces", PAPER_OBJECT], None),
}
"""Label -> (arguments, target CPU seconds or None)."""

RUN_COMMAND = (
    "fcgrasp run scenarios/paper_example.toml",
    (["run", "scenarios/paper_example.toml"], 2.0),
)

FLOORS = {
    "python -c pass": "pass",
    "import numpy": "import numpy",
    "import shapely": "import shapely.geometry, shapely.ops",
    "import scipy.spatial (Qhull)": "import scipy.spatial",
    "import scipy.sparse.csgraph": "import scipy.sparse.csgraph",
    "all four (the plan's libraries but trimesh)": (
        "import numpy, shapely.geometry, shapely.ops, scipy.spatial, scipy.sparse.csgraph"
    ),
    "import trimesh": "import trimesh",
    "import trimesh, this tree's deferrals": (
        "from executor.cli import UNUSED_IMPORTS\n"
        "from fcgrasp.lazy import defer_imports\n"
        "defer_imports(UNUSED_IMPORTS)\n"
        "import trimesh"
    ),
}
"""Label -> code of a process that imports what a plan cannot do without."""

LAUNCHER = """
import sys
tree = sys.argv.pop(1)
# The tree given, not the installed (editable) one: its finder goes, the tree comes first.
sys.meta_path[:] = [f for f in sys.meta_path if "editable" not in type(f).__module__]
sys.path.insert(0, tree)
import executor.cli as cli
assert cli.__file__.startswith(tree), cli.__file__
sys.argv[0] = "fcgrasp"
if hasattr(cli, "console"):
    cli.console()
raise SystemExit(cli.main())
"""
"""Runs the CLI of a given checkout as its console script would (``console`` where it has one)."""


def process_cpu(tree: Path, arguments: list[str], cwd: Path) -> tuple[float, int]:
    """CPU seconds (user + system) of one ``fcgrasp ARGUMENTS`` process of ``tree``; exit code."""
    return child_cpu([sys.executable, "-c", LAUNCHER, str(tree), *arguments], cwd)


def child_cpu(command: list[str], cwd: Path) -> tuple[float, int]:
    """CPU seconds (user + system) of one process running ``command``; its exit code."""
    with open(os.devnull, "w") as sink:
        child = subprocess.Popen(command, cwd=cwd, stdout=sink, stderr=sink)
        _, status, usage = os.wait4(child.pid, 0)
    return usage.ru_utime + usage.ru_stime, os.waitstatus_to_exitcode(status)


def floors(repeat: int) -> list[list[str]]:
    """Rows of :data:`FLOORS`: median CPU seconds of each import-only process (this tree)."""
    samples: dict[str, list[float]] = {label: [] for label in FLOORS}
    for _ in range(repeat):
        for label, code in FLOORS.items():
            seconds, status = child_cpu([sys.executable, "-c", code], ROOT)
            if status != 0:
                raise SystemExit(f"{label}: exit {status}")
            samples[label].append(seconds)
    return [[label, f"{statistics.median(values):.3f}"] for label, values in samples.items()]


def import_time_by_package(arguments: list[str], repeat: int, shown: int = 14) -> list[list[str]]:
    """Rows: a plan process's import time by top-level package (this tree, ``-X importtime``:
    each module's own microseconds summed per package, the median over ``repeat`` runs)."""
    runs: list[dict[str, int]] = []
    for _ in range(repeat):
        done = subprocess.run(
            [sys.executable, "-X", "importtime", "-c", LAUNCHER, str(ROOT), *arguments],
            cwd=ROOT, capture_output=True, text=True,
        )  # fmt: skip
        totals: dict[str, int] = {}
        for line in done.stderr.splitlines():
            if not line.startswith("import time:") or "self [us]" in line:
                continue
            own, _, name = line.removeprefix("import time:").split("|")
            package = name.strip().split(".")[0]
            totals[package] = totals.get(package, 0) + int(own)
        runs.append(totals)
    packages = {name for totals in runs for name in totals}
    median = {name: statistics.median(t.get(name, 0) for t in runs) for name in packages}
    order = sorted(packages, key=lambda name: -median[name])
    rows = [[name, f"{median[name] / 1e6:.3f}"] for name in order[:shown]]
    rest = sum(median[name] for name in order[shown:])
    total = statistics.median(sum(t.values()) for t in runs)
    return [
        *rows,
        [f"{len(order) - shown} others", f"{rest / 1e6:.3f}"],
        ["all", f"{total / 1e6:.3f}"],
    ]


def medians(
    trees: dict[str, Path], arguments: list[str], repeat: int, cwd: Path = ROOT
) -> dict[str, tuple[float, int]]:
    """Median CPU seconds and the exit code per tree, the trees' runs alternating."""
    samples: dict[str, list[float]] = {name: [] for name in trees}
    codes: dict[str, int] = {}
    for _ in range(repeat):
        for name, tree in trees.items():
            seconds, codes[name] = process_cpu(tree, arguments, cwd)
            samples[name].append(seconds)
    return {name: (statistics.median(samples[name]), codes[name]) for name in trees}


def trees_of(baseline: Path | None) -> dict[str, Path]:
    trees = {"this tree": ROOT}
    if baseline is not None:
        trees = {"baseline": baseline.resolve(), **trees}
    return trees


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", type=Path, default=None, metavar="DIR",
                        help="another checkout to measure in the same run")  # fmt: skip
    parser.add_argument("--repeat", type=int, default=5, help="processes per command and tree")
    parser.add_argument("--run", action="store_true", help="also time " + RUN_COMMAND[0])
    parser.add_argument("--floors", action="store_true", help="also the import floors")
    args = parser.parse_args()

    sys.path.insert(0, str(ROOT))
    from executor.cli.output import format_table

    trees = trees_of(args.baseline)
    load = os.getloadavg()[0]
    commands = dict(COMMANDS)
    scratch = Path(tempfile.mkdtemp(prefix="bench_startup_"))
    if args.run:
        label, (arguments, target) = RUN_COMMAND
        commands[label] = ([*arguments, "--out", str(scratch / "run")], target)
    rows = []
    for label, (arguments, target) in commands.items():
        found = medians(trees, arguments, args.repeat)
        mine = found["this tree"][0]
        row = [label, *(f"{found[name][0]:.3f}" for name in trees)]
        if args.baseline is not None:
            row.append(f"{found['baseline'][0] / mine:.1f}x")
        row.append(
            "-" if target is None else f"{target:g} ({'met' if mine <= target else 'not met'})"
        )
        rows.append(row)
    headers = ["command", *(f"{name} CPU s" for name in trees)]
    headers += ["speed-up"] if args.baseline is not None else []
    shutil.rmtree(scratch)
    print(format_table([*headers, "target s"], rows))
    if args.floors:
        print("\nimport floors: processes that only import (this interpreter)")
        print(format_table(["process", "CPU s"], floors(args.repeat)))
        print(f"\nimports of {list(COMMANDS)[1]} (this tree), by top-level package")
        plan_arguments = COMMANDS["fcgrasp plan paper_example --mu 0.36"][0]
        print(
            format_table(
                ["package", "import s"], import_time_by_package(plan_arguments, args.repeat)
            )
        )
    print(
        f"medians of {args.repeat} processes each; load average (1 min) {load:.2f} before, "
        f"{os.getloadavg()[0]:.2f} after (other work on the machine inflates CPU time too)"
    )


if __name__ == "__main__":
    main()
