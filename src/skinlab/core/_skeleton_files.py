"""The skeleton's file methods, deprecated for one release: :class:`DeprecatedSkeletonFiles`.

A private module with public names inside. Skeleton files are a format
(:mod:`skinlab.formats.skinlab_json`), read and written by ``skinlab.load`` and ``skinlab.save``.
:class:`~skinlab.core.skeleton.Skeleton` keeps ``to_dict``, ``save``, ``from_dict`` and ``load``
from this base class; each warns and imports that module when called, the one upward import
the layers contract allows (its ``ignored_imports``). Remove this module, the base class and
that line of ``pyproject.toml`` with the shims.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from skinlab.core._io import warn_deprecated

if TYPE_CHECKING:
    from skinlab.core.skeleton import Skeleton

__all__ = ["DeprecatedSkeletonFiles"]


class DeprecatedSkeletonFiles:
    """``Skeleton.to_dict/save/from_dict/load``: each warns and calls :mod:`skinlab.formats.skinlab_json`."""

    def to_dict(self) -> dict:
        """Deprecated: ``skinlab.formats.skinlab_json.skeleton_to_dict(skeleton)``, the same dict."""
        from skinlab.formats.skinlab_json import skeleton_to_dict

        warn_deprecated("Skeleton.to_dict()", "skinlab.formats.skinlab_json.skeleton_to_dict(skeleton)")
        return skeleton_to_dict(self)

    def save(self, path) -> Path:
        """Deprecated: ``skinlab.save(path, skeleton)`` writes the same file (``docs/file_formats.md``)."""
        from skinlab.formats.skinlab_json import save_skinlab_json

        warn_deprecated("Skeleton.save(path)", "skinlab.save(path, skeleton)")
        return save_skinlab_json(path, self)

    @classmethod
    def from_dict(cls, data: dict, source: str = "skeleton data", text: str | None = None) -> Skeleton:
        """Deprecated: ``skinlab.formats.skinlab_json.skeleton_from_dict(data, source, text)``."""
        from skinlab.formats.skinlab_json import skeleton_from_dict

        warn_deprecated("Skeleton.from_dict(data)", "skinlab.formats.skinlab_json.skeleton_from_dict(data)")
        return skeleton_from_dict(data, source, text)

    @classmethod
    def load(cls, path) -> Skeleton:
        """Deprecated: ``skinlab.load(path).skeleton`` reads the same skeleton, errors naming the file and line."""
        from skinlab.formats.skinlab_json import load_skeleton

        warn_deprecated("Skeleton.load(path)", "skinlab.load(path).skeleton")
        return load_skeleton(path)
