"""Typed reads of a JSON document's values, each error naming the file and the key."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from fcgrasp.errors import InputError


def read_json(path: Path) -> dict:
    """A JSON object from a file, or :class:`InputError` saying what is wrong."""
    try:
        document = json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise InputError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(f"{path}: cannot read ({error})") from None
    except RecursionError:
        raise InputError(f"{path}: not valid JSON (arrays or objects nested too deeply)") from None
    except ValueError as error:  # a number of over 4,300 digits (int's own limit)
        if not isinstance(error, json.JSONDecodeError):
            raise InputError(f"{path}: not valid JSON (a number of over 4,300 digits)") from None
        # Python's msg reads on into ": line L column C" ("Unterminated string starting at")
        where = f"line {error.lineno} column {error.colno}"
        raise InputError(f"{path}: not valid JSON ({error.msg}: {where})") from None
    if not isinstance(document, dict):
        raise InputError(f"{path}: expected a JSON object")
    return document


@dataclass(frozen=True)
class JsonFields:
    """Typed reads of a JSON document's values; each error names the file and the key.

    JSON has numbers, so a string ("0.5"), a boolean or a float where an
    integer belongs (finger 1.7) is malformed rather than converted.
    """

    source: Path

    def error(self, key: str, expected: str, value) -> InputError:
        return InputError(
            f"{self.source}: malformed value: {key} must be {expected}, got {shown(value)}"
        )

    def field(self, mapping, key: str, name: str | None = None):
        """``mapping[key]``, or :class:`InputError` naming the missing key."""
        if not isinstance(mapping, dict):
            raise self.error(name or "the document", "a JSON object", mapping)
        if key not in mapping:
            raise InputError(f"{self.source}: missing key {key!r}")
        return mapping[key]

    def number(self, value, key: str) -> float:
        """A JSON number as a float (not a boolean, not a string)."""
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.error(key, "a number", value)
        return float(value)

    def integer(self, value, key: str) -> int:
        """A JSON integer (not a boolean, not 1.5, not "1")."""
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(key, "an integer", value)
        return value

    def vector(self, value, length: int, key: str) -> list[float]:
        """A JSON list of ``length`` numbers as floats; an error names the component
        ("normal must be a number, got true" did not say which)."""
        if not isinstance(value, list) or len(value) != length:
            raise self.error(key, f"a list of {length} numbers", value)
        for i, item in enumerate(value):
            if isinstance(item, bool) or not isinstance(item, int | float):
                leaf = key.strip("'").rsplit(".", 1)[-1]  # contacts[0].normal -> normal
                raise InputError(f"{self.error(key, 'a number', item)} at {leaf}[{i}]")
        return [float(item) for item in value]

    def objects(self, value, key: str) -> list[dict]:
        """A JSON list of objects."""
        if not isinstance(value, list) or not all(isinstance(item, dict) for item in value):
            raise self.error(key, "a list of objects", value)
        return value

    def schema(self, document: dict, required: bool = True) -> None:
        """Raise :class:`InputError` unless "schema" is 1 (or absent when not required)."""
        if "schema" not in document:
            if required:
                raise InputError(f"{self.source}: missing key 'schema' (expected 1)")
            return
        schema = document.get("schema")
        if type(schema) is not int or schema != 1:  # not true, not 1.0
            raise InputError(f"{self.source}: unsupported schema {shown(schema)}, expected 1")


def shown(value) -> str:
    """A JSON value for an error message, cut to 40 characters."""
    try:
        text = json.dumps(value)
    except (TypeError, ValueError):
        text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."
