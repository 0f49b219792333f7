"""Forward kinematics + skinning against Blender's armature modifier (issue 21).

Run: ``make bench``, or ``python benchmarks/bench_blender.py`` in an interpreter where both
skinlab and ``bpy`` (Blender as a Python module, from PyPI) import. The bpy 5.0 wheels need
Python 3.11 and ``numpy<2``, so bpy goes into a venv of its own rather than the project's (whose
numpy 2 every other benchmark measures)::

    python3.11 -m venv .venv-bpy && .venv-bpy/bin/pip install -e ".[blender]"
    .venv-bpy/bin/python benchmarks/bench_blender.py
    SKINLAB_BPY_PYTHON=.venv-bpy/bin/python make bench      # the project's venv hands over to it

Without bpy, and without :data:`BPY_PYTHON` naming a Python that has it, it prints why it
skipped and exits 0.

Both sides run in this one process on the same data: the humanoid at 12,000 and 100,000
vertices, its distance binding (4 bones per vertex, given to Blender as vertex groups), and
seeded poses cycled frame by frame, so each frame is a new pose for both. A skinlab frame sets the
bones' rotations, runs forward kinematics and ``skin()`` (positions and normals). A Blender
frame sets the pose bones' quaternions, evaluates the depsgraph (the armature modifier) and reads
the deformed positions (``foreach_get``); a second Blender column also reads the normals,
which Blender computes on demand. Before timing, every pose's deformed positions from
Blender must equal skinlab's to ``TOLERANCE``: a comparison of different poses would prove
nothing.

The frames are timed in rounds (one frame of each per round, as ``_timing.rounds_ms``), wall
clock (Blender's modifier is multi-threaded); the speed-up is the median over rounds of
Blender's time over skinlab's, with its quartiles, which show how much the shared machine
moved the ratio. A second series takes the same ratio in the process's CPU time (Blender's
worker threads included), which other processes on the cores move less.
"""

from __future__ import annotations

import itertools
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import skinlab
from skinlab import models
from skinlab import quaternion as Q

sys.path.insert(0, str(Path(__file__).parent))
from _timing import round_times_ms  # noqa: E402

SIZES = (12_000, 100_000)
TARGET_SPEEDUP = 2.0
"""skinlab's frame should take at most half of Blender's (issue 21)."""
POSES = 4
TOLERANCE = 1e-5
"""Largest difference of a deformed coordinate, Blender against skinlab (the humanoid is 1.8 tall;
Blender computes in float32)."""
ROUNDS = {12_000: 200, 100_000: 40}
SETTLE_S = 0.005
"""Untimed sleep before each timed frame: Blender's TBB workers go idle instead of spinning on
the cores the next frame (skinlab's) runs on."""
BPY_PYTHON = "SKINLAB_BPY_PYTHON"
"""Environment variable: a Python with bpy and skinlab that runs this benchmark when this
interpreter has no bpy (``make bench`` runs in the project's venv, whose numpy 2 bpy cannot use)."""


def seeded_rotations(skeleton: skinlab.Skeleton, count: int, seed: int = 0) -> np.ndarray:
    """``count`` poses of the skeleton: each bone's rest rotation times a seeded bend of up to
    0.6 rad, shape (count, n_bones, 4), w-first."""
    rng = np.random.default_rng(seed)
    n = skeleton.n_bones
    bends = Q.from_axis_angle(rng.normal(size=(count, n, 3)), rng.uniform(-0.6, 0.6, (count, n)))
    return Q.multiply(skeleton.rotations, bends)


def blender_quaternions(rest_rotations: np.ndarray, rotations: np.ndarray) -> np.ndarray:
    """Blender's pose-bone quaternions (w-first, as skinlab's) for skinlab's relative rotations.

    A pose bone's rotation acts in its rest frame, after the rest rotation relative to its
    parent: ``rest * pose == rotations``, so ``pose = conj(rest) * rotations``.
    """
    return Q.multiply(Q.conjugate(rest_rotations), rotations)


class BlenderRig:
    """The bound mesh as a Blender mesh object deformed by an armature modifier, in a fresh scene.

    The armature's bones are the bind pose's: each edit bone's matrix is the bone's world
    orientation and head (Blender's bone axis is its local Y, as skinlab's, so this sets the
    roll), parented and connected as in the skeleton. The weights go to vertex groups named
    after the bones.
    """

    def __init__(self, binding: skinlab.Binding):
        import bpy

        self._bpy = bpy
        bpy.ops.wm.read_factory_settings(use_empty=True)
        self.n_vertices = binding.n_vertices
        self.mesh_object = self._mesh_object(binding.mesh)
        self.armature_object = self._armature_object(binding.bind_pose)
        self._vertex_groups(binding)
        modifier = self.mesh_object.modifiers.new("Armature", "ARMATURE")
        modifier.object = self.armature_object
        names = binding.bind_pose.names
        self._order = [names.index(bone.name) for bone in self.armature_object.pose.bones]
        self._depsgraph = bpy.context.evaluated_depsgraph_get()
        self._positions = np.empty(3 * self.n_vertices, np.float32)
        self._normals = np.empty(3 * self.n_vertices, np.float32)

    def _mesh_object(self, mesh: skinlab.Mesh):
        bpy = self._bpy
        data = bpy.data.meshes.new("humanoid")
        triangles = mesh.triangles.astype(np.int32)
        data.vertices.add(mesh.n_vertices)
        data.vertices.foreach_set("co", mesh.positions.astype(np.float32).ravel())
        data.loops.add(triangles.size)
        data.loops.foreach_set("vertex_index", triangles.ravel())
        data.polygons.add(len(triangles))
        data.polygons.foreach_set("loop_start", np.arange(0, triangles.size, 3, dtype=np.int32))
        data.update()
        if data.validate():
            raise ValueError("mesh: Blender had to correct the humanoid's triangles")
        obj = bpy.data.objects.new("humanoid", data)
        bpy.context.scene.collection.objects.link(obj)
        return obj

    def _armature_object(self, bind_pose: skinlab.Pose):
        bpy = self._bpy
        from mathutils import Matrix

        armature = bpy.data.armatures.new("skeleton")
        obj = bpy.data.objects.new("skeleton", armature)
        bpy.context.scene.collection.objects.link(obj)
        bpy.context.view_layer.objects.active = obj
        bpy.ops.object.mode_set(mode="EDIT")
        matrices = bind_pose.joint_matrices()
        for i, name in enumerate(bind_pose.names):
            bone = armature.edit_bones.new(name)
            bone.head, bone.tail = bind_pose.heads[i], bind_pose.tails[i]
            bone.matrix = Matrix(matrices[i].tolist())
            if bind_pose.parents[i] >= 0:
                bone.parent = armature.edit_bones[bind_pose.names[bind_pose.parents[i]]]
                bone.use_connect = True
        bpy.ops.object.mode_set(mode="OBJECT")
        return obj

    def _vertex_groups(self, binding: skinlab.Binding) -> None:
        groups = [self.mesh_object.vertex_groups.new(name=name) for name in binding.bind_pose.names]
        for vertex, (bones, weights) in enumerate(zip(binding.bone_indices.tolist(), binding.weights.tolist())):
            for bone, weight in zip(bones, weights):
                if weight > 0.0:
                    groups[bone].add([vertex], weight, "REPLACE")

    def rest_matrices(self) -> np.ndarray:
        """The armature's rest bone matrices in skinlab's bone order, shape (n, 4, 4)."""
        bones = self.armature_object.data.bones
        matrices = np.array([np.array(bone.matrix_local) for bone in bones])
        return matrices[np.argsort(self._order)]

    def frame(self, quaternions: np.ndarray, normals: bool = False) -> np.ndarray:
        """Pose the bones (``quaternions`` (n, 4) in skinlab's bone order, w-first, from
        :func:`blender_quaternions`), evaluate the armature modifier and read the deformed
        positions, shape (n_vertices, 3) float32, a view of a buffer the next frame overwrites;
        with ``normals`` also read the evaluated mesh's vertex normals."""
        pose = self.armature_object.pose
        pose.bones.foreach_set("rotation_quaternion", quaternions[self._order].astype(np.float32).ravel())
        self.armature_object.update_tag(refresh={"DATA"})
        self._depsgraph.update()
        evaluated = self.mesh_object.evaluated_get(self._depsgraph).data
        evaluated.vertices.foreach_get("co", self._positions)
        if normals:
            evaluated.vertex_normals.foreach_get("vector", self._normals)
        return self._positions.reshape(-1, 3)


def check_same_pose(rig: BlenderRig, binding: skinlab.Binding, skeleton: skinlab.Skeleton, poses) -> float:
    """The largest coordinate difference between Blender's and skinlab's deformed meshes over
    ``poses`` (each a (n, 4) array of relative rotations); raises ``RuntimeError`` above
    :data:`TOLERANCE`, or when a pose barely moves the mesh (then the check proves nothing)."""
    rest = skeleton.rotations
    posed = skeleton.copy()
    rest_error = np.abs(rig.rest_matrices() - binding.bind_pose.joint_matrices()).max()
    worst = 0.0
    for rotations in poses:
        posed.set_rotations(rotations)
        expected, _ = skinlab.skin(binding, posed.forward_kinematics())
        moved = np.abs(expected - binding.mesh.positions).max()
        error = np.abs(rig.frame(blender_quaternions(rest, rotations)) - expected).max()
        if error > TOLERANCE or rest_error > TOLERANCE or moved < 1000 * TOLERANCE:
            raise RuntimeError(
                f"Blender's armature does not deform as skinlab does: rest bones differ by {rest_error:.2e}, "
                f"positions by {error:.2e} (tolerance {TOLERANCE:.0e}), the pose moves the mesh by {moved:.3f}"
            )
        worst = max(worst, error)
    return worst


def compare(n_vertices: int) -> dict:
    """Time skinlab's and Blender's frames on the humanoid with ``n_vertices``; the row's numbers."""
    mesh, skeleton = models.humanoid(n_vertices)
    binding = skinlab.bind(mesh, skeleton, bones_per_vertex=4)
    rig = BlenderRig(binding)
    poses = seeded_rotations(skeleton, POSES, seed=n_vertices)
    error = check_same_pose(rig, binding, skeleton, poses)
    posed = skeleton.copy()
    skinlab_poses = itertools.cycle(poses)
    blender_poses = itertools.cycle(blender_quaternions(skeleton.rotations, poses))

    def skinlab_frame():
        posed.set_rotations(next(skinlab_poses))
        skinlab.skin(binding, posed.forward_kinematics())

    tasks = [
        skinlab_frame,
        lambda: rig.frame(next(blender_poses)),
        lambda: rig.frame(next(blender_poses), normals=True),
    ]
    wall = round_times_ms(tasks, repeats=ROUNDS[n_vertices], warmup=5, settle=SETTLE_S)
    cpu = round_times_ms(tasks, time.process_time, repeats=ROUNDS[n_vertices] // 2, warmup=2, settle=SETTLE_S)
    speedups = wall[:, 1:] / wall[:, :1]
    return {
        "vertices": mesh.n_vertices,
        "error": error,
        "ms": np.median(wall, axis=0),
        "speedup": np.median(speedups, axis=0),
        "quartiles": np.percentile(speedups[:, 0], [25, 75]),
        "best speedup": wall[:, 1].min() / wall[:, 0].min(),
        "cpu speedup": np.median(cpu[:, 1] / cpu[:, 0]),
    }


def skip_or_hand_over(error: ImportError) -> None:
    """Without bpy here: run this benchmark in the Python that :data:`BPY_PYTHON` names, or say
    why it is skipped and how to set it up."""
    other = os.environ.get(BPY_PYTHON)
    if other:
        environment = {key: value for key, value in os.environ.items() if key != BPY_PYTHON}
        subprocess.run([other, __file__], check=True, env=environment)
        return
    print(f"bench_blender: skipped, no bpy in {sys.executable} ({error}).")
    print("  bpy 5.0 needs Python 3.11 and numpy<2, so it gets a venv of its own:")
    print('  python3.11 -m venv .venv-bpy && .venv-bpy/bin/pip install -e ".[blender]"')
    print(f"  then: {BPY_PYTHON}=.venv-bpy/bin/python make bench, or .venv-bpy/bin/python {__file__}")


COLUMNS = (
    ("vertices", 9),
    ("max |diff|", 10),
    ("skinlab ms", 10),
    ("Blender ms", 10),
    ("+normals ms", 11),
    ("speed-up", 8),
    ("quartiles", 11),
    ("best", 6),
    ("+normals", 8),
    ("CPU", 6),
    (f"target >= {TARGET_SPEEDUP:.0f}x", 0),
)


def table_row(row: dict) -> str:
    """One printed row of :func:`compare`'s numbers, under :data:`COLUMNS`."""
    ours, theirs, with_normals = row["ms"]
    speedup, speedup_normals = row["speedup"]
    low, high = row["quartiles"]
    cells = (
        f"{row['vertices']:,}",
        f"{row['error']:.1e}",
        f"{ours:.3f}",
        f"{theirs:.3f}",
        f"{with_normals:.3f}",
        f"{speedup:.2f}x",
        f"{low:.2f}-{high:.2f}x",
        f"{row['best speedup']:.2f}x",
        f"{speedup_normals:.2f}x",
        f"{row['cpu speedup']:.2f}x",
        "ok" if speedup >= TARGET_SPEEDUP else "below target",
    )
    return " | ".join(f"{cell:>{width}}" for cell, (_, width) in zip(cells, COLUMNS))


def main() -> None:
    """Print one row per mesh size, or why the comparison was skipped."""
    try:
        import bpy
    except ImportError as error:
        skip_or_hand_over(error)
        return
    print(
        f"skinlab {skinlab.__version__} FK + skin() against Blender {bpy.app.version_string}'s armature modifier "
        f"(numpy {np.__version__}): humanoid, 4 bones per vertex, {POSES} seeded poses cycled"
    )
    header = " | ".join(f"{name:>{width}}" for name, width in COLUMNS)
    print(header)
    print("-" * len(header))
    for size in SIZES:
        print(table_row(compare(size)))
    print()
    print("ms: medians of wall time per frame; speed-up: Blender's time over skinlab's, the median of per-round")
    print("ratios, quartiles beside it; best: the ratio of the fastest frames; CPU: the median ratio of the")
    print("process's CPU time (all of Blender's threads), less moved by other processes on the cores than the")
    print("wall clock, which the target (the verdict) is about.")
    print("skinlab computes positions and normals, the Blender column positions only (+normals reads them too).")


if __name__ == "__main__":
    main()
