"""File formats other programs write: Wavefront OBJ meshes, BVH motion capture, glTF 2.0 skinned models.

Imports the core layer only. skinlab's own versioned JSON files for skeletons and
animations are the core types' own persistence (``Skeleton.save``/``load``,
``SkeletonAnimation.save``/``load``), read through :mod:`skinlab.core._io`.
"""
