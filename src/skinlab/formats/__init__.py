"""File formats other programs write: Wavefront OBJ meshes, BVH motion capture, glTF 2.0 skinned models.

Imports the core layer only. :func:`skinlab.formats.samples.sample` (``skinlab.sample``) loads
the freely licensed rigs and motion capture shipped in ``formats/data`` (see its
``LICENSES.md``). skinlab's own versioned JSON files for skeletons and animations are the core
types' own persistence (``Skeleton.save``/``load``, ``SkeletonAnimation.save``/``load``), read
through :mod:`skinlab.core._io`.
"""
