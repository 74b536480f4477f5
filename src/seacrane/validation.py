"""Small validators that turn bad numbers into `SeacraneInputError` naming the field."""

from __future__ import annotations

import difflib
import math
import re
import unicodedata
from collections.abc import Iterable

from seacrane.errors import SeacraneInputError


def shown(value: object, limit: int = 60) -> str:
    """``repr(value)`` cut to ``limit`` characters (a message stays one short line)."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 1] + "…"


MAX_TITLE_LENGTH = 200
"""Longest title (or ``paper`` note) of a scenario or campaign [characters]."""

_ID_RE = re.compile(r"[A-Za-z0-9][A-Za-z0-9_\-]*")


def identifier(name: str, value: object, max_length: int) -> str:
    """Return ``value`` if it is 1 to ``max_length`` ASCII letters, digits, ``-`` or ``_``
    starting with a letter or digit (it names files), else raise `SeacraneInputError`.

    The whole string must match: a trailing newline (which ``re.match`` with ``$`` lets
    through) is refused.
    """
    if not isinstance(value, str) or not _ID_RE.fullmatch(value) or len(value) > max_length:
        raise SeacraneInputError(
            f"{name}: must be 1 to {max_length} letters, digits, '-' or '_' (starting with "
            f"a letter or digit; it names the output files), got {shown(value)}"
        )
    return value


def text_line(name: str, value: object, max_length: int = MAX_TITLE_LENGTH) -> str:
    """Return ``value`` if it is a string of at most ``max_length`` characters without
    control or format characters (ESC, BEL, newlines, bidirectional overrides: a title is
    printed on terminals and drawn in figures), else raise `SeacraneInputError`."""
    if not isinstance(value, str):
        raise SeacraneInputError(f"{name}: must be a string, got {shown(value)}")
    if len(value) > max_length:
        raise SeacraneInputError(f"{name}: must be at most {max_length} characters, got "
                                 f"{len(value)}")
    for i, ch in enumerate(value):
        if unicodedata.category(ch)[0] == "C":
            raise SeacraneInputError(
                f"{name}: must be one line of printable text (no control characters), got "
                f"U+{ord(ch):04X} at character {i}")
    return value


def did_you_mean(name: object, choices: Iterable[str]) -> str:
    """``" (did you mean 'x'?)"`` for the closest of ``choices`` to ``name``, else ``""``
    (the hint an unknown name's message carries)."""
    if not isinstance(name, str):
        return ""
    close = difflib.get_close_matches(name, list(choices), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def finite(name: str, value: float, unit: str = "") -> float:
    """Return ``value`` as a float, or raise if it is not a finite real number.

    Parameters
    ----------
    name : str
        Field name used in the error message.
    value : float
        Value to check (any unit).
    unit : str
        Unit shown in the error message.
    """
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise SeacraneInputError(
            f"{name}: must be a finite number{_u(unit)}, got {shown(value)}"
        ) from None
    if isinstance(value, bool) or not math.isfinite(v):
        raise SeacraneInputError(f"{name}: must be a finite number{_u(unit)}, got {shown(value)}")
    return v


def positive(name: str, value: float, unit: str = "") -> float:
    """Return ``value`` if it is finite and > 0, else raise `SeacraneInputError`."""
    v = finite(name, value, unit)
    if v <= 0.0:
        raise SeacraneInputError(f"{name}: must be > 0{_u(unit)}, got {shown(value)}")
    return v


def non_negative(name: str, value: float, unit: str = "") -> float:
    """Return ``value`` if it is finite and >= 0, else raise `SeacraneInputError`."""
    v = finite(name, value, unit)
    if v < 0.0:
        raise SeacraneInputError(f"{name}: must be >= 0{_u(unit)}, got {shown(value)}")
    return v


def in_range(
    name: str, value: float, lo: float, hi: float, unit: str = "", *, open_lo: bool = False
) -> float:
    """Return ``value`` if ``lo <= value <= hi`` (``lo < value`` when ``open_lo``)."""
    v = finite(name, value, unit)
    bad = (v <= lo if open_lo else v < lo) or v > hi
    if bad:
        left = "(" if open_lo else "["
        raise SeacraneInputError(
            f"{name}: must be in {left}{lo:g}, {hi:g}]{_u(unit)}, got {shown(value)}"
        )
    return v


def _u(unit: str) -> str:
    return f" {unit}" if unit else ""
