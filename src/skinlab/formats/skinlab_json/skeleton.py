"""skinlab skeleton files (``"skinlab-skeleton"``, versions 1 to 3): upgraded on reading, written as the oldest.

Reading runs the upgrade steps from the file's version to the newest, ``1 -> 2 -> 3``, then
one validator of version 3 builds the :class:`~skinlab.Skeleton`: its values checked for all
bones at once with numpy, then :meth:`~skinlab.Skeleton.from_arrays` without its own checks
(a 100,000-bone file in a few numpy calls); a file that fails a check is read again bone by bone
through :meth:`~skinlab.Skeleton.add_bone`, whose error the message gives with the bone's line. A step only
refuses what the older version cannot hold: a version 1 bone has no ``offset`` or
``frame_rotation``, a version 2 bone no ``linear`` or ``pre_linear``; the three versions are
otherwise one shape. Writing picks the oldest version that holds the skeleton, so a file is
the same text it was before the newer versions existed. ``docs/file_formats.md`` describes the
fields.
"""

from __future__ import annotations

import numpy as np

from skinlab.core import quaternion as quat
from skinlab.core.skeleton import SKELETON_FORMAT, SKELETON_VERSION, SKELETON_VERSIONS, Skeleton
from skinlab.formats.skinlab_json.source import JsonSource

__all__ = ["skeleton_to_dict", "skeleton_from_dict"]

_BONE_NAME = r'[{,]\s*("name")\s*:'
"""Where a bone's entry names it in a skeleton file (its k-th match is bone k)."""

_IDENTITY = (1.0, 0.0, 0.0, 0.0)
"""A bone's frame rotation when its entry has none (w-first)."""


def _floats(values) -> list:
    return [float(x) + 0.0 for x in values]  # + 0.0: no "-0.0" in the file


def skeleton_to_dict(skeleton: Skeleton) -> dict:
    """The JSON-ready description of a skeleton, in the oldest version that holds it.

    Version 1 when no bone has an offset, a frame rotation or a (pre-)linear map; version 2,
    whose bones may carry ``"offset"`` and ``"frame_rotation"``, when no bone has a
    (pre-)linear map; else version 3, whose bones may also carry ``"linear"`` and
    ``"pre_linear"`` (three rows of three each, for column vectors).
    """
    bones = []
    names, identity = skeleton.names, np.array([1.0, 0.0, 0.0, 0.0])
    for name, parent, length, rotation in zip(names, skeleton.parents, skeleton.lengths, skeleton.rotations):
        bone = {"name": name, "parent": None if parent < 0 else names[parent], "length": float(length)}
        bone["rotation"] = _floats(rotation)
        offset, frame = skeleton.offset(name), skeleton.frame_rotation(name)
        linear, pre = skeleton.linear(name), skeleton.pre_linear(name)
        if offset is not None:
            bone["offset"] = _floats(offset)
        if not np.array_equal(frame, identity):  # the identity is no frame rotation
            bone["frame_rotation"] = _floats(frame)
        if linear is not None:
            bone["linear"] = [_floats(row) for row in linear]
        if pre is not None:
            bone["pre_linear"] = [_floats(row) for row in pre]
        bones.append(bone)
    return {
        "format": SKELETON_FORMAT,
        "version": SKELETON_VERSION if skeleton.has_linear else 2 if skeleton.has_offsets else 1,
        "root_position": _floats(skeleton.root_position),
        "bones": bones,
    }


def skeleton_from_dict(data, source: str = "skeleton data", text: str | None = None) -> Skeleton:
    """Build a skeleton from a skeleton file's parsed JSON, of any version this skinlab reads.

    Parameters
    ----------
    data : object
        The parsed document.
    source : str
        The file (or a description) that every error names.
    text : str, optional
        The JSON text, for errors that name the line of the offending bone.

    Raises
    ------
    ValueError
        Another format, an unknown version, bad bones, cycles or several roots.
    """
    doc = JsonSource(source, text)
    return _skeleton_v3(doc.upgraded(data, SKELETON_FORMAT, SKELETON_VERSIONS, "skeleton", _UPGRADES), doc)


def _refuse_newer(data: dict, fields: set, version: int, doc: JsonSource) -> dict:
    """``data`` one version on, unless a bone has one of ``fields``, which need ``version``."""
    bones = data.get("bones")
    for k, bone in enumerate(bones if isinstance(bones, list) else ()):
        if isinstance(bone, dict) and not fields.isdisjoint(bone) and "name" in bone:
            newer = sorted(fields.intersection(bone))
            doc.fail(f"bone {bone['name']!r} has {newer}, which need version {version}", doc.find(_BONE_NAME, k))
    return {**data, "version": version}


def _v1_to_v2(data: dict, doc: JsonSource) -> dict:
    """Version 2 adds a bone's optional ``offset`` and ``frame_rotation``."""
    return _refuse_newer(data, {"offset", "frame_rotation"}, 2, doc)


def _v2_to_v3(data: dict, doc: JsonSource) -> dict:
    """Version 3 adds a bone's optional ``linear`` and ``pre_linear`` maps."""
    return _refuse_newer(data, {"linear", "pre_linear"}, 3, doc)


_UPGRADES = {1: _v1_to_v2, 2: _v2_to_v3}
"""Version -> the step from it to the next."""


def _skeleton_v3(data: dict, doc: JsonSource) -> Skeleton:
    """The one validator: a version 3 document's skeleton, built bone by bone."""
    bones = data.get("bones")
    if not isinstance(bones, list) or not bones:
        doc.fail("'bones' must be a non-empty list")
    try:
        skeleton = Skeleton(data.get("root_position", (0.0, 0.0, 0.0)))
    except (TypeError, ValueError) as exc:
        doc.fail(str(exc))
    for k, bone in enumerate(bones):
        if not isinstance(bone, dict) or "name" not in bone:
            doc.fail(f"bone {k} has no name", doc.find(_BONE_NAME, k))
        if not isinstance(bone["name"], str):
            doc.fail(f"bone {k}: 'name' must be a string, got {type(bone['name']).__name__}", doc.find(_BONE_NAME, k))
        missing = {"parent", "length", "rotation"} - set(bone)
        if missing:
            doc.fail(f"bone {bone['name']!r} lacks {sorted(missing)}", doc.find(_BONE_NAME, k))
        if bone["parent"] is not None and not isinstance(bone["parent"], str):
            kind = type(bone["parent"]).__name__
            at = doc.find(_BONE_NAME, k)
            doc.fail(f"bone {bone['name']!r}: 'parent' must be a bone name or null, got {kind}", at)
    order = _parents_first(bones, doc)
    bulk = _bulk_skeleton(bones, order, skeleton.root_position)
    return bulk if bulk is not None else _bone_by_bone(skeleton, bones, order, doc)


def _bone_by_bone(skeleton: Skeleton, bones: list, order: list, doc: JsonSource) -> Skeleton:
    """``skeleton`` with ``bones`` added through :meth:`~skinlab.Skeleton.add_bone` in ``order``:
    every bone's values checked on their own, the first bad one named with its line."""
    for k in order:
        b = bones[k]
        try:
            skeleton.add_bone(
                b["name"],
                b["parent"],
                b["length"],
                b["rotation"],
                b.get("offset"),
                b.get("frame_rotation"),
                b.get("linear"),
                b.get("pre_linear"),
            )
        except (TypeError, ValueError) as exc:
            doc.fail(f"bone {b['name']!r}: {exc}", doc.find(_BONE_NAME, k))
    return skeleton


def _bulk_skeleton(bones: list, order: list, root_position) -> Skeleton | None:
    """The skeleton of ``bones`` in ``order`` (names unique, one root, parents known: checked),
    its values checked for all bones at once with numpy and built by
    :meth:`~skinlab.Skeleton.from_arrays` without its per-bone checks; ``None`` when a value
    fails a check (or a bone has a (pre-)linear map or only some bones an offset), for
    :func:`_bone_by_bone` to name the bone and the reason.
    """
    bones = [bones[k] for k in order]
    if any("linear" in b or "pre_linear" in b for b in bones):
        return None
    names = [b["name"] for b in bones]
    if not all(name and name == name.strip() for name in names):
        return None
    lengths = [b["length"] for b in bones]
    if not all(type(x) is float or type(x) is int for x in lengths):  # JSON numbers, not true/false
        return None
    offsets = [b.get("offset") for b in bones[1:]]
    has_offsets = offsets.count(None) == 0
    if "offset" in bones[0] or not (has_offsets or offsets.count(None) == len(offsets)):
        return None
    try:
        lengths = np.array(lengths, dtype=np.float64)
        rotations = quat.normalize(np.array([b["rotation"] for b in bones], dtype=np.float64))
        frames = quat.normalize(np.array([b.get("frame_rotation", _IDENTITY) for b in bones], dtype=np.float64))
        offsets = np.array([(0.0, 0.0, 0.0), *offsets], dtype=np.float64) if has_offsets else None
    except (TypeError, ValueError):  # wrong shapes, not numbers, zero or not finite quaternions
        return None
    if rotations.shape != (len(bones), 4) or frames.shape != rotations.shape:
        return None
    if not (
        np.all(np.isfinite(lengths)) and np.all(lengths >= 0) and (offsets is None or np.all(np.isfinite(offsets)))
    ):
        return None
    index = {name: i for i, name in enumerate(names)}
    parents = [-1] + [index[b["parent"]] for b in bones[1:]]
    return Skeleton.from_arrays(names, parents, lengths, rotations, offsets, frames, root_position, validate=False)


def _parents_first(bones: list, doc: JsonSource) -> list:
    """The bones' indices with every parent before its children: the file's order if it is one.

    Refuses duplicate names, no root or several, unknown parents and parent cycles.
    """
    names, by_name = [b["name"] for b in bones], {}
    for k, name in enumerate(names):
        if name in by_name:
            doc.fail(f"duplicate bone name {name!r}", doc.find(_BONE_NAME, k))
        by_name[name] = k
    roots = [k for k, b in enumerate(bones) if b["parent"] is None]
    if len(roots) != 1:
        doc.fail(f"a skeleton needs exactly one root (a bone with parent null), found {len(roots)}")
    for k, b in enumerate(bones):
        if b["parent"] is not None and b["parent"] not in by_name:
            doc.fail(f"bone {b['name']!r} has parent {b['parent']!r}, which does not exist", doc.find(_BONE_NAME, k))
    children: dict = {}
    for k, b in enumerate(bones):
        children.setdefault(b["parent"], []).append(k)
    order = [roots[0]]  # breadth first: order[i]'s children join the end as it is reached
    for k in order:
        order.extend(children.get(names[k], ()))
    placed = {names[k] for k in order}
    if len(order) != len(bones):
        stray = next(k for k in range(len(bones)) if names[k] not in placed)
        doc.fail(
            f"bone {names[stray]!r} is part of a parent cycle (not connected to the root)",
            doc.find(_BONE_NAME, stray),
        )
    if all(b["parent"] is None or by_name[b["parent"]] < k for k, b in enumerate(bones)):
        return sorted(order)  # parents already come first: keep the file's order
    return order
