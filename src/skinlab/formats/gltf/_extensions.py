"""The extensions a file requires, checked before anything is read from it.

The glTF 2.0 specification (section 3.12) says a loader must refuse a file whose
``extensionsRequired`` lists an extension it does not support, and one whose ``asset.minVersion``
is newer than the versions it reads. :func:`check_required` does both, naming the extension.

Supported: ``KHR_mesh_quantization`` (integer attributes, decoded as the accessors say),
``KHR_draco_mesh_compression`` (through the optional DracoPy, :mod:`._draco`), and the extensions
of materials and textures (``KHR_materials_*``, ``KHR_texture_transform``, ``KHR_texture_basisu``,
``EXT_texture_webp``, ``EXT_texture_avif``), which change how a surface looks, never its geometry:
skinlab reads no materials or textures, so it ignores them harmlessly. Everything else is refused,
``EXT_meshopt_compression`` with a hint of how to decompress it.
"""

from __future__ import annotations

from ._document import Document

__all__ = ["check_required", "SUPPORTED", "DRACO", "QUANTIZATION"]

DRACO = "KHR_draco_mesh_compression"
QUANTIZATION = "KHR_mesh_quantization"
SUPPORTED = frozenset(
    {DRACO, QUANTIZATION, "KHR_texture_transform", "KHR_texture_basisu", "EXT_texture_webp", "EXT_texture_avif"}
)
"""The required extensions :func:`skinlab.load_gltf` reads (besides every ``KHR_materials_*``)."""
_HINTS = {
    "EXT_meshopt_compression": (
        "its buffers are meshoptimizer-compressed and skinlab has no decoder; write the file without "
        "compression (for example gltfpack without -c, or gltf-transform copy) and load that"
    ),
}


def supported(name: str) -> bool:
    """Whether skinlab reads a file that requires extension ``name``."""
    return name in SUPPORTED or name.startswith("KHR_materials_")


def check_required(file: Document) -> None:
    """Refuse ``file`` if it requires an extension or a glTF version this reader does not support.

    Raises
    ------
    ValueError
        Naming the file, ``extensionsRequired[k]`` and the extension (with a hint for
        ``EXT_meshopt_compression``), or ``asset.minVersion``.
    """
    asset = file.doc.get("asset")
    version = asset.get("minVersion", "2.0") if isinstance(asset, dict) else "2.0"
    if version != "2.0":
        file.fail(f"asset.minVersion: the file needs a glTF reader of version {version!r}; this one reads 2.0")
    required = file.doc.get("extensionsRequired", [])
    if type(required) is not list:
        file.fail("extensionsRequired: must be a list of extension names")
    for k, name in enumerate(required):
        if type(name) is not str:
            file.fail(f"extensionsRequired[{k}]: {name!r} is not an extension name")
        if not supported(name):
            hint = _HINTS.get(name, "skinlab does not decode it, so the model would load wrong")
            file.fail(f"extensionsRequired[{k}]: the file requires {name}; {hint}")
