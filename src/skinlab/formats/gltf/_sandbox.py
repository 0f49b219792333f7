"""The one rule for a glTF file's references to other files: inside the model's folder, regular files.

A ``.gltf`` names its external buffers by relative URI. :func:`resolve_uri` turns one into a path
and refuses, with a ``ValueError`` naming the reason, every URI that could reach outside the
folder the model file sits in:

* a scheme (``file:``, ``http:``, a Windows drive ``C:``), or an absolute path (``/etc/passwd``,
  ``\\\\server\\share``);
* a NUL byte, or a ``..`` segment, both checked after percent-decoding (``%2e%2e%2f`` is ``../``);
* a target that, with every symbolic link resolved, lies outside the folder.

What it resolves to is then read by :func:`skinlab.core._io.read_regular_file`, which reads
regular files only (no ``/dev/zero``, no FIFO) and at most the buffer's ``byteLength`` bytes.
Images are never opened: skinlab reads no textures, so an image's URI is not looked at at all.
"""

from __future__ import annotations

import re
from pathlib import Path, PurePosixPath, PureWindowsPath
from urllib.parse import unquote

__all__ = ["resolve_uri"]

_SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]*:")
"""A URI scheme (``file:``, ``https:``) or a Windows drive letter (``C:``)."""


def resolve_uri(folder: Path, uri: str) -> Path:
    """The file a relative ``uri`` names inside ``folder``, resolved; ``ValueError`` (a reason) otherwise.

    Parameters
    ----------
    folder : pathlib.Path
        The folder of the model file.
    uri : str
        A relative URI reference, percent-encoded (``textures/a%20b.bin``).

    Returns
    -------
    pathlib.Path
        The target with every symbolic link resolved; it lies inside ``folder`` (resolved too).
    """
    if _SCHEME.match(uri):
        raise ValueError(f"{uri!r} has a scheme or a drive; only paths relative to the model's folder are read")
    try:
        decoded = unquote(uri, errors="strict")
    except UnicodeDecodeError:
        raise ValueError(f"{uri!r} percent-encodes bytes that are not UTF-8") from None
    if "\0" in decoded:
        raise ValueError(f"{uri!r} contains a NUL byte")
    if not decoded or PurePosixPath(decoded).is_absolute() or PureWindowsPath(decoded).anchor or _SCHEME.match(decoded):
        raise ValueError(f"{uri!r} is not a relative path; only files inside the model's folder are read")
    if ".." in re.split(r"[/\\]", decoded):
        raise ValueError(f"{uri!r} climbs out of the model's folder ('..')")
    base = folder.resolve()
    target = (base / decoded).resolve()
    if not target.is_relative_to(base) or target == base:
        raise ValueError(f"{uri!r} resolves outside the model's folder (through a link)")
    return target
