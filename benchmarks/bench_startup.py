"""CPU time of whole ``fcgrasp`` processes, start-up and exit included.

``python benchmarks/bench_startup.py [--baseline DIR] [--repeat N]``.

Each command runs as its own process, ``--repeat`` times, and its CPU time (user +
system, from ``os.wait4``: imports, the work and the interpreter's exit) is the
median over the repeats. With ``--baseline DIR`` (a checkout of another commit,
e.g. ``git worktree add /tmp/base-exec 7766573``) the same commands run from that
tree too, alternating with this one, so that both see the same load; both use this
interpreter and its installed packages. The table gives the targets of issue 17.

    python benchmarks/bench_startup.py --baseline /tmp/base-exec --repeat 7
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PAPER_OBJECT = "scenarios/objects/paper_example.obj"

COMMANDS = {
    "fcgrasp --help": (["--help"], 0.15),
    "fcgrasp plan paper_example --mu 0.36": (["plan", PAPER_OBJECT, "--mu", "0.36"], 0.5),
    "fcgrasp faces paper_example": (["faces", PAPER_OBJECT], None),
}
"""Label -> (arguments, target CPU seconds or None)."""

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
    with open(os.devnull, "w") as sink:
        child = subprocess.Popen(
            [sys.executable, "-c", LAUNCHER, str(tree), *arguments],
            cwd=cwd, stdout=sink, stderr=sink,
        )  # fmt: skip
        _, status, usage = os.wait4(child.pid, 0)
    child.returncode = os.waitstatus_to_exitcode(status)
    return usage.ru_utime + usage.ru_stime, child.returncode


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
    args = parser.parse_args()

    sys.path.insert(0, str(ROOT))
    from executor.cli.output import format_table

    trees = trees_of(args.baseline)
    load = os.getloadavg()[0]
    rows = []
    for label, (arguments, target) in COMMANDS.items():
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
    print(format_table([*headers, "target s"], rows))
    print(
        f"medians of {args.repeat} processes each; load average (1 min) {load:.2f} before, "
        f"{os.getloadavg()[0]:.2f} after (other work on the machine inflates CPU time too)"
    )


if __name__ == "__main__":
    main()
