"""Files: atomic writes, so that a crash never leaves a user's file half-written, and bounded reads.

:func:`read_regular_file` is how every file reader opens a file: regular files only (never a
device such as ``/dev/zero``, a FIFO that would block, or a folder), at most a given number of
bytes.

Also the one ``DeprecationWarning`` helper, for the file methods the core types keep for one
release after their formats moved to :mod:`skinlab.formats` (whose JSON reading, naming the bad
line, is :mod:`skinlab.formats.skinlab_json.source`).
"""

from __future__ import annotations

import os
import stat
import tempfile
import warnings
from pathlib import Path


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
