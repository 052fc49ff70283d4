"""The errors of the file readers and writers: a :class:`WorldFileError` whose message starts with the path."""

from __future__ import annotations

import reprlib

from ..core.errors import WorldFileError

_short = reprlib.Repr()
_short.maxstring = 60
_short.maxother = 60
_short.maxlist = 6
_short.maxlevel = 3


def _fail(path, message: str) -> WorldFileError:
    where = f"{path}: " if path is not None else ""
    return WorldFileError(f"{where}{message}", witness=str(path) if path is not None else None)


def _bad(path, key: str, expected: str, value, *, described: bool = False) -> WorldFileError:
    """``key 'K' must be EXPECTED, got VALUE`` (``described``: VALUE is already a description)."""
    shown = value if described else _short.repr(value)
    return _fail(path, f"key {key!r} must be {expected}, got {shown}")
