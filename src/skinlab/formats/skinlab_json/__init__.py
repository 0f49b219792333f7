"""skinlab's own JSON files: skeletons (``"skinlab-skeleton"``) and animations (``"skinlab-animation"``).

Both formats have versions 1 to 3, read by upgrade steps ``1 -> 2 -> 3`` and one validator of
version 3 each (:mod:`~skinlab.formats.skinlab_json.skeleton`,
:mod:`~skinlab.formats.skinlab_json.animation`), and are written in the oldest version that
holds the data; ``docs/file_formats.md`` describes them. :func:`load_skinlab_json` tells them
apart by their ``"format"`` field; :data:`LOADERS` and :data:`SAVERS` are this package's entries
(``.json``) of the suffix table of :mod:`skinlab.formats`. Saves are atomic.
"""

from __future__ import annotations

import json
from pathlib import Path

from skinlab.core._io import atomic_write_text
from skinlab.core.animation import ANIMATION_FORMAT, SkeletonAnimation
from skinlab.core.rig import Rig
from skinlab.core.skeleton import SKELETON_FORMAT, Skeleton
from skinlab.formats.skinlab_json.animation import animation_from_dict, animation_to_dict, animation_to_json
from skinlab.formats.skinlab_json.skeleton import skeleton_from_dict, skeleton_to_dict
from skinlab.formats.skinlab_json.source import JsonSource, read_json

__all__ = [
    "load_skinlab_json",
    "save_skinlab_json",
    "load_skeleton",
    "load_animation",
    "skeleton_to_dict",
    "skeleton_from_dict",
    "animation_to_dict",
    "animation_to_json",
    "animation_from_dict",
    "LOADERS",
    "SAVERS",
]


def load_skeleton(path) -> Skeleton:
    """Read a skeleton file.

    Raises
    ------
    ValueError
        Malformed JSON, another format, an unknown version, bad bones, cycles or several roots;
        the message names the file and, where it can, the line.
    """
    data, text = read_json(path)
    return skeleton_from_dict(data, str(Path(path)), text)


def load_animation(path) -> SkeletonAnimation:
    """Read an animation file.

    Raises
    ------
    ValueError
        Malformed JSON, another format, an unknown version, unsorted or duplicate times,
        unknown or missing bones, bad quaternions; the message names the file and, where it
        can, the line.
    """
    data, text = read_json(path)
    return animation_from_dict(data, str(Path(path)), text)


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
        return Rig(skeleton=skeleton_from_dict(data, str(path), text))
    if kind == ANIMATION_FORMAT:
        return Rig(animations={path.stem: animation_from_dict(data, str(path), text)})
    JsonSource(str(path), text).fail(
        f"not a skinlab file: 'format' is {kind!r}, expected {SKELETON_FORMAT!r} or {ANIMATION_FORMAT!r}"
    )


def save_skinlab_json(path, part) -> Path:
    """Write a skeleton or an animation as skinlab JSON, atomically (temporary file, then rename).

    Parameters
    ----------
    path : str or os.PathLike
    part : Skeleton or SkeletonAnimation

    Returns
    -------
    pathlib.Path
    """
    if isinstance(part, Skeleton):
        return atomic_write_text(path, json.dumps(skeleton_to_dict(part), indent=2) + "\n")
    if isinstance(part, SkeletonAnimation):
        return atomic_write_text(path, animation_to_json(part))
    raise TypeError(f"part: expected a Skeleton or a SkeletonAnimation, got {type(part).__name__}")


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
"""This package's entries of the suffix table (:data:`skinlab.formats.LOADERS`)."""

SAVERS = {".json": _save_rig}
"""This package's entries of the suffix table (:data:`skinlab.formats.SAVERS`)."""
