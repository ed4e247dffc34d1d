"""User-facing errors: the CLI prints their message as one sentence, without a traceback."""

import json
from pathlib import Path
from reprlib import Repr
from typing import Any


class FinderError(Exception):
    """Base class of errors caused by bad input or an impossible request, not by a bug."""


class ConfigError(FinderError, ValueError):
    """A configuration value is invalid (the message names the field)."""


def short_repr(value: object, limit: int = 60) -> str:
    """``repr(value)`` cut to ``limit`` characters, safe for any value an input file can hold (an integer
    of 10000 digits, a list of a million items, a list that holds itself): messages quote what they refuse."""
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 128:
        return f"an integer of about {int(value.bit_length() * 0.30103) + 1} digits"
    if isinstance(value, list | tuple | dict | set) and len(value) > 8:
        return f"a {type(value).__name__} of {len(value)} items"
    bounded = Repr()  # bounded work for nested or huge values
    bounded.maxlevel, bounded.maxstring, bounded.maxother = 3, 50, 50
    try:
        text = bounded.repr(value)
    except (ValueError, RecursionError):
        return f"a {type(value).__name__}"
    return text if len(text) <= limit else text[: limit - 3] + "..."


def read_bounded(path: Path, max_bytes: int, error: type[FinderError], what: str) -> bytes:
    """The bytes of a user's file, refused with ``error`` (one sentence naming the file) when it cannot be
    read or holds more than ``max_bytes``: a loader never reads without bound."""
    try:
        size = Path(path).stat().st_size
        if size > max_bytes:
            raise error(f"{what} {path} holds {size} bytes, more than the {max_bytes} a {what} may hold")
        return Path(path).read_bytes()
    except (OSError, ValueError) as exc:  # ValueError: a NUL byte in the path
        raise error(f"cannot read {what} {short_repr(str(path))}: {getattr(exc, 'strerror', None) or exc}") from exc


def strict_json_hooks(error: type[FinderError], what: str, max_int_digits: int) -> dict[str, Any]:
    """``json.loads`` hooks for a user's file: the literals NaN and Infinity, and integers longer than
    ``max_int_digits`` digits, are refused with ``error`` (what a float cannot hold, or what nobody writes)."""

    def constant(name: str) -> Any:
        raise error(f"the JSON literal {name} is not a number a {what} may hold (numbers must be finite)")

    def integer(digits: str) -> int:
        if len(digits.lstrip("-")) > max_int_digits:
            raise error(f"an integer of {len(digits)} digits is more than a {what} may hold")
        return int(digits)

    return {"parse_constant": constant, "parse_int": integer}


def parse_strict_json(raw: bytes | str, source: str, error: type[FinderError], what: str, max_bytes: int,
                      max_int_digits: int) -> Any:
    """The JSON value of a user's file text, strictly (see :func:`strict_json_hooks`); whatever is wrong with
    it (too large, not UTF-8, not JSON, nested thousands deep) is one ``error`` naming ``source``."""
    if len(raw) > max_bytes:
        raise error(f"{source}: {len(raw)} bytes, more than the {max_bytes} a {what} may hold")
    try:
        text = raw.decode("utf-8") if isinstance(raw, bytes) else raw
        return json.loads(text, **strict_json_hooks(error, what, max_int_digits))
    except UnicodeDecodeError as exc:
        raise error(f"{source}: not UTF-8 text (byte {exc.start} cannot be decoded)") from exc
    except error as exc:
        raise error(f"{source}: {exc}") from exc
    except (ValueError, RecursionError) as exc:  # not JSON, or lists nested thousands deep
        raise error(f"{source}: not JSON: {short_repr(str(exc), 120)}") from exc
