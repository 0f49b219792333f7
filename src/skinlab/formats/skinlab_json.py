"""skinlab's own JSON files: skeletons (``"skinlab-skeleton"``) and animations (``"skinlab-animation"``).

Both are described in ``docs/file_formats.md``. :func:`load_skinlab_json` tells them apart by
their ``"format"`` field; :data:`LOADERS` and :data:`SAVERS` are this module's entries (``.json``)
of the suffix table of :mod:`skinlab.formats`.
"""

from __future__ import annotations

from pathlib import Path

from skinlab.core._io import JsonSource, read_json
from skinlab.core.animation import ANIMATION_FORMAT, SkeletonAnimation
from skinlab.core.rig import Rig
from skinlab.core.skeleton import SKELETON_FORMAT, Skeleton

__all__ = ["load_skinlab_json", "save_skinlab_json", "LOADERS", "SAVERS"]


def load_skinlab_json(path) -> Rig:
    """Read a skinlab skeleton or animation file into a rig with that one part.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    Rig
        A skeleton file: ``skeleton`` only. An animation file: ``animations`` only, one named by
        the file's stem.

    Raises
    ------
    ValueError
        Malformed JSON, another ``"format"``, or what the format's reader refuses; the message
        names the file and, where it can, the line.
    """
    path = Path(path)
    data, text = read_json(path)
    kind = data.get("format") if isinstance(data, dict) else None
    if kind == SKELETON_FORMAT:
        return Rig(skeleton=Skeleton.from_dict(data, str(path), text))
    if kind == ANIMATION_FORMAT:
        return Rig(animations={path.stem: SkeletonAnimation.from_dict(data, str(path), text)})
    JsonSource(str(path), text).fail(
        f"not a skinlab file: 'format' is {kind!r}, expected {SKELETON_FORMAT!r} or {ANIMATION_FORMAT!r}"
    )


def save_skinlab_json(path, part) -> Path:
    """Write a skeleton or an animation as skinlab JSON, atomically.

    Parameters
    ----------
    path : str or os.PathLike
    part : Skeleton or SkeletonAnimation

    Returns
    -------
    pathlib.Path
    """
    if not isinstance(part, (Skeleton, SkeletonAnimation)):
        raise TypeError(f"part: expected a Skeleton or a SkeletonAnimation, got {type(part).__name__}")
    return part.save(path)


def _save_rig(path, rig: Rig) -> Path:
    """Write a rig that is a skeleton only or one animation only as skinlab JSON."""
    if rig.parts == ("skeleton",):
        return save_skinlab_json(path, rig.skeleton)
    if rig.parts == ("animations",) and len(rig.animations) == 1:
        return save_skinlab_json(path, rig.animation)
    raise ValueError(
        f"rig: a skinlab JSON file holds a skeleton or one animation, and the rig for {str(path)!r} has "
        f"{list(rig.parts)} ({len(rig.animations)} animations)"
    )


LOADERS = {".json": load_skinlab_json}
"""This module's entries of the suffix table (:data:`skinlab.formats.LOADERS`)."""

SAVERS = {".json": _save_rig}
"""This module's entries of the suffix table (:data:`skinlab.formats.SAVERS`)."""
