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
seeded poses cycled frame by frame, so each frame is a new pose for both. Before timing, every
pose's deformed positions from Blender must equal skinlab's to ``TOLERANCE``: a comparison of
different poses would prove nothing.

The same outputs on both sides, in two rows per mesh:

- **positions**: a skinlab frame sets the bones' rotations, runs forward kinematics and
  ``skin(binding, pose, normals=False)``; a Blender frame sets the pose bones' quaternions,
  evaluates the depsgraph (the armature modifier) and reads the deformed positions into numpy
  (``foreach_get``). This is what the armature modifier computes, so this row is issue 21's
  target: the same work and the same numbers on both sides.
- **+normals**: skinlab's default ``skin()`` (positions and unit normals) against the same
  Blender frame that also reads the evaluated mesh's vertex normals, which Blender computes on
  demand. The normals are not the same numbers: Blender recomputes them from the deformed
  triangles, skinlab moves the rest normals by each vertex's blended matrix (as its shader
  does); the header prints how far apart they are (about 3 degrees in the median, 45-60 at the
  99th percentile, at the creased joints of the bent poses). A renderer needs one or the
  other, so this row is what a frame with lighting costs on each side.

The floor column is the bare memory traffic of a positions-only frame at that size, timed in
the same rounds: numpy reading the weights, bone indices and rest positions and writing the
positions (no arithmetic), the least any skinning of this binding must spend.

The frames are timed in rounds (one of each task per round, as ``_timing.rounds_ms``, with an
untimed ``SETTLE_S`` sleep before each, so Blender's worker threads go idle instead of taking
the cores from the next task), twice: on the wall clock, and on the process's CPU time
(``time.process_time``: all of Blender's threads, and skinlab's one), which other processes
on the shared cores move less than the wall clock. The speed-up is the median over rounds of
Blender's time over skinlab's, its quartiles beside it, and the verdict says whether each
median reaches :data:`TARGET_SPEEDUP`.

The sleep and Blender's frame also evict the caches, so both sides run cold frames, as in an
application that does other work between frames; a cold numpy call costs 10-20 us against 1-2
warm. skinlab's 12k positions frame, compiled (:mod:`skinlab.core._compiled`), takes 0.6-0.7 ms
after the sleep (``set_rotations`` and forward kinematics about 0.2 ms of it); numpy's path
(``SKINLAB_COMPILED=0``, about 45 numpy calls) 1.0-1.4 ms; Blender's 1.7-2.4 ms.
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
"""Rounds per clock (wall, then CPU time) at each size."""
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

    def frame(self, quaternions: np.ndarray, normals: bool = False):
        """Pose the bones (``quaternions`` (n, 4) in skinlab's bone order, w-first, from
        :func:`blender_quaternions`), evaluate the armature modifier and read the deformed
        positions, shape (n_vertices, 3) float32, a view of a buffer the next frame overwrites;
        with ``normals`` also read the evaluated mesh's vertex normals (Blender computes them on
        demand) and return ``(positions, normals)``."""
        pose = self.armature_object.pose
        pose.bones.foreach_set("rotation_quaternion", quaternions[self._order].astype(np.float32).ravel())
        self.armature_object.update_tag(refresh={"DATA"})
        self._depsgraph.update()
        evaluated = self.mesh_object.evaluated_get(self._depsgraph).data
        evaluated.vertices.foreach_get("co", self._positions)
        if not normals:
            return self._positions.reshape(-1, 3)
        evaluated.vertex_normals.foreach_get("vector", self._normals)
        return self._positions.reshape(-1, 3), self._normals.reshape(-1, 3)


def check_same_pose(rig: BlenderRig, binding: skinlab.Binding, skeleton: skinlab.Skeleton, poses) -> dict:
    """Compare Blender's and skinlab's deformed meshes over ``poses`` (each a (n, 4) array of
    relative rotations): the largest coordinate difference (``"error"``) and the median and 99th
    percentile of the angle between Blender's vertex normals and skinlab's, in degrees
    (``"normal degrees"``, for the record: they are computed differently). Raises ``RuntimeError`` above
    :data:`TOLERANCE`, or when a pose barely moves the mesh (then the check proves nothing)."""
    rest = skeleton.rotations
    posed = skeleton.copy()
    rest_error = np.abs(rig.rest_matrices() - binding.bind_pose.joint_matrices()).max()
    worst, angles = 0.0, []
    for rotations in poses:
        posed.set_rotations(rotations)
        expected, normals = skinlab.skin(binding, posed.forward_kinematics())
        moved = np.abs(expected - binding.mesh.positions).max()
        positions, blender_normals = rig.frame(blender_quaternions(rest, rotations), normals=True)
        error = np.abs(positions - expected).max()
        if error > TOLERANCE or rest_error > TOLERANCE or moved < 1000 * TOLERANCE:
            raise RuntimeError(
                f"Blender's armature does not deform as skinlab does: rest bones differ by {rest_error:.2e}, "
                f"positions by {error:.2e} (tolerance {TOLERANCE:.0e}), the pose moves the mesh by {moved:.3f}"
            )
        worst = max(worst, error)
        cosines = np.einsum("ij,ij->i", normals, blender_normals) / np.linalg.norm(blender_normals, axis=1)
        angles.append(np.degrees(np.arccos(np.clip(cosines, -1.0, 1.0))))
    return {"error": worst, "normal degrees": np.percentile(np.concatenate(angles), [50, 99])}


def memory_floor(binding: skinlab.Binding):
    """A task that only moves a positions-only frame's data: it reads the weights, bone indices
    and rest positions and writes the positions, with no arithmetic to speak of."""
    (_, _, weights), *_ = binding.weight_blocks
    rest = binding.mesh.positions
    positions = np.empty_like(rest)

    def floor():
        weights.data.max()
        weights.indices.max()
        np.copyto(positions, rest)

    return floor


TASKS = ("skinlab positions", "Blender positions", "skinlab +normals", "Blender +normals", "floor")


def compare(n_vertices: int, rounds: int | None = None) -> dict:
    """Time skinlab's and Blender's frames (:data:`TASKS`) on the humanoid with ``n_vertices``,
    ``rounds`` rounds on the wall clock and as many in CPU time (default :data:`ROUNDS`); the
    rows' numbers."""
    rounds = rounds or ROUNDS[n_vertices]
    mesh, skeleton = models.humanoid(n_vertices)
    binding = skinlab.bind(mesh, skeleton, bones_per_vertex=4)
    rig = BlenderRig(binding)
    poses = seeded_rotations(skeleton, POSES, seed=n_vertices)
    checked = check_same_pose(rig, binding, skeleton, poses)
    posed = skeleton.copy()
    skinlab_poses = itertools.cycle(poses)
    blender_poses = itertools.cycle(blender_quaternions(skeleton.rotations, poses))

    def skinlab_frame(normals: bool):
        posed.set_rotations(next(skinlab_poses))
        return skinlab.skin(binding, posed.forward_kinematics(), normals=normals)

    tasks = [
        lambda: skinlab_frame(normals=False),
        lambda: rig.frame(next(blender_poses)),
        lambda: skinlab_frame(normals=True),
        lambda: rig.frame(next(blender_poses), normals=True),
        memory_floor(binding),
    ]
    times = {
        "wall": round_times_ms(tasks, repeats=rounds, warmup=5, settle=SETTLE_S),
        "CPU": round_times_ms(tasks, time.process_time, repeats=rounds, warmup=2, settle=SETTLE_S),
    }
    row = {"vertices": mesh.n_vertices, **checked}
    for clock, measured in times.items():
        row[clock] = {
            "ms": np.median(measured, axis=0),
            "speed-up": {
                outputs: np.percentile(measured[:, theirs] / measured[:, ours], [25, 50, 75])
                for outputs, (ours, theirs) in (("positions", (0, 1)), ("+normals", (2, 3)))
            },
        }
    return row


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
    ("outputs", 9),
    ("skinlab ms", 10),
    ("Blender ms", 10),
    ("speed-up", 8),
    ("quartiles", 11),
    ("CPU ms", 12),
    ("CPU speed-up", 12),
    ("quartiles", 11),
    ("floor ms", 8),
    (f"target >= {TARGET_SPEEDUP:.0f}x", 0),
)


def verdict(speedup: float) -> str:
    """``ok`` or ``below`` against :data:`TARGET_SPEEDUP`."""
    return "ok" if speedup >= TARGET_SPEEDUP else "below"


def table_rows(row: dict) -> list[str]:
    """The printed rows of :func:`compare`'s numbers, positions and +normals, under :data:`COLUMNS`."""
    lines = []
    for outputs, (ours, theirs) in (("positions", (0, 1)), ("+normals", (2, 3))):
        wall, cpu = row["wall"], row["CPU"]
        low, speedup, high = wall["speed-up"][outputs]
        cpu_low, cpu_speedup, cpu_high = cpu["speed-up"][outputs]
        cells = (
            f"{row['vertices']:,}",
            outputs,
            f"{wall['ms'][ours]:.3f}",
            f"{wall['ms'][theirs]:.3f}",
            f"{speedup:.2f}x",
            f"{low:.2f}-{high:.2f}x",
            f"{cpu['ms'][ours]:.2f}/{cpu['ms'][theirs]:.2f}",
            f"{cpu_speedup:.2f}x",
            f"{cpu_low:.2f}-{cpu_high:.2f}x",
            f"{wall['ms'][4]:.3f}",
            f"wall {verdict(speedup)}, CPU {verdict(cpu_speedup)}",
        )
        lines.append(" | ".join(f"{cell:>{width}}" for cell, (_, width) in zip(cells, COLUMNS)))
    return lines


def main() -> None:
    """Print two rows per mesh size (positions, +normals), or why the comparison was skipped."""
    try:
        import bpy
    except ImportError as error:
        skip_or_hand_over(error)
        return
    print(
        f"skinlab {skinlab.__version__} FK + skin() against Blender {bpy.app.version_string}'s armature modifier "
        f"(numpy {np.__version__}): humanoid, 4 bones per vertex, {POSES} seeded poses cycled"
    )
    rows = [compare(size) for size in SIZES]
    for row in rows:
        print(
            f"{row['vertices']:,} vertices: positions equal Blender's to {row['error']:.1e}; normals differ by "
            "{:.1f} degrees (median), {:.1f} (99th percentile)".format(*row["normal degrees"])
        )
    header = " | ".join(f"{name:>{width}}" for name, width in COLUMNS)
    print(header)
    print("-" * len(header))
    for row in rows:
        print("\n".join(table_rows(row)))
    print()
    print("ms: medians of wall time per frame (set the pose, FK or the depsgraph, read the outputs); speed-up:")
    print("Blender's time over skinlab's, the median of per-round ratios, quartiles beside it; CPU: the same in")
    print("process CPU time (skinlab/Blender ms; all of Blender's threads), which other processes on the cores")
    print("move less; floor: reading the binding and writing the positions, no arithmetic. positions is the")
    print("like-for-like row (what the armature modifier computes); +normals is skin()'s default call against")
    print("Blender also reading the normals it computes on demand.")


if __name__ == "__main__":
    main()
