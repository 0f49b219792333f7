"""File formats other programs write: Wavefront OBJ meshes, BVH motion capture, glTF 2.0 skinned models.

Imports the core layer only; the sample files shipped with skinlab, which these readers load,
belong to the models layer above (:func:`skinlab.models.sample`). skinlab's own versioned JSON
files for skeletons and animations are the core types' own persistence (``Skeleton.save``/``load``,
``SkeletonAnimation.save``/``load``), read through :mod:`skinlab.core._io`.
"""
