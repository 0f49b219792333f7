"""Files: atomic writes, so that a crash never leaves a user's file half-written.

Also the one ``DeprecationWarning`` helper, for the file methods the core types keep for one
release after their formats moved to :mod:`skinlab.formats` (whose JSON reading, naming the bad
line, is :mod:`skinlab.formats.skinlab_json.source`).
"""

from __future__ import annotations

import os
import tempfile
import warnings
from pathlib import Path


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
