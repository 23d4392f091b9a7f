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

``--compare N`` (with ``--baseline``) checks instead that both trees print the same:
``plan`` as JSON and as text (``--top 3``) of every shipped object and of N seeded
random_urdfs objects, and ``faces`` of the paper example; stdout, stderr and exit code,
a traceback's frame lines (file names and line numbers) left out.

    python benchmarks/bench_startup.py --baseline /tmp/base-exec --repeat 7 --run --floors
    python benchmarks/bench_startup.py --baseline /tmp/base-exec --compare 20
"""

from __future__ import annotations

import argparse
import os
import random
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

QHULL_ALONE = """
import glob, importlib.util, os, sys, types
import numpy, scipy
folder = os.path.join(os.path.dirname(scipy.__file__), "spatial")
package = types.ModuleType("scipy.spatial")  # in place of scipy.spatial's __init__
package.__path__ = [folder]
sys.modules["scipy.spatial"] = package
spec = importlib.util.spec_from_file_location(
    "scipy.spatial._qhull", glob.glob(os.path.join(folder, "_qhull*"))[0]
)
qhull = importlib.util.module_from_spec(spec)
sys.modules[spec.name] = qhull
spec.loader.exec_module(qhull)
corners = numpy.vstack([numpy.eye(6), -numpy.eye(6)])  # the 6-D cross-polytope: 64 facets
assert len(qhull.ConvexHull(corners).equations) == 64
"""
"""SciPy's Qhull without the rest of scipy.spatial (its KD-trees, distances, rotations): the
least any exact ε from SciPy's Qhull can cost. Bypassing a package's ``__init__`` is no
way to ship, only a floor."""

DEFERRALS = (
    "from executor.cli import UNUSED_IMPORTS\n"
    "from fcgrasp.lazy import defer_imports\n"
    "defer_imports(UNUSED_IMPORTS)\n"
)
"""Code that defers the modules this tree's console script defers (``executor.cli.console``)."""

FLOORS = {
    "python -c pass": "pass",
    "import numpy": "import numpy",
    "import shapely": "import shapely.geometry, shapely.ops",
    "import scipy.spatial (Qhull)": "import scipy.spatial",
    "Qhull's extension alone (a measurement only)": QHULL_ALONE,
    "import scipy.sparse.csgraph": "import scipy.sparse.csgraph",
    "all four (the plan's libraries but trimesh)": (
        "import numpy, shapely.geometry, shapely.ops, scipy.spatial, scipy.sparse.csgraph"
    ),
    "import trimesh": "import trimesh",
    "import trimesh, this tree's deferrals": DEFERRALS + "import trimesh",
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


SHIPPED = {
    "box.obj": "0.5",
    "cube.stl": "0.5",
    "l_extrusion.obj": "0.5",
    "paper_example.obj": "0.36",
    "tetrahedron.stl": "0.5",
    "triangular_prism.ply": "0.5",
    "wedge.off": "0.5",
}
"""The shipped objects (scenarios/objects) and the μ each is planned with."""


def compared_commands(count: int, seed: int = 17) -> list[list[str]]:
    """The commands of ``--compare``: the shipped objects and ``count`` random_urdfs ones."""
    import pybullet_data

    objects = [(f"scenarios/objects/{name}", mu) for name, mu in SHIPPED.items()]
    urdfs = sorted(Path(pybullet_data.getDataPath()).glob("random_urdfs/*/*.urdf"))
    random.Random(seed).shuffle(urdfs)
    objects += [(str(path), "0.5") for path in urdfs[:count]]
    commands = [["faces", PAPER_OBJECT]]
    for path, mu in objects:
        commands += [["plan", path, "--mu", mu, "--json"], ["plan", path, "--mu", mu, "--top", "3"]]
    return commands


def printed(tree: Path, arguments: list[str]) -> tuple[int, str, str]:
    """Exit code, stdout and stderr of ``fcgrasp ARGUMENTS`` of ``tree``, a traceback's frame
    lines (the tree's file names and line numbers) left out of stderr."""
    done = subprocess.run(
        [sys.executable, "-c", LAUNCHER, str(tree), *arguments],
        cwd=ROOT, capture_output=True, text=True,
    )  # fmt: skip
    errors = [line for line in done.stderr.splitlines() if not line.startswith("  ")]
    return done.returncode, done.stdout, "\n".join(errors)


def compare(baseline: Path, count: int) -> None:
    """Print every command whose output differs between the trees, then the count."""
    commands = compared_commands(count)
    same = 0
    for arguments in commands:
        before, after = printed(baseline, arguments), printed(ROOT, arguments)
        if before == after:
            same += 1
        else:
            print("differs:", " ".join(arguments), f"(exit {before[0]} -> {after[0]})")
    print(
        f"{len(commands)} commands ({count + len(SHIPPED)} objects): stdout, stderr and exit "
        f"code the same in {same}, different in {len(commands) - same}"
    )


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
    parser.add_argument("--compare", type=int, default=None, metavar="N",
                        help="compare the trees' outputs (N random_urdfs objects)")  # fmt: skip
    args = parser.parse_args()
    if args.compare is not None:
        if args.baseline is None:
            parser.error("--compare needs --baseline")
        compare(args.baseline.resolve(), args.compare)
        return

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
