"""What C and C++ libraries print past Python's streams (file descriptors 1 and 2).

PyBullet prints its build line and warnings, urdfdom its parse errors, on the
process's own file descriptors, where ``sys.stdout`` and ``sys.stderr`` never
see them: :func:`redirected_output` sends them to a file for a while,
:func:`captured_stderr` keeps what goes to fd 2 so it can be put in words of
our own. :func:`silenced` discards both layers of printing, Python's and C's.
"""

from __future__ import annotations

import contextlib
import io
import os
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path


def _flush_python_streams() -> None:
    """Flush Python's buffers first, so their text is not redirected with the C prints."""
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):  # None or closed when the caller closed them
            stream.flush()


@contextlib.contextmanager
def redirected_output(path: Path) -> Iterator[None]:
    """Send the process's fd 1 and 2 (C-level prints included) to ``path`` for a while."""
    _flush_python_streams()
    with open(path, "ab") as sink:
        saved = [os.dup(1), os.dup(2)]
        try:
            os.dup2(sink.fileno(), 1)
            os.dup2(sink.fileno(), 2)
            yield
        finally:
            for fd, copy in zip((1, 2), saved, strict=True):
                os.dup2(copy, fd)
                os.close(copy)


@contextlib.contextmanager
def silenced() -> Iterator[None]:
    """Discard all output inside the block: fd 1 and 2 and Python's ``sys.stdout``/``stderr``.

    Redirecting the file descriptors alone misses a C extension that prints through
    ``PySys_WriteStdout`` (OSQP does: "Polishing not needed ..."), which writes to
    ``sys.stdout`` and reaches fd 1 when Python flushes it, after the block.
    """
    sink = io.StringIO()
    with (
        redirected_output(Path(os.devnull)),
        contextlib.redirect_stdout(sink),
        contextlib.redirect_stderr(sink),
    ):
        yield


@contextlib.contextmanager
def captured_stderr() -> Iterator[list[str]]:
    """Collect the lines written to fd 2 inside the block; the list is filled when it ends.

    When the block raises, the lines are written to stderr after all, so that
    an unexpected error keeps the library's own words. With fd 2 closed by the
    caller there is nothing to capture and the block runs as it is.
    """
    printed: list[str] = []
    _flush_python_streams()
    try:
        saved = os.dup(2)
    except OSError:
        yield printed
        return
    try:
        with tempfile.TemporaryFile() as sink:
            os.dup2(sink.fileno(), 2)
            failed = True
            try:
                yield printed
                failed = False
            finally:
                os.dup2(saved, 2)
                sink.seek(0)
                printed.extend(sink.read().decode(errors="replace").splitlines())
                if failed:
                    write_stderr(printed)
    finally:
        os.close(saved)


def write_stderr(lines: list[str]) -> None:
    """Write lines to Python's stderr, if there is one."""
    if lines and sys.stderr is not None:
        sys.stderr.write("\n".join(lines) + "\n")
