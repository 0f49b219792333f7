"""CPU skinning and binding speed (issue: numpy core).

Run: ``make bench`` or ``.venv/bin/python benchmarks/bench_skinning.py``.

Prints medians of repeated runs, 4 bones per vertex, on the procedural humanoid: ``skin()``
(positions and normals, against its target), ``skin(normals=False)`` (positions alone), and in
the same run the ratio against the plain reference implementation (``skin_reference``) and, when
libigl is installed (``pip install libigl``), against libigl's ``lbs_matrix`` approach (dense
``M @ T``) on the same data, positions against positions.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import skinlab
from skinlab import models
from skinlab import quaternion as Q
from skinlab.core.skinning import _rest_to_pose

sys.path.insert(0, str(Path(__file__).parent))
from _timing import median_ms, tiled, verdict  # noqa: E402

TARGETS_MS = {12_000: 1.5, 100_000: 12.0, 1_000_000: 150.0}
BIND_TARGET_S = 0.5


def random_pose(skeleton: skinlab.Skeleton, seed: int = 0) -> skinlab.Pose:
    rng = np.random.default_rng(seed)
    posed = skeleton.copy()
    bends = Q.from_axis_angle(rng.normal(size=(skeleton.n_bones, 3)), rng.uniform(-0.6, 0.6, skeleton.n_bones))
    posed.set_rotations(Q.multiply(skeleton.rotations, bends))
    return posed.forward_kinematics()


def igl_setup(binding: skinlab.Binding, pose: skinlab.Pose):
    """libigl's formulation: M = lbs_matrix(V, W) (n x 4m, dense) and T stacking each bone's affine."""
    import igl

    n, m = binding.n_vertices, binding.n_bones
    dense_weights = np.zeros((n, m))
    np.put_along_axis(dense_weights, binding.bone_indices.astype(np.int64), binding.weights, axis=1)
    M = igl.lbs_matrix(binding.mesh.positions, dense_weights)
    affine = _rest_to_pose(binding, pose)
    rotation, translation = affine[:, :, :3], affine[:, :, 3]
    T = np.concatenate([np.concatenate([r.T, t[None]], axis=0) for r, t in zip(rotation, translation)], axis=0)
    return M, T


def main() -> None:
    try:
        import igl  # noqa: F401

        have_igl = True
    except ImportError:
        have_igl = False
    mesh, skeleton = models.humanoid(12_000)
    bind_ms = median_ms(lambda: skinlab.bind(mesh, skeleton, bones_per_vertex=4), repeats=5, warmup=1)
    binding12 = skinlab.bind(mesh, skeleton, bones_per_vertex=4)
    mesh100, skeleton100 = models.humanoid(100_000)
    binding100 = skinlab.bind(mesh100, skeleton100, bones_per_vertex=4)
    cases = {
        12_000: (binding12, skeleton),
        100_000: (binding100, skeleton100),
        1_000_000: (tiled(binding100, 10), skeleton100),
    }
    print(
        f"skinlab {skinlab.__version__} CPU skinning benchmark: humanoid, {skeleton.n_bones} bones, 4 bones per vertex"
    )
    print(
        f"bind() of the {mesh.n_vertices}-vertex humanoid: {bind_ms / 1e3:.3f} s  "
        f"(target <= {BIND_TARGET_S} s: {verdict(bind_ms / 1e3, BIND_TARGET_S)})"
    )
    print()
    header = (
        f"{'vertices':>10} | {'skin() ms':>9} | {'target':>6} | {'':>4} | {'positions ms':>12} | "
        f"{'reference ms':>12} | {'speed-up':>8}"
    )
    if have_igl:
        header += f" | {'libigl M@T ms':>13} | {'vs libigl':>9}"
    print(header)
    print("-" * len(header))
    for target, (binding, bound_skeleton) in cases.items():
        pose = random_pose(bound_skeleton, seed=target)
        repeats = 5 if target >= 1_000_000 else 15
        fast = median_ms(lambda: skinlab.skin(binding, pose), repeats=repeats)
        positions = median_ms(lambda: skinlab.skin(binding, pose, normals=False), repeats=repeats)
        reference = median_ms(lambda: skinlab.skin_reference(binding, pose), repeats=3, warmup=1)
        row = (
            f"{binding.n_vertices:>10,} | {fast:>9.2f} | {TARGETS_MS[target]:>6.1f} | "
            f"{verdict(fast, TARGETS_MS[target]):>4} | {positions:>12.2f} | "
            f"{reference:>12.1f} | {reference / fast:>7.1f}x"
        )
        if have_igl:
            M, T = igl_setup(binding, pose)
            np.testing.assert_allclose(M @ T, skinlab.skin(binding, pose, normals=False), atol=1e-9)
            igl_ms = median_ms(lambda: M @ T, repeats=repeats)
            row += f" | {igl_ms:>13.2f} | {igl_ms / positions:>8.1f}x"
            del M
        print(row)
    print()
    print("skin() computes positions and unit normals, positions ms skin(normals=False); vs libigl compares")
    print("libigl's positions with skin(normals=False).")
    if not have_igl:
        print("libigl not installed: `pip install libigl` adds its lbs_matrix comparison.")


if __name__ == "__main__":
    main()
