"""The ``fcgrasp`` command line.

Each subcommand lives in its own module of this package with two functions:
``add_parser(subparsers)`` declares its arguments (cheap: no heavy imports at
module level, so ``fcgrasp plan`` never loads PyBullet or Pinocchio) and
``run(args) -> int`` does the work and returns the exit code.

Exit codes (DESIGN.md): 0 success, 1 a valid negative answer with its reason,
2 bad input or usage with a one-line message and no traceback, 3 an internal
failure (an unexpected exception, with its traceback; or a command's own, such
as the force solvers failing). When the reader of the output goes away
(``fcgrasp plan ... | head -1``) the command stops quietly with 141, the
status of a Unix tool that SIGPIPE ends.
"""

from __future__ import annotations

import argparse
import gc
import importlib
import os
import re
import sys
import traceback
import warnings

from fcgrasp.errors import FcgraspError, FcgraspWarning
from fcgrasp.lazy import defer_imports

COMMANDS = ("faces", "check", "plan", "forces", "reach", "run", "batch")

EXIT_OK, EXIT_NEGATIVE, EXIT_BAD_INPUT = 0, 1, 2
EXIT_INTERNAL = 3
"""A bug or a failure that is no answer about the grasp (traceback printed), never 1."""
EXIT_CLOSED_PIPE = 141
EXIT_INTERRUPTED = 130
"""128 + SIGINT, as a shell reports a command stopped by Ctrl-C."""

UNUSED_IMPORTS = (
    "numpy.f2py",
    "numpy.testing",
    "numpy.polynomial",
    "scipy.ndimage",
    "scipy.optimize",
    "scipy.spatial.transform",
    "trimesh.nsphere",
    "trimesh.path.polygons",
    "trimesh.path.simplify",
    "trimesh.voxel",
)
"""Modules that libraries import at module level and a plan never runs: deferred by the
console script (:func:`fcgrasp.lazy.defer_imports`), each runs only if it is used.

SciPy's array-API layer copies NumPy's whole namespace, which imports ``numpy.f2py``,
``numpy.testing`` and ``numpy.polynomial``; ``scipy.spatial`` imports its rotations
(``transform``); trimesh imports ``scipy.optimize`` (bounds) and its own bounding-sphere,
path-polygon, path-simplifying and voxel modules, which import ``scipy.optimize`` and
``scipy.ndimage``. Together 0.2-0.3 s of CPU of every command's start
(``benchmarks/bench_startup.py``, docs/performance.md). ``fcgrasp run`` does use
``scipy.optimize`` (the force capacity's linear programs, the approach's least squares):
there it runs when the executor imports it, as before.
"""


NEGATIVE_NUMBER = re.compile(
    r"^-(?:\d+\.?\d*|\.\d+)(?:e[-+]?\d+)?$|^-(?:inf|infinity|nan)$", re.IGNORECASE
)
"""What argparse must read as a negative number, not an option: -5, -.5, -1e4, -9.81e0, -inf."""


class _OneLineParser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line on stderr and exit 2.

    Negative numbers in scientific notation and -inf are values (``--wrench 0 0 -1e4 0 0 0``,
    ``--f-max -inf``): argparse's own pattern takes only -5 and -.5 and read the others as
    unknown options ("expected 6 arguments"). It keeps that pattern in the private attribute
    ``_negative_number_matcher`` (Python 3.10 to 3.13), so this widens it; a test checks it.
    """

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = NEGATIVE_NUMBER

    def error(self, message: str) -> None:  # type: ignore[override]
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(EXIT_BAD_INPUT)


def build_parser() -> argparse.ArgumentParser:
    """The parser with every subcommand registered."""
    parser = _OneLineParser(
        prog="fcgrasp",
        description="Plan, reach and execute three-finger force-closure grasps.",
    )
    subparsers = parser.add_subparsers(dest="command", required=True, parser_class=_OneLineParser)
    for name in COMMANDS:
        importlib.import_module(f"executor.cli.{name}").add_parser(subparsers)
    return parser


def _show_warning(message, category, *_details) -> None:
    """Print the project's warnings as they happen, one line each (a long plan warns first)."""
    if issubclass(category, FcgraspWarning):
        sys.stderr.write(f"fcgrasp: warning: {message}\n")
        sys.stderr.flush()


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script; returns the process exit code."""
    args = build_parser().parse_args(argv)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("always")
            warnings.showwarning = _show_warning
            code = args.run(args)
            # Text still in the buffer fails here, not at exit (status 120, "Exception ignored").
            sys.stdout.flush()
        return code
    except FcgraspError as error:
        sys.stderr.write(f"fcgrasp: error: {error}\n")
        return EXIT_BAD_INPUT
    except BrokenPipeError:
        # Python would flush stdout again at exit and fail once more: point it at /dev/null.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_CLOSED_PIPE
    except KeyboardInterrupt:  # Ctrl-C: the shell's convention, 128 + SIGINT, and no traceback
        sys.stderr.write("fcgrasp: interrupted\n")
        return EXIT_INTERRUPTED
    except Exception:  # a bug: Python's own exit status 1 would read as a negative answer
        traceback.print_exc()
        return EXIT_INTERNAL


def console() -> None:
    """The ``fcgrasp`` console script: :func:`main`, then exit with its code.

    The process ends next, and at exit Python's last cycle collections walk every object
    the imports made (NumPy, SciPy, trimesh, Pinocchio: 0.2 s of CPU after a plan,
    measured in benchmarks/bench_startup.py). Frozen (``gc.freeze``) those objects are
    skipped; the exit handlers, the flushing of the streams and the modules' teardown
    still run as usual. Not in :func:`main`, which tests and scripts call many times in
    one process.
    """
    defer_imports(UNUSED_IMPORTS)
    code = main()
    gc.freeze()
    raise SystemExit(code)


if __name__ == "__main__":
    console()
