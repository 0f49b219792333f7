"""Biovision BVH motion capture: a joint hierarchy with offsets, then one line of channels per frame.

:func:`load_bvh` reads a file into a :class:`~skinlab.Rig` without a mesh: a
:class:`~skinlab.Skeleton` (one bone per joint, in file order) and one
:class:`~skinlab.SkeletonAnimation` (one key per frame, named by the file's stem);
:func:`save_bvh` writes them back. :data:`LOADERS` and :data:`SAVERS` are this module's entries
of the suffix table of :mod:`skinlab.formats`. The conversions at this edge:

* A joint's ``OFFSET`` is the bone's :meth:`~skinlab.Skeleton.offset` (its head in the parent's
  joint frame); the root's is the skeleton's ``root_position``. In the rest pose every joint
  frame is the world's (every rotation is the identity).
* A joint's rotation channels, in degrees, compose in the order listed: ``Zrotation Xrotation
  Yrotation`` is ``R = Rz Rx Ry`` (column vectors). They become w-first quaternions.
* Position channels replace the matching components of the joint's ``OFFSET``; they become the
  animation's translations of that bone (root motion for the root).
* Each bone's tail, for drawing, points towards its child (the mean of its children's offsets
  when it has several, or its ``End Site``); a joint whose children sit at its origin is a
  zero-length bone. The bone's frame rotation turns ``(0, 1, 0)`` onto that direction.
* Frame ``k`` is the key at ``k * Frame Time`` seconds; ``animation.frame_time`` keeps the frame
  time and ``loop_gap`` is one frame.

Errors are ``ValueError`` naming the file and the line: a missing brace, an unknown channel, a
frame with too few numbers.
"""

from __future__ import annotations

import itertools
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from skinlab.core import quaternion as quat
from skinlab.core._io import atomic_write_text, read_regular_file
from skinlab.core.animation import SkeletonAnimation
from skinlab.core.rig import Rig
from skinlab.core.skeleton import BONE_DIRECTION, Skeleton
from skinlab.core.tracks import TIME_TOLERANCE
from skinlab.core.validation import check_real

__all__ = ["load_bvh", "save_bvh", "euler_to_quaternion", "quaternion_to_euler", "CHANNELS", "LOADERS", "SAVERS"]

CHANNELS = ("Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation")
"""The channel names a BVH file may list for a joint."""
_CHANNEL_COUNTS = {str(k) for k in range(len(CHANNELS) + 1)}
_PLAIN_CHANNELS = {
    channels: channels
    for channels in [()]
    + [
        tuple(positions + rotations)
        for positions in ([], ["Xposition", "Yposition", "Zposition"])
        for rotations in map(list, itertools.permutations(["Xrotation", "Yrotation", "Zrotation"]))
    ]
}
"""The channel lists the fast reader takes (none; three rotations; three positions, then three
rotations): what files write. Any other valid list is read by the careful reader."""
MAX_FRAME_TIME = 3600.0
"""The longest ``Frame Time:`` read, in seconds (an hour per frame); the shortest is
:data:`~skinlab.core.tracks.TIME_TOLERANCE` (shorter frames would be one key)."""

# ---------------------------------------------------------------------------- Euler angles
euler_to_quaternion = quat.from_euler_angles
"""The core's :func:`skinlab.quaternion.from_euler_angles` under its BVH name: the rotation of a
joint's angles in the order its channels list them."""

quaternion_to_euler = quat.to_euler_angles
"""The core's :func:`skinlab.quaternion.to_euler_angles` under its BVH name, the inverse of
:func:`euler_to_quaternion`."""


def _check_order(order) -> None:
    """A BVH joint lists each rotation channel once: ``order`` must be a permutation of ``XYZ``."""
    if not isinstance(order, str):
        raise TypeError(f"order: expected a string such as 'ZXY', got {type(order).__name__}")
    if sorted(order) != ["X", "Y", "Z"]:
        raise ValueError(f"order: expected a permutation of 'XYZ', got {order!r}")


# ---------------------------------------------------------------------------------- parsing
@dataclass(slots=True)
class _Joint:
    name: str
    parent: int
    offset: np.ndarray
    channels: list = field(default_factory=list)
    end_site: np.ndarray | None = None
    line: int = 0


class _Tokens:
    """The hierarchy's words with their line numbers, read one at a time."""

    def __init__(self, lines, source: str):
        self.source = source
        self.words = [(word, number) for number, line in lines for word in line.split()]
        self.position = 0
        self.last_line = lines[-1][0] if lines else 1

    def fail(self, message: str, line: int | None = None):
        raise ValueError(f"{self.source}, line {self.last_line if line is None else line}: {message}")

    def peek(self):
        return self.words[self.position] if self.position < len(self.words) else (None, self.last_line)

    def next(self, what: str):
        word, line = self.peek()
        if word is None:
            self.fail(f"the file ends where {what} was expected")
        self.position += 1
        return word, line

    def expect(self, wanted: str, what: str | None = None) -> int:
        word, line = self.next(what or repr(wanted))
        if word != wanted:
            self.fail(f"expected {what or repr(wanted)}, found {word!r}", line)
        return line

    def number(self, what: str) -> float:
        word, line = self.next(what)
        try:
            value = float(word)
        except ValueError:
            self.fail(f"{what} must be a number, found {word!r}", line)
        if not math.isfinite(value):
            self.fail(f"{what} must be finite, found {word!r}", line)
        return value

    def vector(self, what: str) -> np.ndarray:
        return np.array([self.number(f"{what} {axis}") for axis in "xyz"])


def _open_joint(tokens: _Tokens, joints: list, names: set, parent: int) -> None:
    """Read a joint's name, ``{``, ``OFFSET`` and ``CHANNELS`` (after its ``ROOT`` or ``JOINT``) into ``joints``."""
    name, line = tokens.next("a joint name")
    if name in names:
        tokens.fail(f"duplicate joint name {name!r}", line)
    names.add(name)
    tokens.expect("{", f"'{{' to open joint {name!r}")
    tokens.expect("OFFSET", f"OFFSET of joint {name!r}")
    joint = _Joint(name, parent, tokens.vector(f"OFFSET of {name!r}"), line=line)
    joints.append(joint)
    tokens.expect("CHANNELS", f"CHANNELS of joint {name!r}")
    word, count_line = tokens.next("the number of channels")
    if word not in _CHANNEL_COUNTS:
        tokens.fail(f"CHANNELS of {name!r} needs a count from 0 to {len(CHANNELS)}, found {word!r}", count_line)
    for _ in range(int(word)):
        channel, channel_line = tokens.next(f"a channel of {name!r}")
        if channel not in CHANNELS:
            tokens.fail(f"unknown channel {channel!r} of joint {name!r}; channels are {list(CHANNELS)}", channel_line)
        if channel in joint.channels:
            tokens.fail(f"channel {channel!r} listed twice for joint {name!r}", channel_line)
        joint.channels.append(channel)


def _parse_hierarchy(tokens: _Tokens) -> list:
    """The joints from the root's name to its closing brace, in file order (parents first).

    Iterative: the open joints are a stack, so a hierarchy nested 100,000 deep reads as any other.
    """
    joints: list[_Joint] = []
    names: set = set()
    _open_joint(tokens, joints, names, -1)
    open_joints = [0]
    while open_joints:
        joint = joints[open_joints[-1]]
        word, line = tokens.next(f"'}}' to close joint {joint.name!r}")
        if word == "}":
            open_joints.pop()
        elif word == "JOINT":
            _open_joint(tokens, joints, names, open_joints[-1])
            open_joints.append(len(joints) - 1)
        elif word == "End":
            tokens.expect("Site", "'Site' after 'End'")
            if joint.end_site is not None:
                tokens.fail(f"joint {joint.name!r} has a second End Site", line)
            tokens.expect("{", "'{' to open the End Site")
            tokens.expect("OFFSET", "OFFSET of the End Site")
            joint.end_site = tokens.vector(f"End Site OFFSET of {joint.name!r}")
            tokens.expect("}", "'}' to close the End Site")
        else:
            tokens.fail(f"expected JOINT, End Site or '}}' in joint {joint.name!r}, found {word!r}", line)
    return joints


def _hierarchy(head: str, source: str) -> list:
    """The joints of the text before ``MOTION``: read fast (:func:`_read_plain_hierarchy`), or,
    where that gives up, word by word with line numbers, naming the line of the fault."""
    joints = _read_plain_hierarchy(head.split())
    if joints is not None:
        return joints
    tokens = _Tokens([(n, line) for n, line in enumerate(head.split("\n"), start=1) if line.strip()], source)
    tokens.expect("HIERARCHY", "HIERARCHY at the start of the file")
    tokens.expect("ROOT", "ROOT")
    joints = _parse_hierarchy(tokens)
    word, line = tokens.peek()
    if word is not None:
        tokens.fail(f"expected MOTION after the root's closing '}}', found {word!r}", line)
    return joints


def _read_plain_hierarchy(words: list) -> list | None:
    """The joints of a well-formed hierarchy's ``words``, in about a tenth of :func:`_parse_hierarchy`'s
    time (a joint's header is sliced out whole); ``None`` at anything else, for the careful reader to name."""
    if words[:2] != ["HIERARCHY", "ROOT"]:
        return None
    joints, names, open_joints, i = [], set(), [], 1
    try:
        while True:
            word = words[i]
            if word == ("JOINT" if open_joints else "ROOT"):
                name, count = words[i + 1], words[i + 8]
                if name in names or words[i + 2] != "{" or words[i + 3] != "OFFSET" or words[i + 7] != "CHANNELS":
                    return None
                if count not in _CHANNEL_COUNTS:
                    return None
                channels = _PLAIN_CHANNELS.get(tuple(words[i + 9 : i + 9 + int(count)]))
                if channels is None:
                    return None
                names.add(name)  # the offset is its words' index until _plain_numbers reads them
                joints.append(_Joint(name, open_joints[-1] if open_joints else -1, i + 4, channels))
                open_joints.append(len(joints) - 1)
                i += 9 + int(count)
            elif word == "End" and open_joints and joints[open_joints[-1]].end_site is None:
                if words[i + 1 : i + 4] != ["Site", "{", "OFFSET"] or words[i + 7] != "}":
                    return None
                joints[open_joints[-1]].end_site = i + 4
                i += 8
            elif word == "}" and open_joints:
                open_joints.pop()
                i += 1
                if not open_joints:
                    break
            else:
                return None
    except IndexError:
        return None
    return _plain_numbers(joints, words) if i == len(words) else None


def _plain_numbers(joints: list, words: list) -> list | None:
    """``joints`` with their offsets and End Sites (the index of their first word, as read) as
    finite numbers; ``None`` if one is not. (Few objects per joint: the garbage collector's
    passes over them cost more than the reading.)"""
    ends = [j for j in joints if j.end_site is not None]
    starts = [j.offset for j in joints] + [j.end_site for j in ends]
    try:
        values = np.array([words[k + axis] for k in starts for axis in (0, 1, 2)], dtype=np.float64).reshape(-1, 3)
    except ValueError:
        return None
    if not np.isfinite(values).all():
        return None
    for joint, row in zip(joints, values[: len(joints)]):
        joint.offset = row
    for joint, row in zip(ends, values[len(joints) :]):
        joint.end_site = row
    return joints


def _parse(text: str, source: str):
    """Joints, frames (f, channels) and the frame time of a BVH text."""
    text = text.replace("\r\n", "\n").replace("\r", "\n")  # (old Mac files end lines with CR alone)
    motion = re.search(r"^[ \t]*MOTION\b", text, re.MULTILINE)
    head = text if motion is None else text[: motion.start()]
    joints = _hierarchy(head, source)
    if motion is None:
        raise ValueError(f"{source}, line {head.rstrip().count(chr(10)) + 1}: the file has no MOTION section")
    motion_line = head.count("\n") + 1
    lines = text[motion.end() :].splitlines()
    if lines and lines[0].strip():
        raise ValueError(f"{source}, line {motion_line}: MOTION must stand alone on its line")
    header, k = [], 1
    while len(header) < 2 and k < len(lines):  # 'Frames:' and 'Frame Time:', blank lines between allowed
        if lines[k].strip():
            header.append((motion_line + k, lines[k]))
        k += 1
    frame_count, frame_time = _motion_header(header, source, motion_line)
    end = len(lines)
    while end > k and not lines[end - 1].strip():  # trailing blank lines
        end -= 1
    rows = _NumberedLines(lines, k, end, motion_line)
    width = sum(len(j.channels) for j in joints)
    if len(rows) < frame_count:
        last = rows[-1][0] if len(rows) else header[1][0]
        raise ValueError(f"{source}, line {last}: 'Frames: {frame_count}' but the file has {len(rows)} frames")
    if len(rows) > frame_count:
        raise ValueError(f"{source}, line {rows[frame_count][0]}: more frames than 'Frames: {frame_count}'")
    if frame_count == 0:
        raise ValueError(f"{source}, line {header[0][0]}: 'Frames: 0'; a motion needs at least one frame")
    try:
        frames = np.loadtxt(lines[k:end], dtype=np.float64, ndmin=2, comments=None)
    except ValueError:
        frames = None
    if frames is None or frames.shape != (frame_count, width):
        _locate_bad_frame(rows, width, source)
    if not np.all(np.isfinite(frames)):
        bad = int(np.argwhere(~np.isfinite(frames))[0, 0])
        raise ValueError(f"{source}, line {rows[bad][0]}: the frame has NaN or infinite values")
    return joints, frames, frame_time


class _NumberedLines:
    """``lines[start:end]`` as ``(line number, text)`` pairs, made only when one is looked at."""

    def __init__(self, lines: list, start: int, end: int, first_number: int):
        self.lines, self.start, self.end, self.first = lines, start, end, first_number

    def __len__(self) -> int:
        return self.end - self.start

    def __getitem__(self, k: int):
        k = k + len(self) if k < 0 else k
        return self.first + self.start + k, self.lines[self.start + k]

    def __iter__(self):
        return (self[k] for k in range(len(self)))


def _locate_bad_frame(rows, width: int, source: str):
    """Raise the error that names the first frame line with the wrong count or a non-number."""
    for number, line in rows:
        values = line.split()
        if not values:
            raise ValueError(f"{source}, line {number}: a blank line among the frames")
        if len(values) != width:
            few = "too few" if len(values) < width else "too many"
            raise ValueError(f"{source}, line {number}: a frame with {few} numbers ({len(values)}, expected {width})")
        for value in values:
            try:
                float(value)
            except ValueError:
                raise ValueError(f"{source}, line {number}: {value!r} is not a number") from None
    raise ValueError(f"{source}, line {rows[0][0] if rows else 1}: the frames could not be read")


def _motion_header(lines, source: str, motion_line: int):
    """``Frames:`` (ASCII digits) and ``Frame Time:`` (seconds, from just above
    :data:`~skinlab.core.tracks.TIME_TOLERANCE` to :data:`MAX_FRAME_TIME`), checked."""

    def field(k, label):
        if k >= len(lines):
            raise ValueError(f"{source}, line {motion_line}: MOTION needs '{label}' on the next lines")
        number, line = lines[k]
        found = re.fullmatch(r"\s*" + label.replace(" ", r"\s+") + r"(.*)", line)
        if found is None:
            raise ValueError(f"{source}, line {number}: expected '{label}', found {line.strip()!r}")
        return number, found.group(1).strip()

    number, value = field(0, "Frames:")
    if not re.fullmatch(r"[0-9]{1,12}", value):
        raise ValueError(f"{source}, line {number}: 'Frames:' needs a whole number, found {value[:40]!r}")
    count = int(value)
    number, value = field(1, "Frame Time:")
    try:
        frame_time = float(value)
    except ValueError:
        raise ValueError(f"{source}, line {number}: 'Frame Time:' needs a number, found {value[:40]!r}") from None
    if not math.isfinite(frame_time) or frame_time <= 0:
        raise ValueError(f"{source}, line {number}: 'Frame Time:' must be positive, found {value!r}")
    if not TIME_TOLERANCE < frame_time <= MAX_FRAME_TIME:
        raise ValueError(
            f"{source}, line {number}: 'Frame Time:' {value!r} is outside {TIME_TOLERANCE:g}..{MAX_FRAME_TIME:g} s"
        )
    return count, frame_time


# ----------------------------------------------------------------------------------- loading
def _skeleton(joints: list, scale: float, source: str) -> Skeleton:
    """The rest skeleton of the parsed joints (module documentation), in one pass over arrays."""
    n = len(joints)
    parents = np.array([j.parent for j in joints], dtype=np.int64)
    children = np.bincount(parents[1:], minlength=n)
    slots = (parents[1:, None] * 3 + np.arange(3)).ravel()
    with np.errstate(over="ignore", invalid="ignore"):  # (an overflow is refused below)
        offsets = np.array([j.offset for j in joints]) * scale
        tails = np.bincount(slots, offsets[1:].ravel(), minlength=3 * n).reshape(n, 3)
        tails /= np.maximum(children, 1)[:, None]
        ends = [k for k in np.flatnonzero(children == 0).tolist() if joints[k].end_site is not None]
        if ends:  # a leaf points at its End Site (none: a zero-length bone)
            tails[ends] = np.array([joints[k].end_site for k in ends]) * scale
        lengths = np.sqrt(np.einsum("ij,ij->i", tails, tails))
    bad = ~(np.isfinite(offsets).all(axis=1) & np.isfinite(lengths))
    if bad.any():
        joint = joints[int(np.argmax(bad))]
        where = f"{source}, line {joint.line}" if joint.line else source
        raise ValueError(f"{where}: joint {joint.name!r}: its offsets times scale {scale!r} overflow")
    drawn = lengths > 0
    frames = np.tile(quat.identity(), (n, 1))
    frames[drawn] = quat.from_two_vectors(BONE_DIRECTION, tails[drawn])
    names = [j.name for j in joints]
    # Checked here and by the parser: names unique (refused with their line) whitespace-free
    # words, parents earlier joints (the root first), offsets and lengths finite, unit frames.
    return Skeleton.from_arrays(
        names, parents.tolist(), lengths, np.tile(quat.identity(), (n, 1)), offsets, frames, offsets[0], validate=False
    )


def _rotations(joints, frames: np.ndarray) -> np.ndarray:
    """The joints' rotations for every frame, shape (f, joints, 4), w-first.

    Joints with the same rotation order are converted together, all frames at once: their
    angle columns are gathered into one (f, joints, axes) array for one
    :func:`~skinlab.quaternion.from_euler_angles` call.
    """
    rotations = np.zeros((len(frames), len(joints), 4))
    by_order: dict = {}
    layouts: dict = {}  # a joint's channels -> its rotation order and their columns among them (few distinct)
    column = 0
    for index, joint in enumerate(joints):
        key = tuple(joint.channels)
        if key not in layouts:
            layouts[key] = (
                "".join(c[0] for c in key if c.endswith("rotation")),
                [k for k, c in enumerate(key) if c.endswith("rotation")],
            )
        order, columns = layouts[key]
        if order:
            by_order.setdefault(order, ([], []))
            by_order[order][0].append(index)
            by_order[order][1].extend(column + k for k in columns)
        else:
            rotations[:, index, 0] = 1.0
        column += len(key)
    for order, (indices, columns) in by_order.items():
        angles = np.radians(frames[:, columns])
        rotations[:, indices] = quat.from_euler_angles(angles.reshape(len(frames), len(indices), len(order)), order)
    return rotations


def load_bvh(path, scale: float = 1.0) -> Rig:
    """Read a BVH motion capture file into a rig without a mesh.

    Parameters
    ----------
    path : str or os.PathLike
    scale : float
        Multiplies every offset and position (e.g. ``0.01`` for centimetres to metres);
        default 1, the file's units.

    Returns
    -------
    Rig
        ``skeleton``: one bone per joint, in file order, named as in the file, in the rest pose
        (every rotation the identity); offsets and frame rotations as described in the module
        documentation. ``animations``: one, named by the file's stem (also :attr:`Rig.animation`),
        with one key per frame at ``k * frame_time``, :attr:`~SkeletonAnimation.frame_time`
        set, ``loop_gap`` one frame, and translations for the joints with position channels.
        For one release the rig also unpacks as the ``(skeleton, animation)`` pair this
        function returned before, with a ``DeprecationWarning``.

    Raises
    ------
    ValueError
        A malformed file; the message names the file and the line.
    """
    scale = check_real(scale, "scale", positive=True)
    path = Path(path)
    raw = read_regular_file(path)
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    joints, frames, frame_time = _parse(text, str(path))
    skeleton = _skeleton(joints, scale, str(path))
    names = [j.name for j in joints]
    rotations = _rotations(joints, frames)
    translated, translations = [], []
    column = 0
    for joint in joints:
        if any(c.endswith("position") for c in joint.channels):
            moved = np.tile(joint.offset, (len(frames), 1))
            for axis, letter in enumerate("XYZ"):
                if f"{letter}position" in joint.channels:
                    moved[:, axis] = frames[:, column + joint.channels.index(f"{letter}position")]
            translated.append(joint.name)
            translations.append(moved * scale)
        column += len(joint.channels)
    try:
        animation = SkeletonAnimation(
            names,
            loop_gap=frame_time,
            times=np.arange(len(frames)) * frame_time,
            rotations=rotations,
            translated=translated,
            translations=np.stack(translations, axis=1) if translations else None,
            frame_time=frame_time,
        )
    except ValueError as exc:  # positions that overflow at this scale
        raise ValueError(f"{path}: the motion: {exc}") from None
    return Rig(skeleton=skeleton, animations={path.stem: animation})


# ------------------------------------------------------------------------------------ saving
def _number(x: float) -> str:
    return f"{float(x) + 0.0:.10g}"


def save_bvh(path, skeleton: Skeleton, animation: SkeletonAnimation | None = None, order: str = "ZYX") -> Path:
    """Write a skeleton and its motion as BVH, atomically.

    Parameters
    ----------
    path : str or os.PathLike
    skeleton : Skeleton
        Its joints, in bone order; a joint's ``OFFSET`` is :meth:`Skeleton.translation` (the
        root's is its ``root_position``); a leaf bone's tail becomes its ``End Site``.
    animation : SkeletonAnimation, optional
        One frame per key, so its keys must be evenly spaced (like a loaded clip's); the
        frame time is :attr:`~SkeletonAnimation.frame_time`, or the key spacing. Without it,
        one frame of the skeleton's current rotations. Bones the animation translates (and
        the root, always) get position channels.
    order : str
        The rotation channels' order for every joint, a permutation of ``"XYZ"``.

    Returns
    -------
    pathlib.Path

    Notes
    -----
    BVH has no tails of its own: a bone with children is drawn towards them when read back,
    whatever its length was.
    """
    if not isinstance(skeleton, Skeleton):
        raise TypeError(f"skeleton: expected a skinlab.Skeleton, got {type(skeleton).__name__}")
    if animation is not None and not isinstance(animation, SkeletonAnimation):
        raise TypeError(f"animation: expected a skinlab.SkeletonAnimation, got {type(animation).__name__}")
    _check_order(order)
    rotations, moving, translations, frame_time = _frames_to_write(skeleton, animation)
    positioned = {skeleton.names[0]}.union(moving)
    lines, visited = _hierarchy_lines(skeleton, positioned, order)
    angles = np.degrees(quaternion_to_euler(rotations, order))
    columns = []
    for index in visited:
        name = skeleton.names[index]
        if name in moving:
            columns.append(translations[:, moving[name]])
        elif name in positioned:
            columns.append(np.tile(skeleton.translation(name), (len(rotations), 1)))
        columns.append(angles[:, index])
    table = np.concatenate(columns, axis=1)
    lines += ["MOTION", f"Frames: {len(table)}", f"Frame Time: {_number(frame_time)}"]
    lines += [" ".join(_number(x) for x in row) for row in table]
    return atomic_write_text(path, "\n".join(lines) + "\n")


def _frames_to_write(skeleton: Skeleton, animation: SkeletonAnimation | None):
    """What :func:`save_bvh` writes per frame: the rotations ``(frames, bones, 4)`` in the
    skeleton's bone order, ``{translated bone: its column}``, their translations
    ``(frames, translated, 3)`` and the frame time in seconds."""
    if animation is None:
        return skeleton.rotations[None], {}, np.zeros((1, 0, 3)), 1.0 / 30.0
    if set(animation.names) != set(skeleton.names):
        raise ValueError("animation: its bones differ from the skeleton's")
    index_of = {name: k for k, name in enumerate(animation.names)}
    order_of = [index_of[n] for n in skeleton.names]
    frame_time = animation.frame_time
    steps = np.diff(animation.times)
    if frame_time is None:
        frame_time = float(steps[0]) if len(steps) else 1.0 / 30.0
    if len(steps) and not np.allclose(steps, frame_time, rtol=1e-9, atol=1e-12):
        raise ValueError(
            f"animation: BVH frames are evenly spaced; the keys are not {frame_time!r} s apart "
            "(resample the animation first)"
        )
    moving = {name: k for k, name in enumerate(animation.translated)}
    return animation.rotations[:, order_of], moving, animation.translations, frame_time


MAX_INDENT = 32
"""The deepest indentation :func:`save_bvh` writes (one tab per level): deeper joints are written
at this indentation, so that a long chain's file grows linearly with its joints."""


def _hierarchy_lines(skeleton: Skeleton, positioned, order: str) -> tuple:
    """The ``HIERARCHY`` section's lines of ``skeleton`` and the joints in the order written
    (depth first, children in bone order), without recursion.

    ``positioned`` names the joints with position channels; ``order`` is the rotation channels'.
    """
    parents, names = skeleton.parents, skeleton.names
    children: list = [[] for _ in names]
    for child, parent in enumerate(parents[1:], start=1):
        children[parent].append(child)
    translations = [skeleton.translation(name) for name in names]
    lines, visited = ["HIERARCHY"], []
    stack = [(0, 0, True)]  # (joint, depth, opening: else closing)
    while stack:
        index, depth, opening = stack.pop()
        pad = "\t" * min(depth, MAX_INDENT)
        if not opening:
            if not children[index]:
                end = quat.rotate(BONE_DIRECTION * skeleton.length(names[index]), skeleton.frame_rotation(names[index]))
                lines += [
                    f"{pad}\tEnd Site",
                    f"{pad}\t{{",
                    f"{pad}\t\tOFFSET {' '.join(map(_number, end))}",
                    f"{pad}\t}}",
                ]
            lines.append(f"{pad}}}")
            continue
        name = names[index]
        channels = (["Xposition", "Yposition", "Zposition"] if name in positioned else []) + [
            f"{axis}rotation" for axis in order
        ]
        visited.append(index)
        lines.append(f"{pad}{'ROOT' if parents[index] < 0 else 'JOINT'} {name}")
        lines.append(f"{pad}{{")
        lines.append(f"{pad}\tOFFSET {' '.join(map(_number, translations[index]))}")
        lines.append(f"{pad}\tCHANNELS {len(channels)} {' '.join(channels)}")
        stack.append((index, depth, False))
        stack += [(child, depth + 1, True) for child in reversed(children[index])]
    return lines, visited


def _save_rig(path, rig: Rig, order: str = "ZYX") -> Path:
    """Write a rig that is a skeleton and at most one animation as BVH."""
    if rig.skeleton is None or not set(rig.parts) <= {"skeleton", "animations"} or len(rig.animations) > 1:
        raise ValueError(
            f"rig: a BVH file holds a skeleton and at most one animation, and the rig for {str(path)!r} has "
            f"{list(rig.parts)} ({len(rig.animations)} animations)"
        )
    return save_bvh(path, rig.skeleton, next(iter(rig.animations.values()), None), order)


LOADERS = {".bvh": load_bvh}
"""This module's entries of the suffix table (:data:`skinlab.formats.LOADERS`)."""

SAVERS = {".bvh": _save_rig}
"""This module's entries of the suffix table (:data:`skinlab.formats.SAVERS`)."""
