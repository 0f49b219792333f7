"""Reading a JSON document so that errors name the file and the line of the offending part."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import NoReturn

from skinlab.core._io import blank_strings, read_regular_file, too_deep

__all__ = ["read_json", "parse_json", "JsonSource", "MAX_DEPTH", "MAX_INTEGER_DIGITS"]


def read_json(path) -> tuple[object, str]:
    """Read a UTF-8 JSON file.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    data : object
        The parsed JSON.
    text : str
        The file's text, for error messages that name a line.

    Raises
    ------
    ValueError
        Malformed JSON: ``"<path>, line <n>: malformed JSON (<reason>)"``, or JSON beyond the
        limits of :func:`parse_json`; bytes that are not UTF-8; a path that is not a regular file.
    OSError
        The file cannot be read.
    """
    path = Path(path)
    raw = read_regular_file(path)
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise ValueError(f"{path}, line {line}: the file is not UTF-8 text") from None
    return parse_json(text, str(path)), text


MAX_DEPTH = 64
"""The deepest nesting of arrays and objects a skinlab JSON file may have (its formats need 5)."""
MAX_INTEGER_DIGITS = 308
"""The most digits an integer literal may have (so that it converts to a finite float)."""


_LONG_DIGITS = re.compile(rf"[0-9]{{{MAX_INTEGER_DIGITS + 1}}}")
"""A run of more digits than an integer may have (inside a string too: then :func:`_integer` decides)."""


def _integer(literal: str) -> int:
    if len(literal.lstrip("-")) > MAX_INTEGER_DIGITS:
        raise _Refused(f"an integer of {len(literal.lstrip('-'))} digits (at most {MAX_INTEGER_DIGITS})", literal)
    return int(literal)


def _constant(literal: str):
    raise _Refused(f"{literal} is not a JSON number", literal)


class _Refused(Exception):
    """A literal :func:`parse_json` refuses (json.loads's hooks raise it; it never leaves this module)."""

    def __init__(self, message: str, literal: str):
        super().__init__(message)
        self.literal = literal


def parse_json(text: str, source: str):
    """Parse JSON ``text`` within skinlab's limits; errors name ``source`` and the line.

    Refuses nesting deeper than :data:`MAX_DEPTH` (checked before parsing, without recursion),
    integers of more than :data:`MAX_INTEGER_DIGITS` digits and the non-JSON literals ``NaN``,
    ``Infinity`` and ``-Infinity`` that Python's :mod:`json` would accept.

    Parameters
    ----------
    text : str
    source : str
        The file (or a description) every message starts with.

    Returns
    -------
    object
        The parsed document.

    Raises
    ------
    ValueError
        ``"<source>, line <n>: ..."``: malformed JSON or a refused literal.
    """
    deep = too_deep(text, MAX_DEPTH)
    if deep is not None:
        raise ValueError(f"{source}, line {deep}: nested deeper than {MAX_DEPTH} arrays and objects")
    try:
        if _LONG_DIGITS.search(text) is None:  # no integer to refuse: json's own, faster, conversion
            return json.loads(text, parse_constant=_constant)
        return json.loads(text, parse_int=_integer, parse_constant=_constant)
    except json.JSONDecodeError as exc:
        raise ValueError(f"{source}, line {exc.lineno}: malformed JSON ({exc.msg})") from None
    except _Refused as exc:
        structure = blank_strings(text)  # (on the same lines as the text)
        found = re.search(rf"(?<![\w.]){re.escape(exc.literal)}(?![\w.])", structure)
        line = structure.count("\n", 0, found.start()) + 1 if found else 1
        raise ValueError(f"{source}, line {line}: {exc}") from None


class JsonSource:
    """Where a parsed JSON document came from, for errors that name the file and the line.

    Parameters
    ----------
    source : str
        The file name (or a description such as ``"skeleton data"``) every message starts with.
    text : str, optional
        The document's JSON text. Without it, messages name ``source`` only.
    """

    def __init__(self, source: str, text: str | None = None):
        self.source = source
        self.text = text

    def find(self, pattern: str, n: int = 0, start: int | None = 0) -> int | None:
        """Character offset of the ``n``-th (0-based) match of the regular expression ``pattern``.

        Parameters
        ----------
        pattern : str
            A regular expression; with a group, the offset is where group 1 starts.
        n : int
            Which match, counting from 0.
        start : int, optional
            Search from this offset on; ``None`` (an earlier search that found nothing) finds
            nothing.

        Returns
        -------
        int or None
            ``None`` without text, without ``start`` or with fewer than ``n + 1`` matches.
        """
        if self.text is None or start is None:
            return None
        for k, match in enumerate(re.compile(pattern).finditer(self.text, start)):
            if k == n:
                return match.start(1 if match.re.groups else 0)
        return None

    def line(self, offset: int) -> int:
        """1-based line number of character ``offset`` in the text."""
        return self.text.count("\n", 0, offset) + 1

    def fail(self, message: str, at: int | None = None) -> NoReturn:
        """Raise ``ValueError("<source>, line <n>: <message>")``.

        Parameters
        ----------
        message : str
        at : int, optional
            Character offset of the offending part (from :meth:`find`); without it, or without
            text, the message names the source only.
        """
        where = self.source if at is None or self.text is None else f"{self.source}, line {self.line(at)}"
        raise ValueError(f"{where}: {message}")

    def check_header(self, data, format_name: str, version, kind: str) -> dict:
        """Check that ``data`` is a JSON object with the expected ``"format"`` and ``"version"``.

        Parameters
        ----------
        data : object
            The parsed document.
        format_name : str
            The expected ``"format"`` field, such as ``"skinlab-skeleton"``.
        version : int or tuple of int
            The ``"version"`` (or the versions) this skinlab reads.
        kind : str
            What the file holds, for messages (``"skeleton"``, ``"animation"``).

        Returns
        -------
        dict
            ``data``.

        Raises
        ------
        ValueError
            Not an object, another format or another version (see :meth:`fail`).
        """
        if not isinstance(data, dict):
            self.fail("expected a JSON object at the top level")
        if data.get("format") != format_name:
            self.fail(f"not a skinlab {kind} file (format is {data.get('format')!r}, expected {format_name!r})")
        versions = version if isinstance(version, tuple) else (version,)
        found = data.get("version")
        if isinstance(found, bool) or found not in versions:
            readable = f"version {versions[0]}" if len(versions) == 1 else f"versions {versions[0]} to {versions[-1]}"
            self.fail(f"unknown {kind} format version {found!r}; this skinlab reads {readable}")
        return data

    def upgraded(self, data, format_name: str, versions: tuple, kind: str, upgrades: dict) -> dict:
        """``data`` checked (:meth:`check_header`) and upgraded step by step to the newest of ``versions``.

        ``upgrades[v](data, self)`` turns a version ``v`` document into a version ``v + 1`` one, so
        only the newest version needs a reader.
        """
        self.check_header(data, format_name, versions, kind)
        for version in range(data["version"], max(versions)):
            data = upgrades[version](data, self)
        return data
