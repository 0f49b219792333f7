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
from skinlab.core.validation import check_real

__all__ = ["load_bvh", "save_bvh", "euler_to_quaternion", "quaternion_to_euler", "CHANNELS", "LOADERS", "SAVERS"]

CHANNELS = ("Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation")
"""The channel names a BVH file may list for a joint."""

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
@dataclass
class _Joint:
    name: str
    parent: int
    offset: np.ndarray
    channels: list = field(default_factory=list)
    end_site: np.ndarray | None = None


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


def _parse_joint(tokens: _Tokens, joints: list, parent: int, name_line) -> None:
    name, line = name_line
    if name in (j.name for j in joints):
        tokens.fail(f"duplicate joint name {name!r}", line)
    index = len(joints)
    tokens.expect("{", f"'{{' to open joint {name!r}")
    tokens.expect("OFFSET", f"OFFSET of joint {name!r}")
    joint = _Joint(name, parent, tokens.vector(f"OFFSET of {name!r}"))
    joints.append(joint)
    tokens.expect("CHANNELS", f"CHANNELS of joint {name!r}")
    word, count_line = tokens.next("the number of channels")
    if not word.isdigit() or int(word) > len(CHANNELS):
        tokens.fail(f"CHANNELS of {name!r} needs a count from 0 to {len(CHANNELS)}, found {word!r}", count_line)
    for _ in range(int(word)):
        channel, channel_line = tokens.next(f"a channel of {name!r}")
        if channel not in CHANNELS:
            tokens.fail(f"unknown channel {channel!r} of joint {name!r}; channels are {list(CHANNELS)}", channel_line)
        if channel in joint.channels:
            tokens.fail(f"channel {channel!r} listed twice for joint {name!r}", channel_line)
        joint.channels.append(channel)
    while True:
        word, line = tokens.next(f"'}}' to close joint {name!r}")
        if word == "}":
            return
        if word == "JOINT":
            _parse_joint(tokens, joints, index, tokens.next("a joint name"))
        elif word == "End":
            tokens.expect("Site", "'Site' after 'End'")
            if joint.end_site is not None:
                tokens.fail(f"joint {name!r} has a second End Site", line)
            tokens.expect("{", "'{' to open the End Site")
            tokens.expect("OFFSET", "OFFSET of the End Site")
            joint.end_site = tokens.vector(f"End Site OFFSET of {name!r}")
            tokens.expect("}", "'}' to close the End Site")
        else:
            tokens.fail(f"expected JOINT, End Site or '}}' in joint {name!r}, found {word!r}", line)


def _parse(text: str, source: str):
    """Joints, frames (f, channels) and the frame time of a BVH text."""
    motion = re.search(r"^[ \t]*MOTION\b", text, re.MULTILINE)
    head = text if motion is None else text[: motion.start()]
    numbered = [(n, line) for n, line in enumerate(head.splitlines(), start=1) if line.strip()]
    tokens = _Tokens(numbered, source)
    tokens.expect("HIERARCHY", "HIERARCHY at the start of the file")
    tokens.expect("ROOT", "ROOT")
    joints: list[_Joint] = []
    _parse_joint(tokens, joints, -1, tokens.next("the root's name"))
    word, line = tokens.peek()
    if word is not None:
        tokens.fail(f"expected MOTION after the root's closing '}}', found {word!r}", line)
    if motion is None:
        tokens.fail("the file has no MOTION section")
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
    def field(k, label):
        if k >= len(lines):
            raise ValueError(f"{source}, line {motion_line}: MOTION needs '{label}' on the next lines")
        number, line = lines[k]
        stripped = line.strip()
        if not stripped.startswith(label):
            raise ValueError(f"{source}, line {number}: expected '{label}', found {stripped!r}")
        return number, stripped[len(label) :].strip()

    number, value = field(0, "Frames:")
    if not value.isdigit():
        raise ValueError(f"{source}, line {number}: 'Frames:' needs a whole number, found {value!r}")
    count = int(value)
    number, value = field(1, "Frame Time:")
    try:
        frame_time = float(value)
    except ValueError:
        raise ValueError(f"{source}, line {number}: 'Frame Time:' needs a number, found {value!r}") from None
    if not math.isfinite(frame_time) or frame_time <= 0:
        raise ValueError(f"{source}, line {number}: 'Frame Time:' must be positive, found {value!r}")
    return count, frame_time


# ----------------------------------------------------------------------------------- loading
def _tail_vector(joints, index: int) -> np.ndarray:
    children = [j.offset for j in joints if j.parent == index]
    if children:
        return np.mean(children, axis=0)
    if joints[index].end_site is not None:
        return joints[index].end_site
    return np.zeros(3)


def _rotations(joints, frames: np.ndarray) -> np.ndarray:
    """The joints' rotations for every frame, shape (f, joints, 4), w-first.

    Joints with the same rotation order are converted together, all frames at once: their
    angle columns are gathered into one (f, joints, axes) array for one
    :func:`~skinlab.quaternion.from_euler_angles` call.
    """
    rotations = np.zeros((len(frames), len(joints), 4))
    by_order: dict = {}
    column = 0
    for index, joint in enumerate(joints):
        order = "".join(c[0] for c in joint.channels if c.endswith("rotation"))
        columns = [column + k for k, c in enumerate(joint.channels) if c.endswith("rotation")]
        column += len(joint.channels)
        if order:
            by_order.setdefault(order, []).append((index, columns))
        else:
            rotations[:, index, 0] = 1.0
    for order, members in by_order.items():
        indices = [index for index, _ in members]
        angles = np.radians(frames[:, [c for _, columns in members for c in columns]])
        rotations[:, indices] = quat.from_euler_angles(angles.reshape(len(frames), len(members), len(order)), order)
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
    skeleton = Skeleton(joints[0].offset * scale)
    tails = np.array([_tail_vector(joints, index) for index in range(len(joints))]) * scale
    lengths = np.linalg.norm(tails, axis=1)
    # every bone's frame rotation in one call; a zero-length bone has none
    frames_of = quat.from_two_vectors(BONE_DIRECTION, np.where(lengths[:, None] > 0, tails, BONE_DIRECTION))
    for index, joint in enumerate(joints):
        frame = frames_of[index] if lengths[index] > 0 else None
        parent = None if joint.parent < 0 else joints[joint.parent].name
        offset = None if parent is None else joint.offset * scale
        skeleton.add_bone(joint.name, parent, float(lengths[index]), offset=offset, frame_rotation=frame)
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
    animation = SkeletonAnimation(
        names,
        loop_gap=frame_time,
        times=np.arange(len(frames)) * frame_time,
        rotations=rotations,
        translated=translated,
        translations=np.stack(translations, axis=1) if translations else None,
        frame_time=frame_time,
    )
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
    lines = ["HIERARCHY"]
    visited = []
    _write_joint(lines, visited, skeleton, 0, 0, positioned, order)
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
    order_of = [animation.names.index(n) for n in skeleton.names]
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


def _write_joint(lines: list, visited: list, skeleton: Skeleton, index: int, depth: int, positioned, order) -> None:
    """Append joint ``index`` and its subtree to ``lines`` and their indices to ``visited``, depth first.

    ``positioned`` names the joints with position channels; ``order`` is the rotation channels'.
    """
    pad = "\t" * depth
    name = skeleton.names[index]
    kind = "ROOT" if skeleton.parents[index] < 0 else "JOINT"
    channels = (["Xposition", "Yposition", "Zposition"] if name in positioned else []) + [
        f"{axis}rotation" for axis in order
    ]
    visited.append(index)
    lines.append(f"{pad}{kind} {name}")
    lines.append(f"{pad}{{")
    lines.append(f"{pad}\tOFFSET {' '.join(_number(x) for x in skeleton.translation(name))}")
    lines.append(f"{pad}\tCHANNELS {len(channels)} {' '.join(channels)}")
    children = [c for c, p in enumerate(skeleton.parents) if p == index]
    for child in children:
        _write_joint(lines, visited, skeleton, child, depth + 1, positioned, order)
    if not children:
        end = quat.rotate(BONE_DIRECTION * skeleton.length(name), skeleton.frame_rotation(name))
        lines.append(f"{pad}\tEnd Site")
        lines.append(f"{pad}\t{{")
        lines.append(f"{pad}\t\tOFFSET {' '.join(_number(x) for x in end)}")
        lines.append(f"{pad}\t}}")
    lines.append(f"{pad}}}")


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
