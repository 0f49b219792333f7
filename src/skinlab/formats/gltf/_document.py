"""The parsed glTF document: its JSON, its buffers, and its accessors read as arrays.

:class:`Document` reads a ``.gltf`` or ``.glb`` file and hands out the file's parts by kind and
index through one cache (:meth:`Document.get`), so that a buffer, a buffer view, an accessor or
a sampler's key times is read and checked once however many channels share it, and the rotation
keys packed in one view are reordered w-first and normalized once for all the accessors that read
them. Every lookup that fails raises ``ValueError`` naming the file and the place in it
(``accessors[3].count``).

Three limits keep a small hostile file from taking the machine (``docs/file_formats.md``,
"Hostile files"): file references stay inside the model's folder (:mod:`._sandbox`), the JSON
nests at most :data:`MAX_JSON_DEPTH` deep (orjson refuses ``NaN``, ``Infinity`` and numbers
beyond float64 by itself), and the accessors read from one document take at most
:data:`ARRAY_BYTES_FLOOR` bytes of arrays plus :data:`ARRAY_BYTES_PER_FILE_BYTE` per byte of
the file and of the buffers it reads, charged (:meth:`Document.charge`) before anything is
allocated: an accessor without a ``bufferView`` is zeros of any ``count`` the file says, a few
bytes of JSON for gigabytes of array.
"""

from __future__ import annotations

import binascii
import math
import struct
from pathlib import Path

import numpy as np
import orjson
import pybase64

from skinlab.core._io import nests_deeper, read_regular_file, too_deep
from skinlab.core.tracks import TIME_TOLERANCE

from ._sandbox import resolve_uri

__all__ = [
    "Document",
    "GLB_MAGIC",
    "CHUNK_JSON",
    "CHUNK_BIN",
    "COMPONENTS",
    "ARRAY_BYTES_FLOOR",
    "ARRAY_BYTES_PER_FILE_BYTE",
    "MAX_JSON_DEPTH",
    "ZERO_QUATERNION",
]

GLB_MAGIC = b"glTF"
CHUNK_JSON = 0x4E4F534A
CHUNK_BIN = 0x004E4942
COMPONENTS = {
    k: np.dtype(v) for k, v in {5120: "<i1", 5121: "<u1", 5122: "<i2", 5123: "<u2", 5125: "<u4", 5126: "<f4"}.items()
}
"""The numpy dtype of each glTF ``componentType``."""
_NORMALIZE = {5120: 127.0, 5121: 255.0, 5122: 32767.0, 5123: 65535.0}
_WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
ARRAY_BYTES_FLOOR = 256 * 2**20
"""Bytes of accessor arrays (float64 where read as floats) any document may take: 256 MiB."""
ARRAY_BYTES_PER_FILE_BYTE = 16
"""More bytes of accessor arrays per byte of the file and of the buffers it reads (a float32
accessor read as float64 takes 2 per byte; a normalized byte 8)."""
MAX_JSON_DEPTH = 128
"""The deepest nesting of arrays and objects a glTF file's JSON may have (glTF's own needs 6;
``extras`` take the rest). orjson stops at 1024 itself, but a ``repr`` of a value 1,000 deep
in an error message would raise ``RecursionError``."""
ZERO_QUATERNION = 1e-6
"""A rotation key shorter than this is the zero quaternion (no rotation to normalize to)."""
_NUMBER_TYPES = {int, float}
"""The Python types of JSON numbers (``bool`` is not one)."""


class Document:
    """A parsed glTF document with its buffers; every lookup names its place when it fails.

    Parameters
    ----------
    path : pathlib.Path
        A ``.gltf`` (UTF-8 JSON) or ``.glb`` (binary container) file.
    """

    def __init__(self, path: Path):
        self.path = path
        self.source = str(path)
        raw = read_regular_file(path)
        self.budget = ARRAY_BYTES_FLOOR + ARRAY_BYTES_PER_FILE_BYTE * len(raw)
        """Bytes of accessor arrays this document may still take (:meth:`charge`)."""
        self.binary = None
        if raw[:4] == GLB_MAGIC or path.suffix.lower() == ".glb":
            text, self.binary = self._glb(raw)
        else:
            try:
                text = raw.decode("utf-8-sig")
            except UnicodeDecodeError:
                self.fail("the file is neither UTF-8 JSON nor a GLB container")
        try:
            self.doc = orjson.loads(text)  # (it stops at 1024 levels itself, without recursion)
        except orjson.JSONDecodeError as exc:
            self._refuse_deep(text)
            self.fail(f"line {exc.lineno}: malformed JSON ({exc.msg})")
        if nests_deeper(self.doc, MAX_JSON_DEPTH):  # checked on the parsed values: a quarter of the text scan's time
            self._refuse_deep(text)
        if not isinstance(self.doc, dict):
            self.fail("the top level must be a JSON object")
        asset = self.doc.get("asset")
        version = asset.get("version") if isinstance(asset, dict) else None
        if not isinstance(version, str) or not version.startswith("2."):
            self.fail(f"asset.version: this reader reads glTF 2.x, the file says {version!r}")
        self._cache: dict = {}

    def fail(self, message: str):
        """Raise ``ValueError`` naming the file, then ``message`` (which names the place in it)."""
        raise ValueError(f"{self.source}: {message}")

    def _refuse_deep(self, text: str) -> None:
        """Fail naming the line where ``text`` nests deeper than :data:`MAX_JSON_DEPTH`, if it does."""
        deep = too_deep(text, MAX_JSON_DEPTH)
        if deep is not None:
            self.fail(f"line {deep}: the JSON is nested deeper than {MAX_JSON_DEPTH} arrays and objects")

    def _glb(self, raw: bytes):
        if raw[:4] != GLB_MAGIC:
            self.fail(f"GLB header: magic is {raw[:4]!r}, expected {GLB_MAGIC!r}")
        if len(raw) < 12:
            self.fail(f"GLB header: the file has {len(raw)} bytes, a header 12")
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
        if not chunks or chunks[0][0] != CHUNK_JSON:
            self.fail("GLB chunk 0: must be the JSON chunk")
        binary = next((data for kind, data in chunks[1:] if kind == CHUNK_BIN), None)
        try:
            return chunks[0][1].decode("utf-8"), binary
        except UnicodeDecodeError:
            self.fail("GLB chunk 0: the JSON chunk is not UTF-8")

    def charge(self, size: int, where: str) -> None:
        """Take ``size`` bytes of arrays from :attr:`budget` before allocating them; fail naming ``where``."""
        if size > self.budget:
            self.fail(
                f"{where}: its {size} bytes of arrays are more than this file may take ({self.budget} bytes left of "
                f"{ARRAY_BYTES_FLOOR} plus {ARRAY_BYTES_PER_FILE_BYTE} per byte of the file and its buffers)"
            )
        self.budget -= size

    # ------------------------------------------------------------------ generic lookups
    def get(self, kind: str, index, where: str):
        """The file's ``kind`` number ``index``, read and checked on first use, then cached.

        ``kind`` is ``"buffer"`` (bytes), ``"view"`` (``(bytes, offset, length, stride)``),
        ``"accessor"`` (its values: an array (count, width), read-only, float64 for float or
        normalized components, else the file's integers), ``"times"`` (accessor ``index``
        read as a sampler's key times: float, >= 0, strictly increasing, shape (count,)),
        ``"rotations"`` (accessor ``index`` read as rotation keys: w-first unit quaternions
        (count, 4)) or ``"quaternions"`` (a view's keys for ``"rotations"``), each read by the
        method of that name (``_view`` for ``"view"``).
        ``where`` names the place that refers to it, for the message when ``index`` is not one.
        """
        key = (kind, index) if type(index) is int else None
        if key in self._cache:
            return self._cache[key]
        value = _READERS[kind](self, index, where)  # Document._buffer, Document._view, ...
        if key is not None:
            self._cache[key] = value
        return value

    def items(self, key: str) -> list:
        """The top-level list ``key`` (``[]`` when absent)."""
        value = self.doc.get(key, [])
        if type(value) is not list:
            self.fail(f"{key}: must be a list")
        return value

    def item(self, key: str, index, where: str) -> dict:
        """The object ``key[index]``; ``where`` names the place that refers to it."""
        items = self.items(key)
        if type(index) is not int or not 0 <= index < len(items):
            self.fail(f"{where}: {index!r} is not an index into {key} (0..{len(items) - 1})")
        value = items[index]
        if type(value) is not dict:
            self.fail(f"{key}[{index}]: must be an object")
        return value

    def integer(self, obj: dict, key: str, where: str, default=None, low: int = 0) -> int:
        """``obj[key]`` (``default`` when absent), an integer >= ``low``."""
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

    # ------------------------------------------------------------------ the readers get calls
    def _buffer(self, index: int, where: str) -> bytes:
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
            data = self._data_uri(uri, name)
        else:
            data = self._external(uri, length, name)
            self.budget += ARRAY_BYTES_PER_FILE_BYTE * len(data)
        if len(data) < length:
            self.fail(f"{name}.byteLength: says {length} bytes, the data has {len(data)} (truncated)")
        return data if len(data) == length else data[:length]

    def _external(self, uri: str, length: int, name: str) -> bytes:
        """At most ``length`` bytes of the file ``uri`` names, inside the model's folder (:mod:`._sandbox`)."""
        try:
            return read_regular_file(resolve_uri(self.path.parent, uri), length, what=repr(uri))
        except ValueError as exc:
            self.fail(f"{name}.uri: {exc}")
        except OSError as exc:
            self.fail(f"{name}.uri: cannot read {uri!r} ({exc.strerror or exc})")

    def _data_uri(self, uri: str, name: str) -> bytes:
        head, _, payload = uri.partition(",")
        if not head.endswith(";base64"):
            self.fail(f"{name}.uri: only base64 data URIs are read")
        try:
            return pybase64.b64decode(payload, validate=True)
        except (binascii.Error, ValueError):
            self.fail(f"{name}.uri: the base64 data is malformed")

    def _view(self, index, where: str):
        view = self.item("bufferViews", index, where)
        name = f"bufferViews[{index}]"
        data = self.get("buffer", self.integer(view, "buffer", name), f"{name}.buffer")
        offset = self.integer(view, "byteOffset", name, default=0)
        length = self.integer(view, "byteLength", name, low=1)
        if offset + length > len(data):
            self.fail(f"{name}.byteLength: bytes {offset}..{offset + length} run past buffer's {len(data)} bytes")
        stride = view.get("byteStride")
        if stride is not None:
            stride = self.integer(view, "byteStride", name, low=4)
            if stride > 252 or stride % 4:
                self.fail(f"{name}.byteStride: must be a multiple of 4 from 4 to 252, got {stride}")
        return data, offset, length, stride

    def _read(self, view_index, byte_offset: int, count: int, dtype, width: int, where: str, strided=True):
        """A read-only (count, width) view of the buffer's bytes (the view's byteStride when ``strided``)."""
        view = self._cache.get(("view", view_index)) if type(view_index) is int else None  # (get's, unnamed)
        data, offset, length, stride = view or self.get("view", view_index, f"{where}.bufferView")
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

    def _accessor(self, index, where: str) -> np.ndarray:
        accessor, name, values = self._stored(index, where)
        return self._converted(accessor, name, values)

    def _stored(self, index, where: str):
        """Accessor ``index`` checked (types, count, its view's bounds) and charged to the budget:
        ``(accessor, name, values)``, the values as the file stores them (count, width), a view of
        the buffer's bytes or zeros."""
        accessor = self.item("accessors", index, where)
        name = f"accessors[{index}]"
        component, kind, count = accessor.get("componentType"), accessor.get("type"), accessor.get("count")
        if type(component) is not int or component not in COMPONENTS:
            self.fail(f"{name}.componentType: {component!r} is not a glTF component type")
        if type(kind) is not str or kind not in _WIDTH:
            self.fail(f"{name}.type: {kind!r} is not a glTF accessor type")
        if kind in ("MAT2", "MAT3") and component != 5126:
            self.fail(f"{name}.type: {kind} with {component} components (column padding) is not read")
        if type(count) is not int or count < 1:
            self.integer(accessor, "count", name, low=1)  # fails naming it
        width, dtype = _WIDTH[kind], COMPONENTS[component]
        size = count * width * (8 if component == 5126 or accessor.get("normalized", False) is True else dtype.itemsize)
        if "bufferView" in accessor:  # a view of the buffer's bytes (read first: its bytes add to the budget)
            offset = accessor.get("byteOffset", 0)
            if type(offset) is not int or offset < 0:
                self.integer(accessor, "byteOffset", name)  # fails naming it
            values = self._read(accessor["bufferView"], offset, count, dtype, width, name)
            self.charge(size, f"{name}.count")
        else:
            self.charge(size, f"{name}.count")
            values = np.zeros((count, width), dtype=dtype)
        return accessor, name, values

    def _converted(self, accessor: dict, name: str, values: np.ndarray) -> np.ndarray:
        """An accessor's stored ``values`` with its sparse substitution, as float64 for float or
        normalized components (checked finite), read-only."""
        component = accessor["componentType"]
        if accessor.get("sparse") is not None:
            values = self._sparse(accessor["sparse"], values, component, values.shape[1], f"{name}.sparse")
        if accessor.get("normalized", False) is True:
            if component not in _NORMALIZE:
                self.fail(f"{name}.normalized: only integer components can be normalized")
            values = np.maximum(values / _NORMALIZE[component], -1.0)
        elif component == 5126:
            values = values.astype(np.float64)
            if not math.isfinite(np.add.reduce(values, axis=None)):  # (float32 values cannot overflow the sum)
                self.fail(f"{name}: element {int(np.argwhere(~np.isfinite(values))[0, 0])} is NaN or infinite")
        values.flags.writeable = False
        return values

    def _rotations(self, index, where: str) -> np.ndarray:
        """Accessor ``index`` as rotation keys (count, 4): w-first unit quaternions, float64, read-only.

        Float keys packed in their view (16 bytes each, every exporter's layout) are rows of the
        view's keys reordered and normalized once (:meth:`_quaternions`: the Fox's 60 rotation
        outputs share one view), others are read as an accessor and normalized alone. ``where``
        names the place that refers to it; a key of length below :data:`ZERO_QUATERNION` fails.
        """
        accessor, name, stored = self._stored(index, where)
        packed = stored.dtype == np.float32 and stored.shape[1] == 4 and stored.strides[0] == 16
        if packed and "bufferView" in accessor and "sparse" not in accessor and accessor.get("byteOffset", 0) % 16 == 0:
            block = self.get("quaternions", accessor["bufferView"], name)
            if block is not None:
                keys, norms, flawed = block
                rows = slice(accessor.get("byteOffset", 0) // 16, accessor.get("byteOffset", 0) // 16 + len(stored))
                if not len(flawed) or not ((rows.start <= flawed) & (flawed < rows.stop)).any():
                    return keys[rows]  # (no key of these is zero, NaN or infinite)
                if not np.isfinite(norms[rows]).all():
                    self.fail(f"{name}: element {int(np.argmax(~np.isfinite(norms[rows])))} is NaN or infinite")
                return self._unit(keys[rows], norms[rows], where)
        values = self._converted(accessor, name, stored)
        if values.dtype != np.float64 or values.shape[1] != 4:
            return values  # (not rotation keys: the reader names the fault)
        keys = values[:, [3, 0, 1, 2]]
        return self._unit(keys, np.sqrt(np.einsum("ij,ij->i", keys, keys)), where, normalize=True)

    def _unit(self, keys: np.ndarray, norms: np.ndarray, where: str, normalize: bool = False) -> np.ndarray:
        """Rotation ``keys`` (k, 4) of lengths ``norms`` (k,), refused where one is shorter than
        :data:`ZERO_QUATERNION`; divided by them when ``normalize`` (else they are already), read-only."""
        if norms.min() < ZERO_QUATERNION:
            self.fail(f"{where}: rotation key {int(np.argmax(norms < ZERO_QUATERNION))} is the zero quaternion")
        if normalize:
            keys = keys / norms[:, None]
        keys.flags.writeable = False
        return keys

    def _quaternions(self, index, where: str):
        """Buffer view ``index``'s float32 words as rotation keys ``(x, y, z, w)`` of 16 bytes each:
        ``(keys, norms, flawed)``, the keys w-first (k, 4) float64 divided by their lengths ``norms``
        (k,) (NaN or infinite where a word is), read-only, and ``flawed``, the indices of the keys
        that are NaN, infinite or shorter than :data:`ZERO_QUATERNION` (in a good file, none);
        ``None`` when the budget cannot take them besides the accessors (each key is then read alone)."""
        data, offset, length, _ = self.get("view", index, f"{where}.bufferView")
        rows = length // 16
        if 40 * rows > self.budget:
            return None
        self.charge(40 * rows, f"bufferViews[{index}]")
        keys = np.frombuffer(data, "<f4", 4 * rows, offset).reshape(rows, 4)[:, [3, 0, 1, 2]].astype(np.float64)
        with np.errstate(invalid="ignore", over="ignore"):
            norms = np.sqrt(np.einsum("ij,ij->i", keys, keys))
            keys /= np.where(norms > 0, norms, 1.0)[:, None]  # (a zero key stays zero: refused where it is read)
        keys.flags.writeable = False
        norms.flags.writeable = False
        return keys, norms, np.flatnonzero(~(np.isfinite(norms) & (norms >= ZERO_QUATERNION)))

    def _times(self, index, where: str) -> np.ndarray:
        times = self.get("accessor", index, f"{where}.input")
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
        indices = self._sparse_part(indices_info, count, COMPONENTS[index_type], 1, f"{name}.indices")
        indices = indices[:, 0].astype(np.int64)
        if np.any(np.diff(indices) <= 0):
            self.fail(f"{name}.indices: must be strictly increasing")
        if indices[-1] >= len(values):
            self.fail(f"{name}.indices: index {int(indices[-1])} is past the accessor's {len(values)} elements")
        values = values.copy()
        values[indices] = self._sparse_part(values_info, count, COMPONENTS[component], width, f"{name}.values")
        return values

    def _sparse_part(self, info: dict, count: int, dtype, width: int, where: str) -> np.ndarray:
        """A sparse accessor's ``indices`` or ``values`` (``info``), tightly packed."""
        offset = self.integer(info, "byteOffset", where, default=0)
        return self._read(info.get("bufferView"), offset, count, dtype, width, where, strided=False)


_READERS = {
    kind: getattr(Document, f"_{kind}") for kind in ("buffer", "view", "accessor", "times", "rotations", "quaternions")
}
"""The method :meth:`Document.get` reads each kind with (looked up once, not per read: 1.6-2.8% of the Fox's load)."""
