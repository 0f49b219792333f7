"""Files: atomic writes (a crash never leaves a user's file half-written) and JSON reads naming the bad line.

Also the one ``DeprecationWarning`` helper, for the file methods the core types keep for one
release after their formats moved to :mod:`skinlab.formats`.
"""

from __future__ import annotations

import json
import os
import re
import tempfile
import warnings
from pathlib import Path
from typing import NoReturn


def warn_deprecated(old: str, new: str, stacklevel: int = 3) -> None:
    """Warn that ``old`` goes in the next release and ``new`` replaces it (a ``DeprecationWarning``
    pointing at the caller of the deprecated function)."""
    warnings.warn(
        f"{old} is deprecated and goes in the next release; use {new}", DeprecationWarning, stacklevel=stacklevel
    )


def _default_mode() -> int:
    """Permissions a plain ``open(path, "w")`` would give a new file (0o666 less the umask)."""
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


_NEW_FILE_MODE = _default_mode()


def atomic_write_bytes(path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically.

    The bytes go to a temporary file in the same folder, which is flushed, synced and then
    renamed over ``path`` with :func:`os.replace`. If anything fails before the rename, the
    previous file (if any) is untouched and the temporary file is removed. The new file keeps
    the permissions of the file it replaces; a new file gets the usual ``0o666`` less the umask.

    Parameters
    ----------
    path : str or os.PathLike
        Destination file. Its folder must exist.
    data : bytes
        The complete new content.

    Returns
    -------
    pathlib.Path
        The destination path.
    """
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise FileNotFoundError(f"path: folder {str(folder)!r} does not exist")
    mode = path.stat().st_mode & 0o7777 if path.exists() else _NEW_FILE_MODE
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    try:
        os.fchmod(fd, mode)
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def atomic_write_text(path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; see :func:`atomic_write_bytes`."""
    return atomic_write_bytes(path, text.encode("utf-8"))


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
        Malformed JSON: ``"<path>, line <n>: malformed JSON (<reason>)"``.
    """
    path = Path(path)
    text = path.read_text(encoding="utf-8")
    try:
        return json.loads(text), text
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}, line {exc.lineno}: malformed JSON ({exc.msg})") from None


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
