"""The numpy core: rotations, skeletons, meshes, binding, skinning, animation, artifacts.

This layer imports numpy and scipy only (checked by the import-linter contracts in
``pyproject.toml``): no OpenGL, no widgets, no plotting. One module per idea:

- :mod:`~skinlab.core.quaternion`, :mod:`~skinlab.core.dual_quaternion`,
  :mod:`~skinlab.core.complex2d`: the rotation algebras;
- :mod:`~skinlab.core.skeleton` (bones, forward kinematics, poses),
  :mod:`~skinlab.core.posing` (joint rotations from bend and twist angles),
  :mod:`~skinlab.core.ik` (inverse kinematics with joint limits);
- :mod:`~skinlab.core.mesh`, :mod:`~skinlab.core.binding` (weights),
  :mod:`~skinlab.core.skinning` (LBS and DQS, each fast path beside its readable reference);
- :mod:`~skinlab.core.animation` (key frames), :mod:`~skinlab.core.artifacts` (measured
  flattening and pinching);
- :mod:`~skinlab.core.validation`: the one set of argument checks every layer uses;
- :mod:`~skinlab.core.testing`: seeded random rotations and skeletons and a quaternion
  comparison, shared by the tests and the course's exercise checks.
"""
