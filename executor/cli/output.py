"""Shared output helpers of the CLI: JSON documents and plain-text tables."""

from __future__ import annotations

import json
import sys
from collections.abc import Sequence


def print_json(document: dict) -> None:
    """Print a JSON document with the schema version first.

    NaN and infinities are not JSON: a document holding one is a bug of its
    writer (give null for "none" or "no limit") and raises ValueError here.
    """
    from executor.json_output import SCHEMA, to_jsonable  # NumPy: not for building the parser

    document = {"schema": SCHEMA, **to_jsonable(document)}
    write_stdout(json.dumps(document, indent=2, allow_nan=False) + "\n")


def write_stdout(text: str) -> None:
    """Write ``text`` to stdout in full and flush it; BrokenPipeError when the reader has gone.

    With ``PYTHONUNBUFFERED`` (``python -u``) ``sys.stdout`` writes straight to the file
    descriptor and ignores a short write: a document larger than the pipe, whose reader
    left half way (``| head -c 10``), lost its tail silently and the command exited 0 instead
    of 141. So the bytes go to the binary layer until all are taken or the write fails.
    """
    stream = sys.stdout
    binary = getattr(stream, "buffer", None)
    if binary is None:  # a text-only stream (io.StringIO)
        stream.write(text)
        stream.flush()
        return
    stream.flush()  # text written before this goes first
    data = memoryview(text.encode(stream.encoding or "utf-8", stream.errors or "strict"))
    while data:
        data = data[binary.write(data) or 0 :]  # None or 0: a non-blocking stream is full
    binary.flush()


def format_table(headers: Sequence[str], rows: Sequence[Sequence]) -> str:
    """A left-aligned plain-text table."""
    cells = [[str(h) for h in headers]] + [[_cell(value) for value in row] for row in rows]
    widths = [max(len(row[i]) for row in cells) for i in range(len(headers))]
    lines = [
        "  ".join(value.ljust(width) for value, width in zip(row, widths, strict=True))
        for row in cells
    ]
    lines.insert(1, "  ".join("-" * width for width in widths))
    return "\n".join(line.rstrip() for line in lines)


def _cell(value) -> str:
    # A NumPy value exists only once NumPy is loaded; importing it here would slow every command.
    np = sys.modules.get("numpy")
    if isinstance(value, float) or (np is not None and isinstance(value, np.floating)):
        return f"{value + 0.0:.4g}"
    if isinstance(value, list | tuple) or (np is not None and isinstance(value, np.ndarray)):
        return "[" + ", ".join(_cell(v) for v in value) + "]"
    return str(value)
