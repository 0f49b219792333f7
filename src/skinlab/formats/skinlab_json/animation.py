"""skinlab animation files (``"skinlab-animation"``, versions 1 to 3): upgraded on reading, written as the oldest.

Reading runs the upgrade steps from the file's version to the newest, ``1 -> 2 -> 3``, then
one validator of version 3 builds the :class:`~skinlab.SkeletonAnimation` through its public
constructors (:class:`~skinlab.Track` per channel, :meth:`~skinlab.SkeletonAnimation.from_tracks`):

* ``1 -> 2`` adds the version 2 header fields with their version 1 meaning (no translated
  bones, no frame time, slerp);
* ``2 -> 3`` turns the key poses (``"keys"``, every bone at every key time) into one track per
  bone and channel at those times, with no interpolation of its own. It checks the keys as it
  goes, so its errors name the key and the bone (and, given the text, the line).

Writing picks the oldest version that holds the animation, so a file is the same text it was
before the newer versions existed. ``docs/file_formats.md`` describes the fields.
"""

from __future__ import annotations

import json
import math
import numbers
import re

from skinlab.core.animation import ANIMATION_FORMAT, ANIMATION_VERSIONS, SkeletonAnimation
from skinlab.core.tracks import TIME_TOLERANCE, Track
from skinlab.core.validation import check_real
from skinlab.formats.skinlab_json.source import JsonSource

__all__ = ["animation_to_dict", "animation_to_json", "animation_from_dict"]

_ZERO_NORM = 1e-12


# ------------------------------------------------------------------------ writing
def _version(animation: SkeletonAnimation) -> int:
    if animation.n_keys and (not animation.keyed_together or animation.track_interpolations):
        return 3
    plain = not animation.translated and animation.frame_time is None and animation.interpolation == "slerp"
    return 1 if plain else 2


def _track_entries(animation: SkeletonAnimation) -> list:
    entries = []
    for kind, names, track_of in (
        ("rotation", animation.names, animation.rotation_track),
        ("translation", animation.translated, animation.translation_track),
    ):
        for name in names:
            track = track_of(name)
            entry = {"bone": name, "path": kind, "interpolation": track.interpolation}
            entry["times"] = track.times.tolist()
            entry["values"] = track.values.tolist()
            if track.interpolation == "cubic":
                entry["in_tangents"] = track.in_tangents.tolist()
                entry["out_tangents"] = track.out_tangents.tolist()
            entries.append(entry)
    return entries


def animation_to_dict(animation: SkeletonAnimation) -> dict:
    """The JSON-ready description of an animation, in the oldest version that holds it.

    Version 1 unless the animation has translated bones, a frame time or a default
    interpolation other than slerp; version 2 adds the fields ``"translated"``,
    ``"frame_time"``, ``"interpolation"`` and, per key, ``"translations"``. Version 3, for
    tracks with their own key times or interpolations (a glTF file's), has ``"tracks"`` instead
    of ``"keys"``: per bone and channel its ``"times"``, ``"values"``, ``"interpolation"``
    (``null``: the animation's) and, when cubic, ``"in_tangents"`` and ``"out_tangents"``.
    """
    version = _version(animation)
    data = {"format": ANIMATION_FORMAT, "version": version, "bones": list(animation.names)}
    data["loop_gap"] = animation.loop_gap
    if version >= 2:
        data["translated"] = list(animation.translated)
        data["frame_time"] = animation.frame_time
        data["interpolation"] = animation.interpolation
    if version == 3:
        data["tracks"] = _track_entries(animation)
        return data
    keys, translated = [], animation.translated
    for t, key, moved in zip(animation.times, animation.rotations, animation.translations):
        entry = {"time": float(t), "rotations": {name: [float(x) for x in q] for name, q in zip(animation.names, key)}}
        if translated:
            entry["translations"] = {name: [float(x) for x in v] for name, v in zip(translated, moved)}
        keys.append(entry)
    data["keys"] = keys
    return data


def _tracks_text(tracks: list) -> list:
    dump, lines = json.dumps, ['  "tracks": [']
    for k, track in enumerate(tracks):
        head = {field: track[field] for field in ("bone", "path", "interpolation")}
        lines.append(f"    {dump(head)[:-1]},")
        lines.append(f'     "times": {dump(track["times"])},')
        arrays = [field for field in ("values", "in_tangents", "out_tangents") if field in track]
        for field in arrays:
            rows = ",\n".join(f"       {dump(row)}" for row in track[field])
            lines.append(f'     "{field}": [\n{rows}\n     ]' + ("," if field != arrays[-1] else ""))
        lines.append("    }," if k + 1 < len(tracks) else "    }")
    return lines + ["  ]", "}"]


def _keys_text(keys: list) -> list:
    dump, lines = json.dumps, ['  "keys": [']
    for k, key in enumerate(keys):
        lines.append("    {")
        lines.append(f'      "time": {dump(key["time"])},')
        for field in ("rotations", "translations"):
            if field not in key:
                continue
            lines.append(f'      "{field}": {{')
            lines.append(",\n".join(f"        {dump(name)}: {dump(q)}" for name, q in key[field].items()))
            lines.append("      }," if field == "rotations" and "translations" in key else "      }")
        lines.append("    }," if k + 1 < len(keys) else "    }")
    return lines + ["  ]", "}"]


def animation_to_json(animation: SkeletonAnimation) -> str:
    """The text of an animation file: :func:`animation_to_dict` with one quaternion (or vector) per line."""
    data, dump = animation_to_dict(animation), json.dumps
    lines = [
        "{",
        f'  "format": {dump(data["format"])},',
        f'  "version": {data["version"]},',
        f'  "bones": {dump(data["bones"])},',
        f'  "loop_gap": {dump(data["loop_gap"])},',
    ]
    lines += [
        f"  {dump(field)}: {dump(data[field])},"
        for field in ("translated", "frame_time", "interpolation")
        if field in data
    ]
    lines += _tracks_text(data["tracks"]) if "tracks" in data else _keys_text(data["keys"])
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------------ reading
def animation_from_dict(data, source: str = "animation data", text: str | None = None) -> SkeletonAnimation:
    """Build an animation from an animation file's parsed JSON, of any version this skinlab reads.

    Parameters
    ----------
    data, source, text
        As for :func:`~skinlab.formats.skinlab_json.skeleton.skeleton_from_dict`: the parsed
        document, the file every error names, the JSON text for the line of a bad key or bone.

    Raises
    ------
    ValueError
        Another format, an unknown version, missing fields, unsorted or duplicate times,
        unknown or missing bones, bad quaternions or tracks.
    """
    doc = JsonSource(source, text)
    return _animation_v3(doc.upgraded(data, ANIMATION_FORMAT, ANIMATION_VERSIONS, "animation", _UPGRADES), doc)


def _require(data: dict, body: str, doc: JsonSource) -> None:
    """The fields every version has, with its body (``"keys"`` or ``"tracks"``) and not the other."""
    missing = sorted({"bones", "loop_gap", body} - set(data))
    if missing:
        doc.fail(f"missing fields {missing}")
    other = "tracks" if body == "keys" else "keys"
    if other in data:
        doc.fail(f"version {data['version']} files have {body!r}, not {other!r}")
    if not isinstance(data[body], list):
        doc.fail(f"{body!r} must be a list of {body}")


def _header(data: dict, doc: JsonSource) -> SkeletonAnimation:
    """The animation without keys that the header describes (the version 2 fields are optional)."""
    if not isinstance(data["bones"], list):
        doc.fail("'bones' must be a list of bone names")
    translated = data.get("translated", [])
    if not isinstance(translated, list):
        doc.fail("'translated' must be a list of bone names")
    try:
        return SkeletonAnimation(
            data["bones"],
            data["loop_gap"],
            translated=translated,
            frame_time=data.get("frame_time"),
            interpolation=data.get("interpolation", "slerp"),
        )
    except (TypeError, ValueError) as exc:
        doc.fail(str(exc))


def _v1_to_v2(data: dict, doc: JsonSource) -> dict:
    """Version 2 adds ``translated``, ``frame_time`` and ``interpolation``: a version 1 file has their defaults."""
    _require(data, "keys", doc)
    newer = sorted({"translated", "frame_time", "interpolation"} & set(data))
    if newer:
        doc.fail(f"fields {newer} need version 2")
    return {**data, "version": 2, "translated": [], "frame_time": None, "interpolation": "slerp"}


def _v2_to_v3(data: dict, doc: JsonSource) -> dict:
    """Version 3 has tracks: the key poses become one track per bone and channel at the keys' times."""
    _require(data, "keys", doc)
    header = _header(data, doc)
    times, rotations, translations = [], {n: [] for n in header.names}, {n: [] for n in header.translated}
    for k, key in enumerate(data["keys"]):
        times.append(_key_time(key, k, times[-1] if times else None, header, doc))
        for name, q in _key_rotations(key, k, header, doc).items():
            rotations[name].append(q)
        for name, v in _key_translations(key, k, header, doc).items():
            translations[name].append(v)
    tracks = [
        {"bone": name, "path": kind, "interpolation": None, "times": times, "values": values[name]}
        for kind, values in (("rotation", rotations), ("translation", translations))
        for name in values
    ]
    upgraded = {field: value for field, value in data.items() if field != "keys"}
    return {**upgraded, "version": 3, "tracks": tracks if times else []}


_UPGRADES = {1: _v1_to_v2, 2: _v2_to_v3}
"""Version -> the step from it to the next."""


def _key_offset(doc: JsonSource, key: int, bone: str | None = None) -> int | None:
    """Offset in ``doc`` of key ``key`` (its ``"time"`` field) or of ``bone``'s rotation within it."""
    offset = doc.find(r'"time"\s*:', key, doc.find(r'"keys"'))
    if bone is None:
        return offset
    found = doc.find(re.escape(json.dumps(bone)) + r"\s*:", 0, offset)
    return offset if found is None else found


def _key_time(key, k: int, previous, header: SkeletonAnimation, doc: JsonSource) -> float:
    """Key ``k``'s time, after its fields and the previous key's time are checked."""
    fields = {"time", "rotations", "translations"} if header.translated else {"time", "rotations"}
    if not isinstance(key, dict) or set(key) != fields:
        wanted = "'time', 'rotations' and 'translations'" if header.translated else "'time' and 'rotations'"
        doc.fail(f"key {k} must be an object with exactly {wanted}", _key_offset(doc, k))
    try:
        time = check_real(key["time"], f"key {k} time", low=0.0)
    except (TypeError, ValueError) as exc:
        doc.fail(str(exc), _key_offset(doc, k))
    if previous is not None and time <= previous + TIME_TOLERANCE:
        problem = "duplicates" if abs(time - previous) <= TIME_TOLERANCE else "comes before"
        doc.fail(
            f"key {k} time {time!r} {problem} the previous key's {previous!r}; times must be strictly increasing",
            _key_offset(doc, k),
        )
    return time


def _key_rotations(key: dict, k: int, header: SkeletonAnimation, doc: JsonSource) -> dict:
    """Key ``k``'s rotation of every bone, checked: 4 finite numbers, not all zero."""
    rotations = key["rotations"]
    if not isinstance(rotations, dict):
        doc.fail(f"key {k} 'rotations' must be an object mapping bone names to [s, x, y, z]", _key_offset(doc, k))
    known = set(header.names)
    unknown = [name for name in rotations if name not in known]
    if unknown:
        doc.fail(f"key {k} has rotations for unknown bones {unknown}", _key_offset(doc, k, unknown[0]))
    absent = [name for name in header.names if name not in rotations]
    if absent:
        doc.fail(f"key {k} lacks rotations for bones {absent}", _key_offset(doc, k))
    for name in header.names:
        q, at = rotations[name], _key_offset(doc, k, name)
        if not isinstance(q, list) or len(q) != 4 or not all(_is_number(x) for x in q):
            doc.fail(f"key {k} bone {name!r}: rotation must be a list of 4 numbers [s, x, y, z], got {q!r}", at)
        if not all(math.isfinite(x) for x in q):
            doc.fail(f"key {k} bone {name!r}: rotation contains NaN or infinite values", at)
        if math.sqrt(sum(x * x for x in q)) < _ZERO_NORM:
            doc.fail(f"key {k} bone {name!r}: rotation is the zero quaternion", at)
    return {name: rotations[name] for name in header.names}


def _key_translations(key: dict, k: int, header: SkeletonAnimation, doc: JsonSource) -> dict:
    """Key ``k``'s translation of every translated bone, checked: 3 finite numbers."""
    if not header.translated:
        return {}
    moved = key["translations"]
    if not isinstance(moved, dict) or set(moved) != set(header.translated):
        doc.fail(
            f"key {k} 'translations' must map exactly the bones {list(header.translated)} to [x, y, z]",
            _key_offset(doc, k),
        )
    for name in header.translated:
        v = moved[name]
        if not isinstance(v, list) or len(v) != 3 or not all(_is_real(x) for x in v):
            doc.fail(
                f"key {k} bone {name!r}: translation must be a list of 3 finite numbers, got {v!r}",
                _key_offset(doc, k, name),
            )
    return {name: moved[name] for name in header.translated}


def _is_number(x) -> bool:
    return isinstance(x, numbers.Real) and not isinstance(x, bool)


def _is_real(x) -> bool:
    return _is_number(x) and math.isfinite(x)


def _animation_v3(data: dict, doc: JsonSource) -> SkeletonAnimation:
    """The one validator: a version 3 document's animation, its tracks checked and built."""
    _require(data, "tracks", doc)
    header = _header(data, doc)
    if not data["tracks"]:  # no keys yet
        return header
    found = {"rotation": {}, "translation": {}}
    for i, entry in enumerate(data["tracks"]):
        kind, bone, track = _track(entry, i, header, doc)
        if bone in found[kind]:
            doc.fail(f"tracks[{i}] ({kind} of {bone!r}): the bone's second {kind} track", _track_offset(doc, i))
        found[kind][bone] = track
    for kind, names in (("rotation", header.names), ("translation", header.translated)):
        missing = [name for name in names if name not in found[kind]]
        if missing:
            doc.fail(f"no {kind} tracks for the bones {missing}")
    return SkeletonAnimation.from_tracks(
        header.names,
        {name: found["rotation"][name] for name in header.names},
        {name: found["translation"][name] for name in header.translated},
        header.loop_gap,
        header.frame_time,
        header.interpolation,
    )


def _track_offset(doc: JsonSource, i: int) -> int | None:
    return doc.find(r'"bone"\s*:', i, doc.find(r'"tracks"'))


def _track(entry, i: int, header: SkeletonAnimation, doc: JsonSource) -> tuple:
    """``(path, bone, Track)`` of entry ``i`` of ``"tracks"``, its fields checked."""
    at = _track_offset(doc, i)
    if not isinstance(entry, dict):
        doc.fail(f"tracks[{i}] must be an object", at)
    bone, kind, interpolation = entry.get("bone"), entry.get("path"), entry.get("interpolation")
    where = f"tracks[{i}] ({kind} of {bone!r})"
    if kind not in ("rotation", "translation"):
        doc.fail(f"tracks[{i}] 'path' must be 'rotation' or 'translation', got {kind!r}", at)
    fields = {"bone", "path", "interpolation", "times", "values"}
    fields |= {"in_tangents", "out_tangents"} if interpolation == "cubic" else set()
    if set(entry) != fields:
        doc.fail(f"{where} must have exactly the fields {sorted(fields)}", at)
    names = header.names if kind == "rotation" else header.translated
    if bone not in names:
        doc.fail(f"{where}: not one of the {'bones' if kind == 'rotation' else 'translated bones'} {list(names)}", at)
    width = 4 if kind == "rotation" else 3
    if not isinstance(entry["times"], list) or not all(_is_real(x) for x in entry["times"]):
        doc.fail(f"{where}: 'times' must be a list of finite numbers", at)
    for field in sorted(fields - {"bone", "path", "interpolation", "times"}):
        rows = entry[field]
        if not isinstance(rows, list) or not all(
            isinstance(row, list) and len(row) == width and all(_is_real(x) for x in row) for row in rows
        ):
            doc.fail(f"{where}: {field!r} must be a list of lists of {width} finite numbers", at)
    try:
        track = Track(
            entry["times"], entry["values"], interpolation, entry.get("in_tangents"), entry.get("out_tangents")
        )
    except (TypeError, ValueError) as exc:
        doc.fail(f"{where}: {exc}", at)
    return kind, bone, track
