"""The numpy core: rotations, skeletons, meshes, binding, skinning, animation, artifacts.

This layer imports numpy and scipy (the allow-list on docs/architecture.md, checked by
tests/test_architecture.py); the weight methods that follow the body load embreex and
robust_laplacian on first use. No OpenGL, no widgets, no plotting. One module per idea:

- :mod:`~skinlab.core.quaternion`, :mod:`~skinlab.core.dual_quaternion`,
  :mod:`~skinlab.core.complex2d`: the rotation algebras, as the course writes them; their
  unchecked kernels, shared by the fast paths, in ``core/_kernels.py``;
- :mod:`~skinlab.core.skeleton` (bones, the one forward kinematics, poses),
  :mod:`~skinlab.core.posing` (joint rotations from bend and twist angles),
  :mod:`~skinlab.core.ik` (inverse kinematics: limits, readable solvers, the robust layer);
- :mod:`~skinlab.core.mesh`, :mod:`~skinlab.core.binding` (``bind`` and ``Binding``),
  :mod:`~skinlab.core.weights` (the table of weight methods and their quality measures),
  :mod:`~skinlab.core.skinning` (the table of CPU skinning methods, each fast path beside its
  readable reference), :mod:`~skinlab.core.rig` (what every loader returns);
- :mod:`~skinlab.core.animation` and :mod:`~skinlab.core.tracks` (key frames),
  :mod:`~skinlab.core.retarget`, :mod:`~skinlab.core.artifacts` (measured flattening and
  pinching);
- :mod:`~skinlab.core.validation`: the one set of argument checks every layer uses;
- :mod:`~skinlab.core.testing`: seeded random rotations and skeletons and a quaternion
  comparison, shared by the tests and the course's exercise checks.
"""
