"""The values of the JSON documents the executor writes: the schema version, serialisable numbers.

Library code (a run's stage files, the simulation log) and the CLI's printed
documents share these, so that a file and ``fcgrasp ... --json`` agree.
"""

from __future__ import annotations

import numpy as np

SCHEMA = 1


SIGNIFICANT_DIGITS = 12
"""Floats in JSON keep 12 significant digits: short and deterministic, yet a residual of
3.9e-16 N or a mass of 1e-13 kg is not printed as 0 (12 decimals, absolute, did that)."""


def to_jsonable(value):
    """Recursively turn NumPy arrays and scalars into JSON-serialisable values.

    Floats are rounded to :data:`SIGNIFICANT_DIGITS` significant digits.
    """
    if isinstance(value, dict):
        return {key: to_jsonable(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [to_jsonable(item) for item in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, np.generic):
        return to_jsonable(value.item())
    if isinstance(value, float):
        return float(f"{value:.{SIGNIFICANT_DIGITS}g}") + 0.0  # no "-0.0" in the output
    return value
