"""Strict, bounded JSON for the file formats: duplicate keys, ``NaN``/``Infinity``, integers of more than
:data:`MAX_JSON_INT_DIGITS` digits and nesting too deep for the parser are refused with a
:class:`WorldFileError` naming the file, never guessed (docs/file-format.md, "Reading is strict")."""

from __future__ import annotations

import json

from ._errors import _fail

#: Longest JSON integer accepted (digits); indices fit int64, exact rewards are strings.
MAX_JSON_INT_DIGITS = 40


def _unique_keys(pairs):
    doc = {}
    for key, value in pairs:
        if key in doc:
            raise _DuplicateKey(key)
        doc[key] = value
    return doc


class _DuplicateKey(ValueError):
    pass


def _bounded_int(text: str) -> int:
    if len(text.lstrip("-")) > MAX_JSON_INT_DIGITS:
        raise _BadNumber(f"an integer of {len(text.lstrip('-'))} digits (the limit is {MAX_JSON_INT_DIGITS}; "
                         'write exact rewards as strings such as "-1/100")')
    return int(text)


def _no_constant(text: str):
    raise _BadNumber(f"{text} (JSON has no such number)")


class _BadNumber(ValueError):
    pass


def strict_json(text, path=None, what: str = "JSON world file"):
    """Parse JSON refusing duplicate keys, ``NaN``/``Infinity``, huge integers and deep nesting.

    The named error is :class:`WorldFileError` with ``path`` in the message.
    """
    try:
        if isinstance(text, bytes):
            text = text.decode("utf-8")
        return json.loads(text, object_pairs_hook=_unique_keys, parse_int=_bounded_int,
                          parse_constant=_no_constant)
    except _DuplicateKey as exc:
        raise _fail(path, f"the key {exc.args[0]!r} appears twice in one object (refused: JSON keeps the "
                          "last silently)") from None
    except _BadNumber as exc:
        raise _fail(path, f"is not a {what}: {exc}") from None
    except RecursionError:
        raise _fail(path, f"is not a {what}: nested too deeply") from None
    except UnicodeDecodeError as exc:
        raise _fail(path, f"is not a {what}: not UTF-8 text ({exc})") from None
    except ValueError as exc:  # JSONDecodeError, int conversion limits
        raise _fail(path, f"is not a {what}: {exc}") from None
