"""Files: atomic writes, so that a crash never leaves a user's file half-written, and bounded reads.

:func:`read_regular_file` is how every file reader opens a file: regular files only (never a
device such as ``/dev/zero``, a FIFO that would block, or a folder), at most a given number of
bytes. :func:`too_deep` finds JSON nested deeper than a limit without parsing it (a parser, or
the ``repr`` in an error message, would recurse once per level).

Also the one ``DeprecationWarning`` helper, for the file methods the core types keep for one
release after their formats moved to :mod:`skinlab.formats` (whose JSON reading, naming the bad
line, is :mod:`skinlab.formats.skinlab_json.source`).
"""

from __future__ import annotations

import os
import re
import stat
import tempfile
import warnings
from pathlib import Path

import numpy as np


def warn_deprecated(old: str, new: str, stacklevel: int = 3) -> None:
    """Warn that ``old`` goes in the next release and ``new`` replaces it (a ``DeprecationWarning``
    pointing at the caller of the deprecated function)."""
    warnings.warn(
        f"{old} is deprecated and goes in the next release; use {new}", DeprecationWarning, stacklevel=stacklevel
    )


_READ_FLAGS = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0)
"""Opening never blocks (a FIFO would, waiting for a writer); ``O_BINARY`` on Windows."""
_CHUNK = 1 << 24
"""Bytes asked of one :func:`os.read`."""


def read_regular_file(path, limit: int | None = None, what: str | None = None) -> bytes:
    """The bytes of the regular file ``path``, at most ``limit`` of them.

    The file is checked with :func:`os.stat` before it is opened and with :func:`os.fstat` on
    the opened descriptor (so a file swapped in between is caught too); it is opened without
    blocking, so a FIFO is refused rather than waited on.

    Parameters
    ----------
    path : str or os.PathLike
    limit : int, optional
        Read at most this many bytes (the rest of a longer file is not read); default all.
    what : str, optional
        How a refusal names the file (default ``str(path)``).

    Returns
    -------
    bytes

    Raises
    ------
    ValueError
        ``path`` is not a regular file (a device, a FIFO, a socket, a folder).
    OSError
        It does not exist or cannot be read.
    """
    name = str(path) if what is None else what
    if not stat.S_ISREG(os.stat(path).st_mode):
        raise ValueError(f"{name}: not a regular file (a device, a FIFO or a folder is never read)")
    fd = os.open(path, _READ_FLAGS)
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise ValueError(f"{name}: not a regular file (a device, a FIFO or a folder is never read)")
        chunks, total = [], 0
        while limit is None or total < limit:
            chunk = os.read(fd, _CHUNK if limit is None else min(_CHUNK, limit - total))
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
        return b"".join(chunks)
    finally:
        os.close(fd)


_JSON_STRING = re.compile(r'"[^"\\]*(?:\\.[^"\\]*)*"')
"""A JSON string literal (whose brackets are text, not nesting)."""


def blank_strings(text: str) -> str:
    """``text`` with each JSON string literal replaced by ``""``: what is left is JSON's structure
    and numbers, on the same lines (a string literal holds no newline)."""
    return _JSON_STRING.sub('""', text)


def too_deep(text: str, limit: int) -> int | None:
    """Where the JSON ``text`` first nests deeper than ``limit`` arrays and objects, or ``None``.

    A scan of the brackets outside string literals, without recursion and linear in the text,
    for a reader to call before it parses: a document 100,000 levels deep makes ``json.loads``
    raise ``RecursionError``, and any ``repr`` of a value a thousand levels deep does too.

    Parameters
    ----------
    text : str
        JSON text (malformed text is scanned too; its parser then names the fault).
    limit : int
        The deepest nesting allowed (the top-level object is depth 1).

    Returns
    -------
    int or None
        The 1-based line of the first bracket past ``limit``, or ``None`` within it.
    """
    # No more opening brackets than the limit, wherever they are, is within it; past that only the
    # scan outside strings tells (a closing bracket inside a string hides the depth after it).
    if text.count("[") + text.count("{") <= limit:
        return None
    outside = np.frombuffer(blank_strings(text).encode("utf-8"), np.uint8)
    at = np.flatnonzero((outside == 91) | (outside == 123) | (outside == 93) | (outside == 125))  # [ { ] }
    depth = np.cumsum(np.where((outside[at] == 91) | (outside[at] == 123), 1, -1))
    if not len(at) or depth.max() <= limit:
        return None
    return int(np.count_nonzero(outside[: at[int(np.argmax(depth > limit))]] == 10)) + 1


def nests_deeper(value, limit: int) -> bool:
    """Whether the parsed JSON ``value`` nests deeper than ``limit`` arrays and objects.

    The check after parsing of what :func:`too_deep` checks in the text, a walk level by level
    (no recursion) over the ``dict`` and ``list`` values, for a parser that stops at a depth of
    its own (orjson at 1024); ``too_deep`` then names the line.

    Parameters
    ----------
    value : object
        What ``json.loads`` or ``orjson.loads`` returned.
    limit : int
        The deepest nesting allowed (the top-level object is depth 1).

    Returns
    -------
    bool
    """
    level = [value] if type(value) is dict or type(value) is list else []
    for _ in range(limit):
        level = [v for c in level for v in (c.values() if type(c) is dict else c) if type(v) is dict or type(v) is list]
        if not level:
            return False
    return True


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
    previous file (if any) is untouched and the temporary file is removed; an ``OSError`` then
    names ``path``. A symbolic link stays a link: the file it points to is replaced. The new file keeps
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
    if path.is_symlink():  # write where the link points, keeping the link
        path = Path(os.path.realpath(path))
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
    except BaseException as exc:
        if os.path.exists(tmp):
            os.unlink(tmp)
        if isinstance(exc, OSError) and exc.errno is not None:  # named by the target, not the temporary file
            raise type(exc)(exc.errno, exc.strerror, str(path)) from exc
        raise
    return path


def atomic_write_text(path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; see :func:`atomic_write_bytes`."""
    return atomic_write_bytes(path, text.encode("utf-8"))
