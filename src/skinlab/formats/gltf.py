"""glTF 2.0 skinned models: ``.gltf`` (embedded or external buffers) and ``.glb``.

:func:`load_gltf` turns one skin of a file into a :class:`Rig`: the skinned mesh, a
:class:`~skinlab.Skeleton` with one bone per joint (in ``skin.joints`` order, parents first), a
:class:`~skinlab.Binding` from ``JOINTS_n``/``WEIGHTS_n`` and the inverse bind matrices, and the
file's animations as :class:`~skinlab.SkeletonAnimation` objects.

The conversions at this edge (glTF is right-handed, Y up, metres, like skinlab):

* Quaternions are ``(x, y, z, w)`` in the file and w-first ``(w, x, y, z)`` here; matrices are
  column-major in the file.
* A joint's node rotation is the bone's rotation, its translation the bone's offset (the head in
  the parent joint's frame); non-joint nodes between two joints are folded into the child, the
  transforms of the nodes above the root joint into the root. The skinned mesh node's own
  transform is ignored, as the specification says.
* Static scale, uniform or not, on joints and on any node above them is honoured. Where no
  uneven scale sits above a joint, the skeleton is rigid: each joint's world matrix in the file
  is written as a rigid joint frame (the skeleton's) times a static linear map; that map goes
  into the children's offsets and the bone-local copies, and a stretch the inverse bind matrices
  leave on every joint alike (an armature scaled 0.01 with unscaled inverse binds) into the
  mesh, so that ``"lbs"`` and ``"palette"`` give the specification's positions (``"dqs"`` blends
  the same joints and bone-local copies its own way). An uneven scale above a joint shears that
  joint's frame as it turns, which rigid joints cannot follow; a file with one gives an
  **affine** skeleton instead: every bone keeps its node's scale as its linear map and the
  stretch of the non-joint nodes above it as its pre-linear map
  (:meth:`~skinlab.Skeleton.linear`, :meth:`~skinlab.Skeleton.pre_linear`), forward kinematics
  gives the file's world matrices (:meth:`~skinlab.Pose.joint_matrices`, with
  :attr:`~skinlab.Pose.linear`) in every pose, the bind pose's joint matrices are the inverse
  bind matrices' inverses and the mesh is the file's; ``"lbs"`` and ``"palette"`` then give the
  specification's positions in every pose, while ``"dqs"``, :func:`~skinlab.skin_reference`,
  the GPU's quaternion shaders and :func:`save_gltf` refuse it naming the method. Animated scale
  is refused naming the node and the channel; so is a static scale float64 cannot skin
  through: world axes that could differ more than 1e8 times, or a skinned vertex that could
  reach 1e300 in some pose (a bound from the chain's scales, ``skins[i].joints``).
* Each joint's bone, drawn from its head, points towards its children (their mean) or, for a
  leaf, on in its parent's direction at half the parent's length; a frame rotation turns the
  joint's frame so that the bone points along ``(0, 1, 0)``.
* The binding's bind pose is the inverse of the inverse bind matrices (the identity when the
  skin has none; with static scale in a rigid skeleton, the rigid part of the inverse of the
  joint's static linear map times its inverse bind matrix); a vertex's bone-local copy is that
  product applied to the rest vertex (in an affine skeleton, the bind pose's rigid part applied
  to it). Weights are renormalized; more than four influences keep the four largest.
* Each animation keeps the file's timing: every joint's rotation and translation channel
  becomes a :class:`~skinlab.core.tracks.Track` with the channel's own key times, values and
  interpolation (STEP as ``"step"``, LINEAR as ``"slerp"`` for rotations and ``"linear"`` for
  translations, CUBICSPLINE as ``"cubic"`` with its in- and out-tangents), so sampling at any
  time gives what the specification's sampler gives; each track is clamped before its first
  key and after its last. A joint without a rotation channel keeps its rest rotation.

Bad files raise ``ValueError`` naming the place in the file (``accessors[3].count``,
``skins[0].joints[7]``).

:func:`save_gltf` writes the other way: one node per bone (its joint frame: the bone's rotation
and :meth:`~skinlab.Skeleton.translation`), the skin's inverse bind matrices from the binding's
bind pose, the mesh with ``JOINTS_0``/``WEIGHTS_0``, and each animation's tracks as samplers
with their own key times (one input accessor per distinct times): LINEAR, STEP for ``"step"``,
CUBICSPLINE with the tangents for ``"cubic"``; a looping animation's ``loop_gap`` becomes keys
that close the cycle (each track held to the last key time, then back to its first value). What
it writes passes the Khronos validator without errors or warnings. It writes rigid rigs only: a
skeleton with (pre-)linear maps is refused with a ``ValueError`` (a node's TRS cannot hold a
general linear map).
"""

from __future__ import annotations

import base64
import binascii
import json
import math
import struct
import warnings
from pathlib import Path
from typing import NamedTuple
from urllib.parse import unquote

import numpy as np
import orjson
import pybase64

from skinlab._version import __version__
from skinlab.core import quaternion as quat
from skinlab.core._io import atomic_write_bytes
from skinlab.core.animation import SkeletonAnimation
from skinlab.core.binding import MAX_BONES_PER_VERTEX, Binding
from skinlab.core.mesh import Mesh, compute_normals
from skinlab.core.rig import Rig
from skinlab.core.skeleton import Pose, Skeleton, _polar
from skinlab.core.tracks import TIME_TOLERANCE, Track
from skinlab.core.validation import check_instance

__all__ = ["Rig", "load_gltf", "save_gltf", "GLB_MAGIC"]

GLB_MAGIC = b"glTF"
_CHUNK_JSON = 0x4E4F534A
_CHUNK_BIN = 0x004E4942
_COMPONENTS = {
    k: np.dtype(v) for k, v in {5120: "<i1", 5121: "<u1", 5122: "<i2", 5123: "<u2", 5125: "<u4", 5126: "<f4"}.items()
}
_NORMALIZE = {5120: 127.0, 5121: 255.0, 5122: 32767.0, 5123: 65535.0}
_WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
_NUMBER_TYPES = {int, float}
"""The Python types of JSON numbers (``bool`` is not one)."""
_SCALE_TOLERANCE = 1e-5
"""Relative spread of a scale's components (or an animated scale's values) still read as uniform/static."""
_BIND_SCALE_TOLERANCE = 1e-6
"""How far from the identity the stretch the inverse bind matrices leave may be before the mesh is scaled by it."""
_METHODS = {
    "rotation": {"STEP": "step", "LINEAR": "slerp", "CUBICSPLINE": "cubic"},
    "translation": {"STEP": "step", "LINEAR": "linear", "CUBICSPLINE": "cubic"},
    "scale": {"STEP": "step", "LINEAR": "linear", "CUBICSPLINE": "cubic"},
}
"""The Track interpolation of each glTF sampler interpolation, by the channel's path."""
_PATHS = ("translation", "rotation", "scale", "weights")
"""The glTF animation channel paths."""
_ZERO_QUATERNION = 1e-6
"""A rotation key shorter than this is the zero quaternion (no rotation to normalise to)."""
_UNEVEN = 1e8
"""Largest ratio of the longest to the shortest axis of an affine skeleton's world matrices (any pose)."""
_REACH = 1e300
"""Largest bind-pose joint coordinate read: the bone-local copies ``rotate(p - B, q*)`` stay finite."""


class _File:
    """A parsed glTF document with its buffers; every lookup names its place when it fails."""

    def __init__(self, path: Path):
        self.path = path
        self.source = str(path)
        raw = path.read_bytes()
        binary = None
        if raw[:4] == GLB_MAGIC or path.suffix.lower() == ".glb":
            text, binary = self._glb(raw)
        else:
            try:
                text = raw.decode("utf-8-sig")
            except UnicodeDecodeError:
                self.fail("the file is neither UTF-8 JSON nor a GLB container")
        try:
            self.doc = orjson.loads(text)
        except orjson.JSONDecodeError as exc:
            if exc.msg.startswith("depth limit"):
                self.fail("the JSON is nested too deeply")
            self.fail(f"line {exc.lineno}: malformed JSON ({exc.msg})")
        if not isinstance(self.doc, dict):
            self.fail("the top level must be a JSON object")
        asset = self.doc.get("asset")
        version = asset.get("version") if isinstance(asset, dict) else None
        if not isinstance(version, str) or not version.startswith("2."):
            self.fail(f"asset.version: this reader reads glTF 2.x, the file says {version!r}")
        self.binary = binary
        self._lists: dict = {}
        self._buffers: dict = {}
        self._views: dict = {}
        self._accessors: dict = {}
        self._float_views: dict = {}
        self._float_slices: dict = {}
        self._unit_blocks: dict = {}
        self._key_times: dict = {}

    def fail(self, message: str):
        raise ValueError(f"{self.source}: {message}")

    def _glb(self, raw: bytes):
        if len(raw) < 12 or raw[:4] != GLB_MAGIC:
            self.fail(f"GLB header: magic is {raw[:4]!r}, expected {GLB_MAGIC!r}")
        version, length = struct.unpack_from("<II", raw, 4)
        if version != 2:
            self.fail(f"GLB header: container version {version}, expected 2")
        if length != len(raw):
            self.fail(f"GLB header: length says {length} bytes, the file has {len(raw)}")
        chunks, offset = [], 12
        while offset < length:
            if offset + 8 > length:
                self.fail(f"GLB chunk {len(chunks)}: header truncated at byte {offset}")
            size, kind = struct.unpack_from("<II", raw, offset)
            if offset + 8 + size > length:
                self.fail(f"GLB chunk {len(chunks)}: length {size} runs past the end of the file")
            chunks.append((kind, raw[offset + 8 : offset + 8 + size]))
            offset += 8 + size
        if not chunks or chunks[0][0] != _CHUNK_JSON:
            self.fail("GLB chunk 0: must be the JSON chunk")
        binary = next((data for kind, data in chunks[1:] if kind == _CHUNK_BIN), None)
        try:
            return chunks[0][1].decode("utf-8"), binary
        except UnicodeDecodeError:
            self.fail("GLB chunk 0: the JSON chunk is not UTF-8")

    # ------------------------------------------------------------------ generic lookups
    def items(self, key: str) -> list:
        if key in self._lists:
            return self._lists[key]
        value = self.doc.get(key, [])
        if type(value) is not list:
            self.fail(f"{key}: must be a list")
        self._lists[key] = value
        return value

    def item(self, key: str, index, where: str) -> dict:
        items = self.items(key)
        if type(index) is not int or not 0 <= index < len(items):
            self.fail(f"{where}: {index!r} is not an index into {key} (0..{len(items) - 1})")
        value = items[index]
        if type(value) is not dict:
            self.fail(f"{key}[{index}]: must be an object")
        return value

    def integer(self, obj: dict, key: str, where: str, default=None, low: int = 0) -> int:
        value = obj.get(key, default)
        if type(value) is not int or value < low:
            self.fail(f"{where}.{key}: expected an integer >= {low}, got {value!r}")
        return value

    def floats(self, obj: dict, key: str, where: str, count: int, default: tuple) -> tuple:
        """``obj[key]``, ``count`` finite JSON numbers, as a tuple of floats (``default`` when absent)."""
        if key not in obj:
            return default
        value = obj[key]
        if type(value) is not list or len(value) != count or not set(map(type, value)) <= _NUMBER_TYPES:
            self.fail(f"{where}.{key}: expected {count} numbers, got {value!r}")
        try:
            numbers = tuple(map(float, value))
        except OverflowError:
            self.fail(f"{where}.{key}: an integer is too large for a float")
        if not all(map(math.isfinite, numbers)):
            self.fail(f"{where}.{key}: contains NaN or infinite values")
        return numbers

    # ------------------------------------------------------------------------ buffers
    def buffer(self, index: int, where: str) -> bytes:
        if index in self._buffers:
            return self._buffers[index]
        buffer = self.item("buffers", index, where)
        name = f"buffers[{index}]"
        length = self.integer(buffer, "byteLength", name, low=1)
        uri = buffer.get("uri")
        if uri is None:
            if index != 0 or self.binary is None:
                self.fail(f"{name}.uri: missing, and only buffer 0 of a GLB may use the BIN chunk")
            data = self.binary
        elif type(uri) is not str:
            self.fail(f"{name}.uri: must be a string")
        elif uri.startswith("data:"):
            head, _, payload = uri.partition(",")
            if not head.endswith(";base64"):
                self.fail(f"{name}.uri: only base64 data URIs are read")
            try:
                data = pybase64.b64decode(payload, validate=True)
            except (binascii.Error, ValueError):
                self.fail(f"{name}.uri: the base64 data is malformed")
        else:
            target = self.path.parent / unquote(uri)
            try:
                data = target.read_bytes()
            except OSError as exc:
                self.fail(f"{name}.uri: cannot read {uri!r} ({exc.strerror or exc})")
        if len(data) < length:
            self.fail(f"{name}.byteLength: says {length} bytes, the data has {len(data)} (truncated)")
        self._buffers[index] = data if len(data) == length else data[:length]
        return self._buffers[index]

    def view(self, index, where: str):
        """``(bytes, offset, length, stride)`` of buffer view ``index``, checked once."""
        if type(index) is int and index in self._views:
            return self._views[index]
        view = self.item("bufferViews", index, where)
        name = f"bufferViews[{index}]"
        data = self.buffer(self.integer(view, "buffer", name), f"{name}.buffer")
        offset = self.integer(view, "byteOffset", name, default=0)
        length = self.integer(view, "byteLength", name, low=1)
        if offset + length > len(data):
            self.fail(f"{name}.byteLength: bytes {offset}..{offset + length} run past buffer's {len(data)} bytes")
        stride = view.get("byteStride")
        if stride is not None:
            stride = self.integer(view, "byteStride", name, low=4)
            if stride > 252 or stride % 4:
                self.fail(f"{name}.byteStride: must be a multiple of 4 from 4 to 252, got {stride}")
        self._views[index] = data, offset, length, stride
        return self._views[index]

    def _read(self, view_index, byte_offset: int, count: int, dtype, width: int, where: str, strided=True):
        """A read-only (count, width) view of the buffer's bytes (the view's byteStride when ``strided``)."""
        data, offset, length, stride = self.view(view_index, f"{where}.bufferView")
        item = dtype.itemsize
        element = item * width
        step = (stride or element) if strided else element
        if byte_offset % item:
            self.fail(f"{where}.byteOffset: {byte_offset} is not a multiple of the component size {item}")
        if step < element:
            self.fail(f"{where}: the view's byteStride {step} is smaller than an element ({element} bytes)")
        end = byte_offset + (count - 1) * step + element
        if end > length:
            self.fail(f"{where}.count: {count} elements need {end} bytes, the view has {length}")
        return np.ndarray((count, width), dtype=dtype, buffer=data, offset=offset + byte_offset, strides=(step, item))

    def accessor(self, index, where: str) -> np.ndarray:
        """The values of accessor ``index``, shape (count, width), read-only: float64 (float or
        normalized components) or the file's integers.

        A plain float accessor (most of a file's) is a slice of its view's rows converted to
        float64 once per element width and phase (its ``byteOffset`` modulo the stride) and
        checked for NaN once (a file's animation samplers share a few views); the slice is
        recorded for :meth:`unit_rotations`. Any other accessor is read by :meth:`_general`.
        """
        values = self._accessors.get(index) if type(index) is int else None
        if values is not None:
            return values
        accessors = self._lists.get("accessors") or self.items("accessors")
        accessor = accessors[index] if type(index) is int and 0 <= index < len(accessors) else None
        if type(accessor) is not dict:
            self.item("accessors", index, where)  # fails naming it
        get = accessor.get
        component, kind, count = get("componentType"), get("type"), get("count")
        view, offset = get("bufferView"), get("byteOffset", 0)
        if not (
            component == 5126
            and type(component) is int
            and type(kind) is str
            and kind in _WIDTH
            and type(count) is int
            and count >= 1
            and type(offset) is int
            and offset >= 0
            and view is not None
            and get("sparse") is None
            and get("normalized", False) is not True
        ):
            values = self._accessors[index] = self._general(accessor, index)
            return values
        checked = self._views.get(view) if type(view) is int else None
        _, _, length, stride = checked or self.view(view, f"accessors[{index}].bufferView")
        width = _WIDTH[kind]
        element = 4 * width
        step = stride or element
        if offset % 4 or step < element:
            return self._general(accessor, index)  # fails naming the offset or the stride
        first, phase = divmod(offset, step)
        key = (view, width, phase)
        entry = self._float_views.get(key)
        if entry is None:
            rows = (length - phase - element) // step + 1
            block = None
            if rows > 0:
                block = self._read(view, phase, rows, _COMPONENTS[5126], width, "").astype(np.float64)
                block.flags.writeable = False
            finite = block is not None and math.isfinite(np.add.reduce(block, axis=None))
            entry = self._float_views[key] = (block, finite)
        block, finite = entry
        if not finite or block is None or first + count > len(block):
            # a NaN somewhere in the view (perhaps not in this accessor), or too few rows: read alone
            values = self._accessors[index] = self._general(accessor, index)
            return values
        self._float_slices[index] = key, first
        values = self._accessors[index] = block[first : first + count]
        return values

    def _general(self, accessor: dict, index: int) -> np.ndarray:
        """:meth:`accessor` for accessor ``index`` (``accessor`` its object) of any kind, checked."""
        name = f"accessors[{index}]"
        component = accessor.get("componentType")
        if type(component) is not int or component not in _COMPONENTS:
            self.fail(f"{name}.componentType: {component!r} is not a glTF component type")
        kind = accessor.get("type")
        if type(kind) is not str or kind not in _WIDTH:
            self.fail(f"{name}.type: {kind!r} is not a glTF accessor type")
        if kind in ("MAT2", "MAT3") and component != 5126:
            self.fail(f"{name}.type: {kind} with {component} components (column padding) is not read")
        width = _WIDTH[kind]
        count = self.integer(accessor, "count", name, low=1)
        dtype = _COMPONENTS[component]
        sparse = accessor.get("sparse")
        normalized = accessor.get("normalized", False) is True
        if "bufferView" in accessor:
            offset = self.integer(accessor, "byteOffset", name, default=0)
            values = self._read(accessor["bufferView"], offset, count, dtype, width, name)
        else:
            values = np.zeros((count, width), dtype=dtype)
        if sparse is not None:
            values = self._sparse(sparse, values, component, width, f"{name}.sparse")
        if normalized:
            if component not in _NORMALIZE:
                self.fail(f"{name}.normalized: only integer components can be normalized")
            values = np.maximum(values / _NORMALIZE[component], -1.0)
        elif component == 5126:
            values = _finite(values.astype(np.float64), self, name)
        values.flags.writeable = False
        return values

    def unit_rotations(self, index: int, values: np.ndarray, where: str) -> np.ndarray:
        """A sampler's ``output`` of rotations: accessor ``index`` read as ``values`` (count, 4),
        glTF x, y, z, w, as w-first unit quaternions, shape (count, 4), read-only; ``where``
        names the sampler.

        Rotations read from a float view are reordered and normalised once per view (a file's
        rotation samplers mostly share one), each sampler's keys then a slice of it.

        Raises
        ------
        ValueError
            A key is the zero quaternion.
        """
        found = self._float_slices.get(index)
        if found is not None:
            key, first = found
            unit = self._unit_blocks.get(key)
            if unit is None:
                block = self._float_views[key][0][:, [3, 0, 1, 2]]
                norms = np.sqrt(np.einsum("ij,ij->i", block, block))
                zero = norms < _ZERO_QUATERNION
                block /= np.where(zero, 1.0, norms)[:, None]
                block.flags.writeable = False
                unit = self._unit_blocks[key] = block, np.concatenate([[0], np.cumsum(zero)]) if zero.any() else None
            block, zeros = unit  # zeros: how many zero keys come before each row (None: none)
            last = first + len(values)
            if zeros is None or zeros[last] == zeros[first]:
                return block[first:last]
        quaternions = values[:, [3, 0, 1, 2]]
        norms = np.sqrt(np.einsum("ij,ij->i", quaternions, quaternions))
        if norms.min() < _ZERO_QUATERNION:
            self.fail(f"{where}.output: rotation key {int(np.argmax(norms < _ZERO_QUATERNION))} is the zero quaternion")
        quaternions /= norms[:, None]
        quaternions.flags.writeable = False
        return quaternions

    def key_times(self, index, where: str) -> np.ndarray:
        """A sampler's ``input``: float SCALAR key times, >= 0 and strictly increasing, shape
        (count,); checked once per accessor. ``where`` names the sampler."""
        if type(index) is int and index in self._key_times:
            return self._key_times[index]
        times = self.accessor(index, f"{where}.input")
        if times.shape[1] != 1 or times.dtype != np.float64:
            self.fail(f"{where}.input: must be a float SCALAR accessor")
        times = times[:, 0]
        if times[0] < 0:
            self.fail(f"{where}.input: key times must be >= 0, the first is {float(times[0])!r}")
        close = times[1:] - times[:-1] <= TIME_TOLERANCE
        if close.any():
            k = int(np.argmax(close))
            self.fail(
                f"{where}.input: key times must increase by more than {TIME_TOLERANCE} s; keys {k} and {k + 1} "
                f"are {float(times[k])!r} and {float(times[k + 1])!r}"
            )
        self._key_times[index] = times
        return times

    def _sparse(self, sparse, values, component: int, width: int, name: str):
        if type(sparse) is not dict:
            self.fail(f"{name}: must be an object")
        count = self.integer(sparse, "count", name, low=1)
        if count > len(values):
            self.fail(f"{name}.count: {count} is more than the accessor's {len(values)} elements")
        indices_info, values_info = sparse.get("indices"), sparse.get("values")
        if type(indices_info) is not dict or type(values_info) is not dict:
            self.fail(f"{name}: needs 'indices' and 'values' objects")
        index_type = indices_info.get("componentType")
        if type(index_type) is not int or index_type not in (5121, 5123, 5125):
            self.fail(f"{name}.indices.componentType: {index_type!r} is not an unsigned integer type")
        indices = self._read(
            indices_info.get("bufferView"),
            self.integer(indices_info, "byteOffset", f"{name}.indices", default=0),
            count,
            _COMPONENTS[index_type],
            1,
            f"{name}.indices",
            strided=False,
        )[:, 0].astype(np.int64)
        if np.any(np.diff(indices) <= 0):
            self.fail(f"{name}.indices: must be strictly increasing")
        if indices[-1] >= len(values):
            self.fail(f"{name}.indices: index {int(indices[-1])} is past the accessor's {len(values)} elements")
        replacement = self._read(
            values_info.get("bufferView"),
            self.integer(values_info, "byteOffset", f"{name}.values", default=0),
            count,
            _COMPONENTS[component],
            width,
            f"{name}.values",
            strided=False,
        )
        values = values.copy()
        values[indices] = replacement
        return values


def _finite(values: np.ndarray, file: _File, name: str) -> np.ndarray:
    """``values`` (float64 from float32) unless one is NaN or infinite: a float32 array cannot
    overflow a float64 sum, so the sum is finite exactly when every value is."""
    if not math.isfinite(np.add.reduce(values, axis=None)):
        file.fail(f"{name}: element {int(np.argwhere(~np.isfinite(values))[0, 0])} is NaN or infinite")
    return values


# ------------------------------------------------------------------------------ transforms
def _uniform(sigma: np.ndarray) -> bool:
    """Whether singular values (3,) are one scale (to :data:`_SCALE_TOLERANCE`)."""
    return bool(sigma.max() - sigma.min() <= _SCALE_TOLERANCE * sigma.max())


class _Nodes:
    """Node tree checks and the nodes' rest transforms."""

    def __init__(self, file: _File):
        self.file = file
        self.nodes = nodes = file.items("nodes")
        count = len(nodes)
        parent: dict = {}
        for i, node in enumerate(nodes):
            if type(node) is not dict:
                file.fail(f"nodes[{i}]: must be an object")
            if "children" not in node:
                continue
            children = node["children"]
            if type(children) is not list:
                file.fail(f"nodes[{i}].children: must be a list")
            for k, child in enumerate(children):
                if type(child) is not int or not 0 <= child < count:
                    file.fail(f"nodes[{i}].children[{k}]: {child!r} is not an index into nodes (0..{count - 1})")
                if child in parent:
                    file.fail(f"nodes[{i}].children[{k}]: node {child} already has parent {parent[child]}")
                parent[child] = i
        self.parent = parent
        done: set = set()  # nodes whose ancestors are known to end at a scene root
        for i in range(count):
            path, j = [], i
            while j not in done:
                if j in path:
                    file.fail(f"nodes[{i}]: its ancestors form a cycle through node {j}")
                path.append(j)
                if j not in parent:
                    break
                j = parent[j]
            done.update(path)
        self._parts: dict = {}
        self._local: dict = {}

    def name(self, i: int) -> str:
        name = self.nodes[i].get("name")
        return name.strip() if isinstance(name, str) and name.strip() else f"node{i}"

    def parts(self, i: int):
        """Node ``i``'s rest transform ``T R S`` as ``(t, q, stretch)``.

        ``t`` is a (3,) tuple, ``q`` a w-first unit quaternion tuple, ``stretch`` the (3, 3)
        matrix ``S`` or ``None`` for the identity: a TRS node's ``diag(scale)``, a matrix node's
        symmetric factor of its polar decomposition (its ``R`` the rotation factor).
        """
        if i in self._parts:
            return self._parts[i]
        node, where, file = self.nodes[i], f"nodes[{i}]", self.file
        if "matrix" in node:
            m = np.array(file.floats(node, "matrix", where, 16, ())).reshape(4, 4).T
            if m[3, 0] != 0 or m[3, 1] != 0 or m[3, 2] != 0 or m[3, 3] != 1:
                file.fail(f"{where}.matrix: the last row must be (0, 0, 0, 1)")
            determinant = np.linalg.det(m[:3, :3])
            if not math.isfinite(determinant) or determinant <= 0:
                file.fail(f"{where}.matrix: mirrors, collapses or overflows space (determinant {determinant:.3g})")
            rotation, stretch, sigma = _polar(m[:3, :3][None])
            try:
                q = tuple(quat.from_matrix(rotation[0]).tolist())
            except ValueError:  # the polar factor of a matrix too badly scaled for float64
                file.fail(f"{where}.matrix: its scale is out of float64's reach")
            identity = np.abs(sigma - 1.0).max() <= 1e-12
            parts = (tuple(m[:3, 3].tolist()), q, None if identity else stretch[0])
        else:
            t = file.floats(node, "translation", where, 3, (0.0, 0.0, 0.0))
            x, y, z, w = file.floats(node, "rotation", where, 4, (0.0, 0.0, 0.0, 1.0))
            size = math.sqrt(x * x + y * y + z * z + w * w)
            if not size > 1e-6:
                file.fail(f"{where}.rotation: the zero quaternion is no rotation")
            if not math.isfinite(size):
                file.fail(f"{where}.rotation: its length overflows")
            s = file.floats(node, "scale", where, 3, (1.0, 1.0, 1.0))
            if not s[0] * s[1] * s[2] > 0:
                file.fail(f"{where}.scale: {list(s)} mirrors or collapses space")
            parts = (t, (w / size, x / size, y / size, z / size), None if s == (1.0, 1.0, 1.0) else np.diag(s))
        self._parts[i] = parts
        return parts

    def local(self, i: int) -> np.ndarray:
        """Node ``i``'s rest transform as a 4x4 matrix for column vectors."""
        if i not in self._local:
            t, q, stretch = self.parts(i)
            m = np.eye(4)
            m[:3, :3] = quat.to_matrix(np.array(q))
            if stretch is not None:
                m[:3, :3] = m[:3, :3] @ stretch
            m[:3, 3] = t
            self._local[i] = m
        return self._local[i]

    def moves(self, i: int) -> bool:
        """Whether node ``i``'s rest transform is not the identity."""
        t, q, stretch = self.parts(i)
        return stretch is not None or t != (0.0, 0.0, 0.0) or q != (1.0, 0.0, 0.0, 0.0)

    def between(self, ancestor: int | None, node: int) -> list:
        """Nodes strictly below ``ancestor`` down to ``node`` (inclusive), top first."""
        chain = [node]
        while chain[-1] in self.parent and self.parent[chain[-1]] != ancestor:
            chain.append(self.parent[chain[-1]])
        return list(reversed(chain))


class _Statics(NamedTuple):
    """How the file's static scale is held, per bone (see :func:`_skeleton`).

    ``linear[b]`` is the static linear map (3, 3) right of bone ``b``'s rigid joint frame in the
    file's world matrix, ``None`` for the identity, folded into the rigid skeleton (unused when
    ``affine``: the affine skeleton holds its linear maps itself). ``folds[b]`` is
    ``(fixed, turn)``: the affine 4x4 an animated translation of the joint passes through
    (``None``: none) and the rotation an animated rotation is turned by (w-first, ``None``: none).
    """

    linear: list
    folds: list
    affine: bool


# --------------------------------------------------------------------------------- loading
def load_gltf(path, skin: int = 0) -> Rig:
    """Read one skin of a glTF 2.0 file (``.gltf`` or ``.glb``) with its mesh and animations.

    Parameters
    ----------
    path : str or os.PathLike
        A ``.gltf`` (buffers embedded as base64 data URIs or in files beside it) or ``.glb``.
    skin : int
        Which of the file's skins (``skins[skin]``); its joints become the bones.

    Returns
    -------
    Rig
        ``mesh``, ``skeleton``, ``binding``, ``animations`` (name -> SkeletonAnimation),
        ``inverse_bind_matrices`` and ``joint_nodes``; see the module documentation for how the
        file's transforms become skinlab's.

    Raises
    ------
    ValueError
        A malformed file or one skinlab cannot represent; the message names the place in the
        file (``accessors[3].count``, ``skins[0].joints[7]``).
    TypeError
        ``skin`` is not an integer.

    Warns
    -----
    UserWarning
        When vertices have more than four influences: how many vertices changed and by how
        much (the largest total weight dropped).
    """
    if isinstance(skin, bool) or not isinstance(skin, int):
        raise TypeError(f"skin: expected an integer index, got {type(skin).__name__}")
    file = _File(Path(path))
    skins = file.items("skins")
    if not 0 <= skin < len(skins):
        file.fail(f"skins: the file has {len(skins)} skins, skin {skin} was asked for")
    skin_info = file.item("skins", skin, f"skins[{skin}]")
    where = f"skins[{skin}]"
    nodes = _Nodes(file)
    joints = skin_info.get("joints")
    if type(joints) is not list or not joints:
        file.fail(f"{where}.joints: must be a non-empty list of node indices")
    count = len(nodes.nodes)  # (every node an object: checked by _Nodes)
    for k in [k for k, node in enumerate(joints) if type(node) is not int or not 0 <= node < count][:1]:
        file.item("nodes", joints[k], f"{where}.joints[{k}]")  # fails naming the first that is not an index
    if len(set(joints)) != len(joints):
        file.fail(f"{where}.joints: a node is listed twice")
    skeleton, order, statics, frames = _skeleton(file, nodes, joints, where)
    if "inverseBindMatrices" in skin_info:
        values = file.accessor(skin_info["inverseBindMatrices"], f"{where}.inverseBindMatrices")
        if values.shape[1] != 16 or len(values) < len(joints):
            file.fail(f"{where}.inverseBindMatrices: needs a MAT4 accessor with {len(joints)} matrices")
        ibm = values[: len(joints)].reshape(-1, 4, 4).transpose(0, 2, 1)[order]
    else:  # the identity: the mesh is bound where the joints' frames are the world's
        ibm = np.tile(np.eye(4), (len(joints), 1, 1))
    mesh, indices, weights = _mesh(file, nodes, skin, len(joints))
    inverse_order = np.argsort(order)
    bone_indices = inverse_order[indices].astype(np.int32)
    binding = _binding(file, mesh, skeleton, frames, ibm, statics, bone_indices, weights, where)
    animations = _animations(file, nodes, skeleton, [joints[k] for k in order], statics)
    return Rig(binding.mesh, skeleton, binding, animations, ibm, tuple(joints[k] for k in order))


def _skeleton(file: _File, nodes: _Nodes, joints: list, where: str):
    """The skeleton at the nodes' rest transforms, the bone order and how static scale is held.

    The file's world matrix of joint ``j`` is written ``G_j = F_j A_j``: a rigid joint frame
    ``F_j`` (the skeleton's) times a static linear map ``A_j``. With ``F_p``, ``A_p`` of the
    parent joint and the nodes between them (above the root joint, for the root) gathered in
    ``N`` and the joint's own ``T R S``::

        G_j = F_p A_p N T R S = F_p T(A_p (N t)) (A_p N_linear) R S

    so the bone's offset is ``A_p (N t)`` (exact for any scale), ``A_p N_linear = Rot U``
    (polar) gives the relative rotation ``Rot R`` and ``A_j = R^T U R S``. Where ``U`` is one
    scale (no uneven scale above the joint) this holds for any animated ``R``: the skeleton is
    rigid, its joints' frames are the ``F_j``. Where an uneven ``U`` sits above a joint (the
    joint is "sheared"), ``A_j`` would change as ``R`` turns, so the skeleton is built affine
    instead (:func:`_affine`): every bone keeps its linear map and forward kinematics composes
    the file's ``G_j`` itself.
    """
    joint_set = set(joints)

    def joint_parent(node):
        j = node
        while j in nodes.parent:
            j = nodes.parent[j]
            if j in joint_set:
                return j
        return None

    parents = {node: joint_parent(node) for node in joints}
    roots = [k for k, node in enumerate(joints) if parents[node] is None]
    if len(roots) != 1:
        names = [nodes.name(joints[k]) for k in roots]
        file.fail(f"{where}.joints: the joints form {len(roots)} trees (roots {names}); skinlab needs one root joint")
    order: list[int] = []
    placed: set = set()
    pending = list(range(len(joints)))
    while pending:  # skin order, each joint after its parent joint
        rest = []
        for k in pending:
            parent = parents[joints[k]]
            if parent is None or parent in placed:
                order.append(k)
                placed.add(joints[k])
            else:
                rest.append(k)
        pending = rest
    names, seen = [], set()
    for k in order:
        name = nodes.name(joints[k])
        base, n = name, 1
        while name in seen:
            n += 1
            name = f"{base}.{n}"
        seen.add(name)
        names.append(name)
    n = len(order)
    bone_of = {joints[k]: b for b, k in enumerate(order)}
    bone_parents = [-1 if parents[joints[k]] is None else bone_of[parents[joints[k]]] for k in order]
    parts = [nodes.parts(joints[k]) for k in order]
    rotations = np.array([q for _, q, _ in parts])  # the joints' own, where no node sits between two
    offsets = np.array([t for t, _, _ in parts])
    linear: list = [stretch for _, _, stretch in parts]
    folds: list = [(None, None)] * n
    sheared = [False] * n
    for b, k in enumerate(order):
        node = joints[k]
        above = None if bone_parents[b] < 0 else linear[bone_parents[b]]
        if above is None and nodes.parent.get(node) == parents[node]:
            continue  # its node's parent is its parent joint's, unscaled: the joint's own transform
        chain = [j for j in nodes.between(parents[node], node)[:-1] if nodes.moves(j)]
        if not chain and above is None:
            continue
        t, q, stretch = parts[b]
        fixed, turn, uneven, sigma = _folded(file, nodes, chain, above, f"nodes[{node}] (joint {k} of {where})")
        rotations[b] = quat.multiply(turn, q)
        offsets[b] = fixed[:3, :3] @ t + fixed[:3, 3]
        folds[b] = (fixed, turn)
        sheared[b] = not _uniform(sigma)
        r = quat.to_matrix(np.array(q))
        linear[b] = r.T @ uneven @ r if stretch is None else r.T @ uneven @ r @ stretch
    affine = any(sheared)
    pre = None
    if affine:
        rotations, offsets, linear, pre, folds = _affine(file, nodes, joints, order, parents, where)
    bad = ~(np.isfinite(rotations).all(axis=1) & np.isfinite(offsets).all(axis=1))
    if bad.any():
        b = int(np.argmax(bad))
        file.fail(f"nodes[{joints[order[b]]}] (joint {order[b]} of {where}): its transform overflows")
    parent_index = np.array(bone_parents)
    tails = _tails(parent_index, rotations, offsets)
    lengths = np.sqrt(np.einsum("ij,ij->i", tails, tails))
    if not np.isfinite(lengths).all():
        b = int(np.argmax(~np.isfinite(lengths)))
        file.fail(f"nodes[{joints[order[b]]}] (joint {order[b]} of {where}): its bone's length overflows")
    frames = np.zeros((n, 4))
    frames[:, 0] = 1.0  # the identity, for a bone of length zero
    drawn = lengths > 0
    if drawn.any():  # (finite tails, checked above)
        frames[drawn] = quat._from_y_axis_unit(tails[drawn] / lengths[drawn, None])  # skeleton.BONE_DIRECTION is y
    maps = [None] * n, [None] * n
    if affine:
        try:
            maps = Skeleton._check_linear_list(linear, "linear", n), Skeleton._check_linear_list(pre, "pre_linear", n)
        except ValueError as exc:  # a (pre-)linear map whose determinant underflows
            file.fail(f"{where}.joints: a joint's static scale is out of float64's reach ({exc})")
    rotations = quat._normalize_unchecked(rotations)  # unit, finite (checked above)
    skeleton = Skeleton.from_arrays(
        names, bone_parents, lengths, rotations, offsets, frames, offsets[0], *maps, validate=False
    )
    return skeleton, np.array(order), _Statics(linear, folds, affine), frames


def _folded(file: _File, nodes: _Nodes, chain: list, above, where: str):
    """The fixed transform of the non-joint nodes ``chain`` between a joint (named by ``where``)
    and its parent joint, and its polar factors.

    Returns ``(fixed, turn, stretch, sigma)``: the 4x4 affine product of the nodes' local
    matrices, with the parent's static linear map ``above`` (3, 3) left of it unless ``None``;
    its 3x3 part's rotation as a w-first quaternion, its symmetric stretch (3, 3) and that
    stretch's eigenvalues (3,).
    """
    fixed = np.eye(4)
    for j in chain:
        fixed = fixed @ nodes.local(j)
    if above is not None:
        fixed[:3] = above @ fixed[:3]
    if not np.isfinite(fixed).all():
        file.fail(f"{where}: the transforms above it overflow")
    turn, stretch, sigma = _polar(fixed[:3, :3][None])
    if not sigma.min() > 0:
        file.fail(f"{where}: the transforms above it collapse space")
    try:
        turn = quat.from_matrix(turn[0])
    except ValueError:  # the polar factor of a matrix too badly scaled for float64
        file.fail(f"{where}: the scale above it is out of float64's reach")
    return fixed, turn, stretch[0], sigma[0]


def _affine(file: _File, nodes: _Nodes, joints: list, order: list, parents: dict, where: str):
    """Rotations, offsets and (pre-)linear maps of an affine skeleton whose world matrices are the file's.

    With the nodes between joint ``j`` and its parent joint (above the root joint, for the root)
    gathered in ``N`` and the joint's own ``T R S``::

        G_j = G_p N T R S = G_p T(N t) N_linear R S,   N_linear = Rot U = (Rot U Rot^T) Rot (polar)

    so the offset, in the parent's affine frame, is ``N t``, the relative rotation ``Rot R``,
    the linear map ``S`` and the pre-linear map ``Rot U Rot^T``, exact for any animated ``R``
    (``None`` where ``U`` is the identity). Returns ``(rotations (n, 4) w-first, offsets (n, 3),
    linear, pre_linear, folds)``, the lists with ``None`` for the identity, ``folds`` as
    :class:`_Statics` holds them.
    """
    n = len(order)
    rotations = np.empty((n, 4))
    offsets = np.empty((n, 3))
    linear: list = [None] * n
    pre: list = [None] * n
    folds: list = [(None, None)] * n
    for b, k in enumerate(order):
        node = joints[k]
        t, q, stretch = nodes.parts(node)
        chain = [j for j in nodes.between(parents[node], node)[:-1] if nodes.moves(j)]
        if not chain:
            rotations[b], offsets[b], linear[b] = q, t, stretch
            continue
        fixed, turn, _, sigma = _folded(file, nodes, chain, None, f"nodes[{node}] (joint {k} of {where})")
        rotations[b] = quat.multiply(turn, q)
        offsets[b] = fixed[:3, :3] @ t + fixed[:3, 3]
        folds[b] = (fixed, turn)
        linear[b] = stretch
        if np.abs(sigma - 1.0).max() > 1e-12:
            pre[b] = fixed[:3, :3] @ quat.to_matrix(quat.conjugate(turn))  # N_linear Rot^T = Rot U Rot^T
    return rotations, offsets, linear, pre, folds


def _tails(parents: np.ndarray, rotations: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """Each bone's tail in its joint frame (n, 3): the mean of its children's offsets; for a leaf,
    on in its parent's direction at half the parent's length (zero for a lone root)."""
    n = len(parents)
    children = np.bincount(parents[1:], minlength=n)
    slots = (parents[1:, None] * 3 + np.arange(3)).ravel()
    sums = np.bincount(slots, offsets[1:].ravel(), minlength=3 * n).reshape(n, 3)
    tails = sums / np.maximum(children, 1)[:, None]  # (a leaf's sum is zero)
    leaves = children == 0
    leaves[0] = False
    if leaves.any():  # the rotations are unit quaternions: their conjugates undo them
        direction = quat._rotate_unit(offsets[leaves], quat._conjugate_unchecked(rotations[leaves]))
        size = np.sqrt(np.einsum("ij,ij->i", direction, direction))
        above = tails[parents[leaves]]
        length = 0.5 * np.sqrt(np.einsum("ij,ij->i", above, above))
        usable = (size > 0) & (length > 0)
        tails[leaves] = np.where(usable[:, None], direction * (length / np.where(usable, size, 1.0))[:, None], 0.0)
    return tails


def _mesh(file: _File, nodes: _Nodes, skin: int, n_joints: int):
    """The merged triangle primitives of the first node using ``skin``, with JOINTS/WEIGHTS."""
    users = [i for i, node in enumerate(nodes.nodes) if node.get("skin") == skin and "mesh" in node]
    if not users:
        file.fail(f"skins[{skin}]: no node with a mesh uses this skin")
    mesh_index = nodes.nodes[users[0]]["mesh"]
    mesh = file.item("meshes", mesh_index, f"nodes[{users[0]}].mesh")
    primitives = mesh.get("primitives")
    if not isinstance(primitives, list) or not primitives:
        file.fail(f"meshes[{mesh_index}].primitives: must be a non-empty list")
    positions, normals, triangles, joints, weights = [], [], [], [], []
    start = 0
    for p, primitive in enumerate(primitives):
        where = f"meshes[{mesh_index}].primitives[{p}]"
        if not isinstance(primitive, dict):
            file.fail(f"{where}: must be an object")
        if primitive.get("mode", 4) != 4:
            file.fail(f"{where}.mode: {primitive.get('mode')!r}; only triangles (4) are read")
        attributes = primitive.get("attributes")
        if not isinstance(attributes, dict) or "POSITION" not in attributes:
            file.fail(f"{where}.attributes: needs POSITION")
        position = file.accessor(attributes["POSITION"], f"{where}.attributes.POSITION")
        if position.shape[1] != 3 or position.dtype != np.float64:
            file.fail(f"{where}.attributes.POSITION: must be float VEC3")
        n = len(position)
        if "NORMAL" in attributes:
            normal = file.accessor(attributes["NORMAL"], f"{where}.attributes.NORMAL")
            if normal.shape != (n, 3):
                file.fail(f"{where}.attributes.NORMAL: must be VEC3 with one per vertex ({n})")
            normals.append(normal)
        elif normals:
            file.fail(f"{where}.attributes: has no NORMAL while earlier primitives do")
        if "indices" in primitive:
            index = file.accessor(primitive["indices"], f"{where}.indices")
            if index.shape[1] != 1 or index.dtype.kind != "u":
                file.fail(f"{where}.indices: must be an unsigned integer SCALAR accessor")
            index = index[:, 0].astype(np.int64)
        else:
            index = np.arange(n)
        if len(index) % 3:
            file.fail(f"{where}.indices: {len(index)} indices are not whole triangles")
        if len(index) and index.max() >= n:
            file.fail(f"{where}.indices: index {int(index.max())} is past the {n} vertices")
        sets = []
        k = 0
        while f"JOINTS_{k}" in attributes or f"WEIGHTS_{k}" in attributes:
            if f"JOINTS_{k}" not in attributes or f"WEIGHTS_{k}" not in attributes:
                file.fail(f"{where}.attributes: JOINTS_{k} and WEIGHTS_{k} come in pairs")
            j = file.accessor(attributes[f"JOINTS_{k}"], f"{where}.attributes.JOINTS_{k}")
            w = file.accessor(attributes[f"WEIGHTS_{k}"], f"{where}.attributes.WEIGHTS_{k}")
            if j.shape != (n, 4) or j.dtype.kind != "u":
                file.fail(f"{where}.attributes.JOINTS_{k}: must be unsigned integer VEC4, one per vertex")
            if w.shape != (n, 4) or w.dtype != np.float64:
                file.fail(f"{where}.attributes.WEIGHTS_{k}: must be float or normalized VEC4, one per vertex")
            if j.size and j.max() >= n_joints:
                row = int(np.argmax(j.max(axis=1)))
                file.fail(
                    f"{where}.attributes.JOINTS_{k}: vertex {row} names joint {int(j[row].max())}, "
                    f"the skin has {n_joints}"
                )
            if np.any(w < 0):
                file.fail(
                    f"{where}.attributes.WEIGHTS_{k}: vertex {int(np.argwhere(w < 0)[0, 0])} has a negative weight"
                )
            sets.append((j.astype(np.int64), w))
            k += 1
        if not sets:
            file.fail(f"{where}.attributes: needs JOINTS_0 and WEIGHTS_0 to be skinned")
        positions.append(position)
        triangles.append(index.reshape(-1, 3) + start)
        joints.append(np.concatenate([s[0] for s in sets], axis=1))
        weights.append(np.concatenate([s[1] for s in sets], axis=1))
        start += n
    width = max(j.shape[1] for j in joints)
    joints = _stacked([np.pad(j, ((0, 0), (0, width - j.shape[1]))) if j.shape[1] < width else j for j in joints])
    weights = _stacked([np.pad(w, ((0, 0), (0, width - w.shape[1]))) if w.shape[1] < width else w for w in weights])
    positions = _stacked(positions)
    triangles = _stacked(triangles)
    if normals:
        try:
            mesh = Mesh(positions, triangles, np.concatenate(normals))
        except ValueError as exc:  # a zero-length normal
            file.fail(f"meshes[{mesh_index}]: {exc}")
    else:  # positions finite (read so), indices in range (checked above), normals unit
        positions = np.ascontiguousarray(positions)  # (a view of interleaved attributes: copied)
        mesh = Mesh._from_checked(positions, triangles, compute_normals(positions, triangles))
    indices, weights = _four_largest(file, joints, weights, f"meshes[{mesh_index}]")
    return mesh, indices, weights


def _stacked(arrays: list) -> np.ndarray:
    """The primitives' arrays one after another (the one array itself for a single primitive)."""
    return arrays[0] if len(arrays) == 1 else np.concatenate(arrays)


def _four_largest(file: _File, joints: np.ndarray, weights: np.ndarray, where: str):
    """Merge repeated joints, keep the four largest weights per vertex, renormalize, sort descending."""
    totals = weights @ np.ones(weights.shape[1])  # (numpy's sum along a row of four is 6x slower)
    if (totals <= 1e-12).any():
        file.fail(f"{where}: vertex {int(np.argmax(totals <= 1e-12))} has no weight on any joint")
    weights = weights / totals[:, None]
    columns = weights.T.copy()  # (comparing along rows of four is 3x slower than along columns)
    if not (columns[:-1] >= columns[1:]).all():  # exporters mostly write them sorted already
        order = np.argsort(-weights, axis=1, kind="stable")
        joints = np.take_along_axis(joints, order, axis=1)
        weights = np.take_along_axis(weights, order, axis=1)
    k = MAX_BONES_PER_VERTEX
    if weights.shape[1] > k:
        dropped = weights[:, k:].sum(axis=1)
        changed = int(np.count_nonzero(dropped > 0))
        if changed:
            warnings.warn(
                f"{file.source}: {changed} vertices have more than {k} influences; kept the {k} largest "
                f"and renormalized (the largest weight dropped from one vertex was {dropped.max():.6g})",
                UserWarning,
                stacklevel=4,
            )
        joints, weights = joints[:, :k], weights[:, :k]
        weights = weights / weights.sum(axis=1, keepdims=True)
    if weights.shape[1] < k:
        pad = k - weights.shape[1]
        joints = np.pad(joints, ((0, 0), (0, pad)))
        weights = np.pad(weights, ((0, 0), (0, pad)))
    return joints, weights


def _binding(file, mesh, skeleton, frames, ibm, statics, bone_indices, weights, where) -> Binding:
    """The binding: bind pose, bone-local copies and, if the file binds at a static scale, the mesh scaled.

    A rigid skeleton: a vertex bound to joint ``j`` moves as ``G_j(pose) IBM_j v = F_j(pose) C_j v``
    with ``C_j = A_j IBM_j`` (:func:`_skeleton`). ``C_j = Rot_j K`` (polar) must leave one stretch
    ``K`` for every joint (the identity when the file binds at its nodes' scale): the bind pose's
    joint frames are ``Rot_j``'s inverses, and the mesh is ``K v``, so that both the bone-local
    copies and the palette's rest vertex give ``F_j(pose) C_j v``.

    An affine skeleton (``statics.affine``): the bind pose's joint matrices are the inverses of
    the ``IBM_j`` themselves (their polar factors as joint orientations and :attr:`Pose.linear`),
    so that the palette is ``G_j(pose) IBM_j`` for any inverse bind matrices; the mesh is the
    file's. The bone-local copies are of the bind pose's rigid part.
    """
    combined = ibm.copy()
    for b, a in enumerate([None] * len(ibm) if statics.affine else statics.linear):
        if a is not None:
            combined[b, :3] = a @ ibm[b, :3]
    if not np.isfinite(combined).all():
        b = int(np.argmax(~np.isfinite(combined).all(axis=(1, 2))))
        file.fail(f"{where}.inverseBindMatrices[{b}]: with its joint's scale the matrix overflows")
    determinants = np.linalg.det(combined[:, :3, :3])
    if not np.all(determinants > 1e-300):
        b = int(np.argmax(~(determinants > 1e-300)))
        file.fail(f"{where}.inverseBindMatrices[{b}]: the matrix is singular or mirrors space (determinant <= 0)")
    if np.abs(combined[:, 3] - [0.0, 0.0, 0.0, 1.0]).max() > 1e-6:
        b = int(np.argmax(np.abs(combined[:, 3] - [0.0, 0.0, 0.0, 1.0]).max(axis=1) > 1e-6))
        file.fail(f"{where}.inverseBindMatrices[{b}]: the last row must be (0, 0, 0, 1)")
    if statics.affine:
        return _affine_binding(file, mesh, skeleton, frames, combined, bone_indices, weights, where)
    linear = combined[:, :3, :3]
    gram = np.swapaxes(linear, 1, 2) @ linear
    if np.abs(gram - np.eye(3)).max() <= 2 * _BIND_SCALE_TOLERANCE:
        # bound at unit scale, the common case: each matrix is a rotation to the file's rounding,
        # its stretch (the identity within the tolerance) left out as below
        bind_rotation = np.swapaxes(linear, 1, 2)
        joint_rotations = quat._from_matrix_unchecked(bind_rotation)
    else:
        rotation, stretch, sigma = _polar(linear)
        spread = np.abs(stretch - stretch[0]).max(axis=(1, 2))
        if np.any(spread > _SCALE_TOLERANCE * sigma[0].max()):
            b = int(np.argmax(spread > _SCALE_TOLERANCE * sigma[0].max()))
            file.fail(
                f"{where}.inverseBindMatrices[{b}]: with its joint's static scale it binds at scale "
                f"{np.round(sigma[b], 6).tolist()}, the root joint at {np.round(sigma[0], 6).tolist()}; "
                "one mesh cannot be bound at two scales"
            )
        bind_rotation = np.swapaxes(rotation, 1, 2)
        try:
            joint_rotations = quat.from_matrix(bind_rotation)
        except ValueError:  # the polar factor of a matrix too badly scaled for float64
            file.fail(f"{where}.inverseBindMatrices: with the joints' static scale they are out of float64's reach")
        if np.abs(stretch[0] - np.eye(3)).max() > _BIND_SCALE_TOLERANCE:
            k = stretch[0]
            try:
                mesh = Mesh(mesh.positions @ k.T, mesh.triangles, mesh.normals @ np.linalg.inv(k))
            except ValueError as exc:
                file.fail(f"{where}.inverseBindMatrices: the mesh at the scale they bind at: {exc}")
    heads = -(bind_rotation @ combined[:, :3, 3:])[:, :, 0]
    orientations = quat._normalize_unchecked(quat._multiply_unchecked(joint_rotations, frames))  # unit, finite
    tails = heads + quat._rotate_y_unit(orientations) * skeleton.lengths[:, None]  # along skeleton.BONE_DIRECTION, y
    bind_pose = Pose(skeleton.names, skeleton.parents, heads, tails, orientations, joint_rotations)
    return _bound(file, mesh, bind_pose, bone_indices, weights, where)


def _affine_binding(file, mesh, skeleton, frames, ibm, bone_indices, weights, where) -> Binding:
    """The binding of an affine skeleton: the bind pose's joint matrices are the inverse bind
    matrices' inverses (``ibm`` (n, 4, 4), checked finite, affine and orientation-keeping)."""
    _affine_reach(file, mesh, skeleton, ibm, where)
    bind = np.linalg.inv(ibm)
    if not np.isfinite(bind).all():
        b = int(np.argmax(~np.isfinite(bind).all(axis=(1, 2))))
        file.fail(f"{where}.inverseBindMatrices[{b}]: its inverse overflows")
    rotation, stretch, _ = _polar(bind[:, :3, :3])
    try:
        joint_rotations = quat.from_matrix(rotation)
    except ValueError:  # the polar factor of a matrix too badly scaled for float64
        file.fail(f"{where}.inverseBindMatrices: they are out of float64's reach")
    heads = bind[:, :3, 3]
    orientations = quat._normalize_unchecked(quat._multiply_unchecked(joint_rotations, frames))  # unit, finite
    along = quat._rotate_y_unit(frames) * skeleton.lengths[:, None]  # tails in the joint frames (y: BONE_DIRECTION)
    tails = heads + np.einsum("bij,bj->bi", bind[:, :3, :3], along)
    bind_pose = Pose(skeleton.names, skeleton.parents, heads, tails, orientations, joint_rotations, stretch)
    return _bound(file, mesh, bind_pose, bone_indices, weights, where)


def _affine_reach(file, mesh, skeleton, ibm, where) -> None:
    """Refuse an affine skeleton whose static maps could carry a skinned vertex past :data:`_REACH`.

    In any pose joint ``j``'s world linear part is a product of rotations and of its chain's
    static maps, so its norm is at most ``gain_j``, the product of those maps' spectral norms;
    its head is at most the parent's plus ``gain_parent |offset|``. A vertex ``v`` bound to it
    goes to ``G_j IBM_j v``, at most ``gain_j (|IBM_j| |v| + |t_j|) + |head_j|`` from the origin
    (``ibm`` (n, 4, 4), ``t_j`` its translation).
    """

    def spread(a) -> tuple:
        """The spectral norm of a (3, 3) map (``None``: the identity) and its condition number."""
        if a is None:
            return 1.0, 1.0
        sigma = np.linalg.svd(a, compute_uv=False)
        return float(sigma[0]), float(sigma[0] / sigma[2])

    gain, head, uneven = [], [], []
    lengths, root = skeleton.lengths, float(np.abs(skeleton.root_position).max())
    for name, p in zip(skeleton.names, skeleton.parents):
        (pre, pre_uneven), (linear, linear_uneven) = spread(skeleton.pre_linear(name)), spread(skeleton.linear(name))
        offset = skeleton.offset(name)
        step = 0.0 if p < 0 else lengths[p] if offset is None else float(np.linalg.norm(offset))
        head.append(root if p < 0 else head[p] + gain[p] * step)
        gain.append((1.0 if p < 0 else gain[p]) * pre * linear)
        uneven.append((1.0 if p < 0 else uneven[p]) * pre_uneven * linear_uneven)
        if not uneven[-1] <= _UNEVEN:  # the polar factors of the world matrices would be rounding
            file.fail(
                f"{where}.joints: joint {name!r}'s static scale is too uneven for float64 (its axes "
                f"can differ {uneven[-1]:.3g} times, beyond {_UNEVEN:g})"
            )
    size = float(np.abs(mesh.positions).max()) * np.linalg.norm(ibm[:, :3, :3], 2, axis=(1, 2))
    with np.errstate(over="ignore", invalid="ignore"):
        reach = (np.array(gain) * (size + np.linalg.norm(ibm[:, :3, 3], axis=1)) + np.array(head)).max()
    if not reach < _REACH:
        file.fail(
            f"{where}.joints: the joints' static scale could carry the skinned mesh to {reach:.3g}, beyond {_REACH:g}"
        )


def _bound(file, mesh, bind_pose, bone_indices, weights, where) -> Binding:
    """The binding of ``mesh`` in ``bind_pose``; its bone-local copies (of the pose's rigid part)
    follow on first use. Joints and vertices within :data:`_REACH` keep them and every skinned
    position finite."""
    reach = np.abs(bind_pose.heads).max()
    if not reach < _REACH:
        file.fail(f"{where}.inverseBindMatrices: the joints' bind positions reach {reach:.3g}, beyond {_REACH:g}")
    reach = np.abs(mesh.positions).max()
    if not reach < _REACH:
        file.fail(
            f"{where}.inverseBindMatrices: the mesh at the scale they bind at reaches {reach:.3g}, beyond {_REACH:g}"
        )
    return Binding(mesh, bind_pose, bone_indices, weights, MAX_BONES_PER_VERTEX, math.nan)


# ------------------------------------------------------------------------------ animations
def _animations(file: _File, nodes: _Nodes, skeleton: Skeleton, joint_nodes: list, statics: _Statics) -> dict:
    """The file's animations of the skin's joints: name -> :class:`SkeletonAnimation`.

    ``joint_nodes[b]`` is bone ``b``'s node. Each channel of a joint's rotation or translation
    becomes that bone's :class:`Track` as it is read (its values passed through the joint's
    ``statics.folds``); channels of other nodes below the root joint and of morph weights are
    skipped, a static scale channel is checked and skipped, and a channel of a node above the
    root joint, two channels for one node and path, or anything malformed raise ``ValueError``
    naming the place. An animation without a joint's rotation or translation is left out.
    """
    listed = file.items("animations")
    if not listed:
        return {}
    by_node = {node: b for b, node in enumerate(joint_nodes)}
    ancestors = set()  # every node above a joint; a walk up stops where an earlier one went on
    for node in joint_nodes:
        j = node
        while j in nodes.parent and nodes.parent[j] not in ancestors:
            j = nodes.parent[j]
            ancestors.add(j)
    ancestors -= set(joint_nodes)
    n_nodes = len(nodes.nodes)
    folds = statics.folds
    n_bones = skeleton.n_bones
    rest = None  # the skeleton's rotations (n, 4), once one animation needs them
    result = {}
    for a, animation in enumerate(listed):
        where = f"animations[{a}]"
        if not isinstance(animation, dict):
            file.fail(f"{where}: must be an object")
        samplers, channels = animation.get("samplers"), animation.get("channels")
        if not isinstance(samplers, list) or not isinstance(channels, list):
            file.fail(f"{where}: needs 'samplers' and 'channels' lists")
        n_samplers = len(samplers)
        tracks = {"rotation": [None] * n_bones, "translation": [None] * n_bones}  # path -> each bone's Track
        kinds = set()
        starts = {}  # input accessor -> key times, of this animation's tracks
        for c, channel in enumerate(channels):
            target = channel.get("target") if type(channel) is dict else None
            if type(target) is not dict:
                file.fail(f"{where}.channels[{c}]: needs a 'target' object")
            path = target.get("path")
            if path not in _PATHS:
                file.fail(f"{where}.channels[{c}].target.path: {path!r} is not a glTF animation path")
            node = target.get("node")
            bone = by_node.get(node) if type(node) is int else None
            if bone is None or path == "weights":  # a joint's node is an index into nodes, below the root
                if path == "weights" or "node" not in target:
                    continue
                if type(node) is not int or not 0 <= node < n_nodes:
                    file.item("nodes", node, f"{where}.channels[{c}].target.node")  # fails naming it
                if node in ancestors:
                    file.fail(
                        f"{where}.channels[{c}].target.node: animates {nodes.name(node)!r} above the root joint; "
                        "not supported"
                    )
                continue
            index = channel.get("sampler")
            sampler = samplers[index] if type(index) is int and 0 <= index < n_samplers else None
            if type(sampler) is not dict:
                if type(index) is not int:
                    file.fail(f"{where}.channels[{c}].sampler: expected an index into {where}.samplers")
                file.fail(f"{where}.channels[{c}].sampler: {index} is not an index into {where}.samplers")
            interpolation = sampler.get("interpolation", "LINEAR")
            method = _METHODS[path].get(interpolation) if type(interpolation) is str else None
            if method is None:
                file.fail(
                    f"{where}.samplers[{index}].interpolation: {interpolation!r} is not LINEAR, STEP or CUBICSPLINE"
                )
            s_where = f"{where}.samplers[{index}]"
            key_index = sampler.get("input")
            times = file.key_times(key_index, s_where)
            output = sampler.get("output")
            values = file.accessor(output, f"{s_where}.output")
            width = 4 if path == "rotation" else 3
            per_key = 3 if method == "cubic" else 1
            if values.dtype != np.float64:
                file.fail(f"{s_where}.output: {path} values must be float (or normalized integers for rotations)")
            if values.shape != (len(times) * per_key, width):
                file.fail(
                    f"{s_where}.output: {path} needs {len(times) * per_key} VEC{width} values for "
                    f"{len(times)} keys ({interpolation}), got {values.shape[0]} of width {values.shape[1]}"
                )
            if path == "scale":
                _static_scale(file, nodes, node, values[1::3] if per_key == 3 else values, f"{where}.channels[{c}]")
                continue
            if per_key == 3:
                track = _cubic(file, values, times, path, folds[bone], s_where)
            elif path == "rotation":
                turn = folds[bone][1]
                values = file.unit_rotations(output, values, s_where)
                if turn is not None:
                    values = quat._normalize_unchecked(quat.multiply(turn, values))
                track = Track._trusted(times, values, method)
            else:
                fixed = folds[bone][0]
                if fixed is not None:  # the fixed nodes above the joint move its translation
                    values = values @ fixed[:3, :3].T + fixed[:3, 3]
                track = Track._trusted(times, values, method)
            if tracks[path][bone] is not None:
                file.fail(f"{where}.channels[{c}].target: a second channel for node {node}'s {path}")
            tracks[path][bone] = track
            starts[key_index] = times
            kinds.add(interpolation)
        if not starts:  # no channel of a joint's rotation or translation
            continue
        name = animation.get("name")
        name = name if isinstance(name, str) and name.strip() else f"animation{a}"
        if name in result:
            name = f"{name}.{a}"
        start = min(float(times[0]) for times in starts.values())
        if rest is None:
            rest = skeleton.rotations
            rest.flags.writeable = False  # (tracks share rows of it)
        result[name] = _tracked(tracks, kinds, start, rest, skeleton.names)
    return result


def _static_scale(file: _File, nodes: _Nodes, node: int, values: np.ndarray, where: str) -> None:
    """Refuse a scale channel (``where``) of ``node`` whose key ``values`` (k, 3) leave its rest scale."""
    rest = np.array(file.floats(nodes.nodes[node], "scale", f"nodes[{node}]", 3, (1.0, 1.0, 1.0)))
    spread = np.abs(values - rest).max()
    if spread > _SCALE_TOLERANCE * max(1.0, np.abs(rest).max()):
        file.fail(f"{where}: animated scale of node {nodes.name(node)!r} (changes by {spread:.3g}) is not supported")


def _cubic(file: _File, values: np.ndarray, times: np.ndarray, path: str, fold: tuple, where: str) -> Track:
    """The ``"cubic"`` track of a CUBICSPLINE sampler (``where``): its ``values`` (3k, width) are
    in-tangent, value and out-tangent per key (rotations x, y, z, w); ``fold`` is the joint's
    ``(fixed, turn)`` (:class:`_Statics`). A cubic rotation's spline runs through the values as
    given, normalised after sampling."""
    parts = [values[0::3], values[1::3], values[2::3]]
    fixed, turn = fold
    if path == "rotation":
        keys = parts[1]
        if np.einsum("ij,ij->i", keys, keys).min() < _ZERO_QUATERNION**2:
            file.fail(f"{where}.output: a rotation key is the zero quaternion")
        parts = [p[:, [3, 0, 1, 2]] for p in parts]
        if turn is not None:
            parts = [quat.multiply(turn, p) for p in parts]
    elif fixed is not None:
        parts = [p @ fixed[:3, :3].T for p in parts]
        parts[1] = parts[1] + fixed[:3, 3]  # the fixed offset moves the values, not the tangents
    return Track._trusted(times, parts[1], "cubic", parts[0], parts[2])


def _tracked(tracks: dict, kinds: set, start: float, rest: np.ndarray, names: tuple) -> SkeletonAnimation:
    """One SkeletonAnimation keeping every channel's own key times, values and interpolation.

    ``tracks["rotation"][b]`` and ``tracks["translation"][b]`` are bone ``b``'s :class:`Track`
    of that path (``None``: no channel). A joint without a rotation channel gets a one-key track
    of its rest rotation (``rest (n, 4)``, unit, a skeleton's) at the animation's first key time
    ``start`` (seconds); ``kinds`` are the samplers' interpolations, ``names`` the bones'.
    """
    rotations = tracks["rotation"]
    if None in rotations:
        start = np.array([start])
        rotations = [track or Track._trusted(start, rest[b : b + 1]) for b, track in enumerate(rotations)]
    moved = [b for b, track in enumerate(tracks["translation"]) if track is not None]
    return SkeletonAnimation._trusted(
        names,
        rotations,
        tuple(names[b] for b in moved),
        [tracks["translation"][b] for b in moved],
        "step" if kinds == {"STEP"} else "slerp",
    )


# ---------------------------------------------------------------------------------- saving
class _Writer:
    """Accumulates one binary buffer with its views and accessors."""

    def __init__(self):
        self.data = bytearray()
        self.views: list = []
        self.accessors: list = []

    def add(self, array: np.ndarray, component: int, kind: str, target: int | None = None, bounds: bool = False):
        while len(self.data) % 4:
            self.data.append(0)
        raw = np.ascontiguousarray(array, dtype=_COMPONENTS[component])
        view = {"buffer": 0, "byteOffset": len(self.data), "byteLength": raw.nbytes}
        if target is not None:
            view["target"] = target
        self.data.extend(raw.tobytes())
        self.views.append(view)
        accessor = {"bufferView": len(self.views) - 1, "componentType": component, "count": len(raw), "type": kind}
        if bounds:
            flat = raw.reshape(len(raw), -1)
            accessor["min"] = [_json_number(x) for x in flat.min(axis=0)]
            accessor["max"] = [_json_number(x) for x in flat.max(axis=0)]
        self.accessors.append(accessor)
        return len(self.accessors) - 1


def _json_number(x):
    return int(x) if np.issubdtype(type(x), np.integer) else float(x)


def _unit_float32(q: np.ndarray) -> np.ndarray:
    q = q.astype(np.float32)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def _normalized_weights(weights: np.ndarray) -> np.ndarray:
    """float32 weights whose rows sum to 1 in float32 (the largest takes the rounding)."""
    w = weights.astype(np.float32)
    w[:, 0] = np.float32(1.0) - w[:, 1:].sum(axis=1, dtype=np.float32)
    return w


def save_gltf(path, mesh: Mesh, skeleton: Skeleton, binding: Binding, animations: dict | None = None) -> Path:
    """Write a skinned mesh, its skeleton and animations as glTF 2.0, atomically.

    Parameters
    ----------
    path : str or os.PathLike
        ``.glb`` writes the binary container; any other suffix (normally ``.gltf``) JSON with
        the buffer embedded as a base64 data URI.
    mesh : Mesh
        The mesh to write; normally ``binding.mesh`` (the same number of vertices).
    skeleton : Skeleton
        The bound skeleton in the pose the file should show (its rotations and translations
        become the nodes' TRS).
    binding : Binding
        Gives ``JOINTS_0``/``WEIGHTS_0`` (padded to 4) and the inverse bind matrices (the
        inverse of :meth:`Pose.joint_matrices` of its bind pose).
    animations : dict of str to SkeletonAnimation, optional
        Written as glTF animations by name; each needs the skeleton's bone names.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    ValueError
        The skeleton has linear maps or the binding's bind pose a linear part (a rig loaded from
        a file with an uneven static scale above a joint): a node's TRS cannot hold a general
        linear map, so such a rig is not written (the file it came from holds it).

    Notes
    -----
    Every track is written with its own key times: LINEAR samplers for ``"slerp"`` and
    ``"nlerp"`` (shortest-path slerp in glTF), STEP for ``"step"``, CUBICSPLINE (its values,
    in- and out-tangents) for ``"cubic"``; skinlab's ``"linear"`` for rotations (no sign flip)
    has no glTF equivalent and is written as LINEAR.
    """
    check_instance(mesh, "mesh", Mesh)
    check_instance(skeleton, "skeleton", Skeleton)
    check_instance(binding, "binding", Binding)
    if mesh.n_vertices != binding.n_vertices:
        raise ValueError(f"mesh: has {mesh.n_vertices} vertices, the binding {binding.n_vertices}")
    if skeleton.names != binding.names:
        raise ValueError("skeleton: its bones differ from the binding's; bind again after editing bones")
    if skeleton.has_linear or not binding.bind_pose.rigid:
        which = "skeleton: has linear maps" if skeleton.has_linear else "binding: its bind pose has a linear part"
        raise ValueError(
            f"{which} (the shear of an uneven static scale above a joint), which glTF nodes' "
            "translation, rotation and scale cannot hold; save_gltf writes rigid rigs only"
        )
    animations = {} if animations is None else animations
    if not isinstance(animations, dict):
        raise TypeError(f"animations: expected a dict of name to SkeletonAnimation, got {type(animations).__name__}")
    for name, animation in animations.items():
        if not isinstance(name, str) or not name:
            raise TypeError(f"animations: names are non-empty strings, got {name!r}")
        check_instance(animation, f"animations[{name!r}]", SkeletonAnimation)
        if set(animation.names) != set(skeleton.names):
            raise ValueError(f"animations[{name!r}]: its bones differ from the skeleton's")
    writer = _Writer()
    n = skeleton.n_bones
    nodes = []
    for i, name in enumerate(skeleton.names):
        node = {
            "name": name,
            "rotation": [float(x) for x in _unit_float32(quat.to_xyzw(skeleton.rotation(name)))],
            "translation": [float(x) for x in skeleton.translation(name)],
        }
        children = [c for c, p in enumerate(skeleton.parents) if p == i]
        if children:
            node["children"] = children
        nodes.append(node)
    nodes.append({"name": "mesh", "mesh": 0, "skin": 0})
    inverse_bind = np.linalg.inv(binding.bind_pose.joint_matrices()).transpose(0, 2, 1).reshape(n, 16)
    inverse_bind[:, [3, 7, 11]] = 0.0
    inverse_bind[:, 15] = 1.0
    ibm = writer.add(inverse_bind, 5126, "MAT4")
    indices, weights, _, _ = binding.padded(MAX_BONES_PER_VERTEX)
    attributes = {
        "POSITION": writer.add(mesh.positions, 5126, "VEC3", 34962, bounds=True),
        "NORMAL": writer.add(mesh.normals / np.linalg.norm(mesh.normals, axis=1, keepdims=True), 5126, "VEC3", 34962),
        "JOINTS_0": writer.add(np.where(weights > 0, indices, 0), 5121 if n <= 256 else 5123, "VEC4", 34962),
        "WEIGHTS_0": writer.add(_normalized_weights(weights), 5126, "VEC4", 34962),
    }
    triangles = mesh.triangles.ravel()
    primitive = {
        "attributes": attributes,
        "indices": writer.add(triangles, 5123 if mesh.n_vertices < 65536 else 5125, "SCALAR", 34963),
        "mode": 4,
    }
    doc = {
        "asset": {"version": "2.0", "generator": f"skinlab {__version__}"},
        "scene": 0,
        "scenes": [{"nodes": [skeleton.parents.index(-1), n]}],
        "nodes": nodes,
        "meshes": [{"name": "mesh", "primitives": [primitive]}],
        "skins": [{"joints": list(range(n)), "inverseBindMatrices": ibm, "skeleton": skeleton.parents.index(-1)}],
    }
    if animations:
        doc["animations"] = [_write_animation(writer, name, a, skeleton) for name, a in animations.items()]
    doc["accessors"] = writer.accessors
    doc["bufferViews"] = writer.views
    while len(writer.data) % 4:
        writer.data.append(0)
    data = bytes(writer.data)
    path = Path(path)
    if path.suffix.lower() == ".glb":
        doc["buffers"] = [{"byteLength": len(data)}]
        text = json.dumps(doc, separators=(",", ":")).encode("utf-8")
        text += b" " * (-len(text) % 4)
        body = struct.pack("<II", len(text), _CHUNK_JSON) + text + struct.pack("<II", len(data), _CHUNK_BIN) + data
        return atomic_write_bytes(path, GLB_MAGIC + struct.pack("<II", 2, 12 + len(body)) + body)
    uri = "data:application/octet-stream;base64," + base64.b64encode(data).decode("ascii")
    doc["buffers"] = [{"byteLength": len(data), "uri": uri}]
    return atomic_write_bytes(path, json.dumps(doc).encode("utf-8"))


def _write_animation(writer: _Writer, name: str, animation: SkeletonAnimation, skeleton: Skeleton) -> dict:
    """One glTF animation: a sampler per track, with the track's own times and interpolation."""
    if animation.n_keys == 0:
        raise ValueError(f"animations[{name!r}]: has no keys")
    end = float(animation.times[-1])
    inputs: dict = {}  # one time accessor per distinct key times
    samplers, channels = [], []
    for path, bones in (("rotation", animation.names), ("translation", animation.translated)):
        for bone in bones:
            track = animation.rotation_track(bone) if path == "rotation" else animation.translation_track(bone)
            method = track.method(None, animation.interpolation)
            times, values, in_tangents, out_tangents = _closed(track, end, animation.loop_gap)
            if path == "rotation":
                values = quat.to_xyzw(values)
                if method != "cubic":  # neighbouring keys in one hemisphere: the written shortest paths are skinlab's
                    for k in range(1, len(values)):
                        if values[k] @ values[k - 1] < 0:
                            values[k] = -values[k]
                    values = _unit_float32(values)
                else:  # a spline runs through its values as they are, normalised after
                    in_tangents, out_tangents = quat.to_xyzw(in_tangents), quat.to_xyzw(out_tangents)
            if method == "cubic":
                values = np.stack([in_tangents, values, out_tangents], axis=1).reshape(-1, values.shape[1])
            times = times.astype(np.float32)
            if times.tobytes() not in inputs:
                inputs[times.tobytes()] = writer.add(times, 5126, "SCALAR", bounds=True)
            samplers.append(
                {
                    "input": inputs[times.tobytes()],
                    "output": writer.add(values, 5126, f"VEC{values.shape[1]}"),
                    "interpolation": {"step": "STEP", "cubic": "CUBICSPLINE"}.get(method, "LINEAR"),
                }
            )
            channels.append({"sampler": len(samplers) - 1, "target": {"node": skeleton.index(bone), "path": path}})
    return {"name": name, "samplers": samplers, "channels": channels}


def _closed(track: Track, end: float, gap: float):
    """A track's times, values and tangents with a looping animation's close written as keys.

    With ``gap > 0`` the track holds its last value until the animation's last key time
    ``end`` (a flat segment) and returns to its first value at ``end + gap``, as
    :meth:`SkeletonAnimation.sample` loops; tangents are ``None`` unless the track is cubic.
    """
    times, values = track.times, track.values
    in_tangents, out_tangents = track.in_tangents, track.out_tangents
    if gap == 0:
        return times, values, in_tangents, out_tangents
    hold = times[-1] < end - TIME_TOLERANCE
    times = np.concatenate([times, [end] if hold else [], [end + gap]])
    values = np.concatenate([values, *([values[-1:]] if hold else []), values[:1]])
    if in_tangents is not None:
        flat = np.zeros_like(values[:1])
        leaving = out_tangents.copy()
        if hold:
            leaving[-1] = 0.0
            in_tangents = np.concatenate([in_tangents, flat, in_tangents[:1]])
            out_tangents = np.concatenate([leaving, out_tangents[-1:], flat])
        else:
            in_tangents = np.concatenate([in_tangents, in_tangents[:1]])
            out_tangents = np.concatenate([out_tangents, flat])
    return times, values, in_tangents, out_tangents
