"""The output directory of ``fcgrasp run`` and ``batch``: made ready, or bad input saying why."""

from __future__ import annotations

import os
from pathlib import Path

from fcgrasp.errors import InputError


def make_output_dir(path: str | Path) -> Path:
    """Create ``path`` and its parents if needed; :class:`InputError` if it cannot hold files."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise InputError(f"output directory {path}: exists and is not a directory")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise InputError(f"output directory {path}: cannot create it ({error.strerror})") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise InputError(f"output directory {path}: not writable")
    return path
