"""Draco-compressed primitives (``KHR_draco_mesh_compression``), decoded with the optional DracoPy.

A compressed primitive keeps its ``attributes`` and ``indices`` accessors (their ``count``,
``componentType``, ``type`` and ``normalized``) but without buffer views; its extension object
names the buffer view of the Draco bitstream and, for each attribute, the Draco attribute's
unique id. :func:`decoded` decodes the bitstream and hands back every attribute as the accessor
would have read it (normalized integers as floats in [-1, 1] or [0, 1], as :mod:`._document`).
DracoPy is installed with ``pip install skinlab[draco]``.
"""

from __future__ import annotations

import importlib

import numpy as np

from ._document import COMPONENTS, Document

__all__ = ["decoded", "is_compressed", "EXTRA"]

EXTRA = "pip install skinlab[draco]"
"""How to install the decoder, named in the error when it is missing."""
_NORMALIZE = {5120: 127.0, 5121: 255.0, 5122: 32767.0, 5123: 65535.0}
"""The divisor of each normalized integer component type (the specification's decoding, as in :mod:`._document`)."""
_WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}


def is_compressed(primitive: dict) -> bool:
    """Whether ``primitive`` carries a ``KHR_draco_mesh_compression`` extension object."""
    extensions = primitive.get("extensions")
    return isinstance(extensions, dict) and "KHR_draco_mesh_compression" in extensions


def decoded(file: Document, primitive: dict, where: str) -> tuple:
    """The compressed ``primitive``'s ``(attributes, indices)``, decoded.

    Returns
    -------
    attributes : dict of str to numpy.ndarray
        Each attribute the extension names, (count, width), read-only: float64 for float or
        normalized components, else the accessor's integers.
    indices : numpy.ndarray, shape (3m, 1)
        The triangle corners, unsigned integers.

    Raises
    ------
    ValueError
        DracoPy is missing (naming :data:`EXTRA`), the bitstream does not decode, or what it holds
        disagrees with the primitive's accessors; the message names the file and ``where``.
    """
    name = f"{where}.extensions.KHR_draco_mesh_compression"
    info = primitive["extensions"]["KHR_draco_mesh_compression"]
    if type(info) is not dict or type(info.get("attributes")) is not dict:
        file.fail(f"{name}: needs 'bufferView' and an 'attributes' object")
    data, offset, length, _ = file.get("view", info.get("bufferView"), f"{name}.bufferView")
    try:
        draco = importlib.import_module("DracoPy")
    except ImportError:
        file.fail(f"{name}: the mesh is Draco-compressed; decoding it needs DracoPy: {EXTRA}")
    try:
        mesh = draco.decode(bytes(data[offset : offset + length]))
    except Exception as exc:  # DracoPy raises its own exception types (and RuntimeError) for a bad stream
        file.fail(f"{name}: the Draco bitstream does not decode ({type(exc).__name__}: {exc})")
    attributes = {}
    for semantic, unique_id in info["attributes"].items():
        accessor_index = primitive.get("attributes", {}).get(semantic)
        attributes[semantic] = _attribute(file, mesh, unique_id, accessor_index, f"{name}.attributes.{semantic}")
    faces = getattr(mesh, "faces", None)
    if faces is None:
        file.fail(f"{name}: the bitstream holds a point cloud, not triangles")
    indices = np.asarray(faces).reshape(-1, 1).astype(np.uint32)
    if "indices" in primitive:
        accessor = file.item("accessors", primitive["indices"], f"{where}.indices")
        if accessor.get("count") != len(indices):
            file.fail(
                f"{where}.indices: the accessor says {accessor.get('count')!r} indices, Draco decoded {len(indices)}"
            )
    indices.flags.writeable = False
    return attributes, indices


def _attribute(file: Document, mesh, unique_id, accessor_index, where: str) -> np.ndarray:
    """The Draco attribute ``unique_id`` of the decoded ``mesh`` as its accessor (``accessor_index``) reads."""
    accessor = file.item("accessors", accessor_index, f"{where} (its accessor in the primitive's attributes)")
    attribute = mesh.get_attribute_by_unique_id(unique_id) if type(unique_id) is int else None
    if attribute is None:
        file.fail(f"{where}: {unique_id!r} is not the id of an attribute in the Draco bitstream")
    values = np.asarray(attribute["data"])
    values = values.reshape(len(values), -1)
    component, kind = accessor.get("componentType"), accessor.get("type")
    if type(component) is not int or component not in COMPONENTS or type(kind) is not str or kind not in _WIDTH:
        file.fail(f"{where}: its accessor's componentType {component!r} / type {kind!r} is not read from Draco")
    if values.shape != (accessor.get("count"), _WIDTH[kind]):
        file.fail(
            f"{where}: the accessor says {accessor.get('count')!r} x {kind}, Draco decoded {values.shape[0]} x "
            f"{values.shape[1]}"
        )
    if accessor.get("normalized", False) is True and component in _NORMALIZE:
        values = np.maximum(values.astype(np.float64) / _NORMALIZE[component], -1.0)
    elif component == 5126:
        values = values.astype(np.float64)
        if not np.isfinite(values).all():
            file.fail(f"{where}: the decoded values contain NaN or infinite values")
    else:
        values = values.astype(COMPONENTS[component])
    values.flags.writeable = False
    return values
