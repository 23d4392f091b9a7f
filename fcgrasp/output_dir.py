"""An output directory (``plan --figures``, ``run``/``batch --out``): made ready, or bad input."""

from __future__ import annotations

import os
from pathlib import Path

from fcgrasp.errors import InputError


def make_output_dir(path: str | Path, label: str) -> Path:
    """Create ``path`` and its parents if needed; :class:`InputError` if it cannot hold files.

    ``label`` names the directory in the message (``"--figures"``, ``"output directory"``).
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise InputError(f"{label} {path}: exists and is not a directory")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise InputError(f"{label} {path}: cannot create it ({error.strerror})") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise InputError(f"{label} {path}: not writable")
    return path
