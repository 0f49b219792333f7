"""Real rigs and real motion: file loading and the matrix palette, each beside a baseline in the same run.

Run: ``make bench`` or ``.venv/bin/python benchmarks/bench_rigs.py``.

- Loading the embedded Fox ``.gltf`` and skinning it, against ``json.load`` plus
  ``base64.b64decode`` of the same file (target: within 3x, issue 11's; since the reader was split
  into ``formats/gltf/`` for code a student can read, it gave up the per-view accessor blocks that
  held it there, and it reads about 4x: the verdict says OVER until the animations' accessors are
  read as fast again); beside it the same parsing with the libraries
  ``load_gltf`` parses with (``orjson``, ``pybase64``), which take under a third of that time.
- Loading a 4,000-frame BVH (the CMU clip's header and its 16 frames repeated with noise),
  against ``numpy.loadtxt`` on its MOTION block, the two timed in alternation (target: within 2x).
- Sampling one pose of an animation (``apply``: every track at one time), the Fox's ``Walk`` (its
  joints' own tracks) and the 4,000-frame BVH (key poses), against one ``forward_kinematics``
  of the same skeleton, the step that follows it in every frame.
- The matrix palette on the CPU at 100k vertices against the thesis's local-copy formula
  (``skin_reference``) and the fast ``lbs`` path (target: no slower than the thesis path), and
  on the GPU (transform feedback) with the bytes per vertex each shader reads.
"""

from __future__ import annotations

import base64
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import orjson
import pybase64

import skinlab
from skinlab.core.mesh import compute_normals
from skinlab.models.samples import sample_path

sys.path.insert(0, str(Path(__file__).parent))
from _timing import median_ms, paired_ms, rounds_ms, tiled, verdict  # noqa: E402

FRAMES = 4_000


def bench_gltf() -> None:
    path = sample_path("fox_gltf")

    def baseline():
        with open(path, encoding="utf-8") as handle:
            doc = json.load(handle)
        return [base64.b64decode(b["uri"].split(",", 1)[1]) for b in doc["buffers"]]

    def load_and_skin(file=path):
        rig = skinlab.load_gltf(file)
        return skinlab.skin(rig.binding, rig.skeleton.forward_kinematics())

    with tempfile.TemporaryDirectory() as folder:
        still = Path(folder) / "fox_without_animations.gltf"
        doc = json.loads(path.read_text(encoding="utf-8"))
        del doc["animations"]  # the same buffers: only the 3 animations' 63 channels are not imported
        still.write_text(json.dumps(doc), encoding="utf-8")

        def own_parsing():  # what load_gltf parses the same file with
            doc = orjson.loads(path.read_bytes().decode("utf-8-sig"))
            return [pybase64.b64decode(b["uri"].split(",", 1)[1], validate=True) for b in doc["buffers"]]

        tasks = [baseline, load_and_skin, lambda: load_and_skin(still), lambda: array_floor(path), own_parsing]
        (floor, ours, without, arrays, parsing), ratios = rounds_ms(tasks, repeats=41)
        _, cpu = rounds_ms(tasks, time.thread_time, repeats=41)
    ratio = ratios[1]
    print(f"Fox.gltf: json.load + b64decode {floor:7.2f} ms   load_gltf + skin {ours:7.2f} ms   ratio {ratio:5.2f}")
    print(f"          without the animations' import {without:7.2f} ms   ratio {ratios[2]:5.2f}")
    print(f"          array floor (json, base64, accessors, normals, rotations, palette skin) {arrays:7.2f} ms", end="")
    print(f"   ratio {ratios[3]:5.2f}")
    print(
        f"          CPU time (thread_time: not the other processes' slices): ratio {cpu[1]:5.2f}, "
        f"without animations {cpu[2]:5.2f}, array floor {cpu[3]:5.2f}"
    )
    print(
        f"          load_gltf's own parsing (orjson.loads + pybase64.b64decode) {parsing:7.2f} ms"
        f"   ratio {ratios[4]:5.2f}"
    )
    print("          (ratios: medians over 41 rounds of one run of each task, each over the round's baseline)")
    print(f"          target <= 3x: {verdict(ratio, 3.0)}")


def array_floor(path: Path):
    """The array work any reader of the Fox into skinned positions and animation tracks does, done
    plainly: no checks, no objects, no Python per vertex.

    json and base64; the accessors the load reads (positions, joints, weights, inverse bind
    matrices, the animations' key times and values) as float64 strided views; the mesh's normals
    (the file has none); every rotation output reordered to w-first and normalized, once per
    buffer view, each channel a slice; and the rest pose skinned as glTF's palette (positions
    and normals blended from the joint matrices). What load_gltf + skin do beyond this is the
    checks that name a bad file's places, the skeleton's forward kinematics and skinlab's types.
    """
    with open(path, encoding="utf-8") as handle:
        doc = json.load(handle)
    data = base64.b64decode(doc["buffers"][0]["uri"].split(",", 1)[1])
    sizes = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}
    kinds = {5126: "<f4", 5123: "<u2", 5121: "<u1"}
    accessors, views = doc["accessors"], doc["bufferViews"]

    def read(index):
        accessor = accessors[index]
        view = views[accessor["bufferView"]]
        dtype, width = np.dtype(kinds[accessor["componentType"]]), sizes[accessor["type"]]
        stride = view.get("byteStride", dtype.itemsize * width)
        start = view.get("byteOffset", 0) + accessor.get("byteOffset", 0)
        return np.ndarray((accessor["count"], width), dtype, data, start, (stride, dtype.itemsize))

    attributes = doc["meshes"][0]["primitives"][0]["attributes"]
    positions = read(attributes["POSITION"]).astype(np.float64)
    joints = read(attributes["JOINTS_0"]).astype(np.intp)
    weights = read(attributes["WEIGHTS_0"]).astype(np.float64)
    inverse_binds = read(doc["skins"][0]["inverseBindMatrices"]).astype(np.float64).reshape(-1, 4, 4)
    normals = compute_normals(positions, np.arange(len(positions)).reshape(-1, 3))
    blocks, tracks = {}, []
    for animation in doc["animations"]:
        for channel in animation["channels"]:
            sampler = animation["samplers"][channel["sampler"]]
            times = read(sampler["input"])[:, 0].astype(np.float64)
            output = accessors[sampler["output"]]
            if channel["target"]["path"] != "rotation":
                tracks.append((times, read(sampler["output"]).astype(np.float64)))
                continue
            view = output["bufferView"]
            if view not in blocks:
                block = np.frombuffer(data, "<f4", views[view]["byteLength"] // 4, views[view].get("byteOffset", 0))
                block = block.reshape(-1, 4)[:, [3, 0, 1, 2]].astype(np.float64)
                blocks[view] = block / np.sqrt(np.einsum("ij,ij->i", block, block))[:, None]
            first = output.get("byteOffset", 0) // 16
            tracks.append((times, blocks[view][first : first + output["count"]]))
    palette = np.linalg.inv(inverse_binds.transpose(0, 2, 1)) @ inverse_binds.transpose(0, 2, 1)  # G(bind) IBM
    blended = np.einsum("vk,vkij->vij", weights, palette[joints][:, :, :3])
    skinned = np.einsum("vij,vj->vi", blended[:, :, :3], positions) + blended[:, :, 3]
    turned = np.einsum("vij,vj->vi", blended[:, :, :3], normals)
    return skinned, turned / np.sqrt(np.einsum("ij,ij->i", turned, turned))[:, None], tracks


def long_bvh(folder: Path) -> Path:
    """The CMU clip's header with FRAMES frames: its 16 frames repeated, with noise."""
    text = sample_path("cmu_01_02").read_text().replace("\r\n", "\n")
    head, motion = text.split("MOTION\n", 1)
    rows = np.array([line.split() for line in motion.strip().split("\n")[2:]], dtype=float)
    rng = np.random.default_rng(0)
    frames = rows[np.arange(FRAMES) % len(rows)] + rng.normal(scale=0.01, size=(FRAMES, rows.shape[1]))
    body = "\n".join(" ".join(f"{x:.6f}" for x in row) for row in frames)
    path = folder / "long.bvh"
    path.write_text(f"{head}MOTION\nFrames: {FRAMES}\nFrame Time: 0.0083333\n{body}\n")
    return path


def bench_bvh() -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = long_bvh(Path(folder))
        lines = path.read_text().split("\n")
        skip = lines.index("MOTION") + 3
        channels = len(lines[skip].split())
        floor, ours, ratio = paired_ms(lambda: np.loadtxt(path, skiprows=skip), lambda: skinlab.load_bvh(path))
    print(
        f"BVH, {FRAMES} frames, {channels} channels: loadtxt {floor:7.1f} ms   load_bvh {ours:7.1f} ms   "
        f"ratio {ratio:.2f} (median of alternated pairs)"
    )
    print(f"          target <= 2x: {verdict(ratio, 2.0)}")


def bench_sampling() -> None:
    rig = skinlab.load_gltf(sample_path("fox_gltf"))
    with tempfile.TemporaryDirectory() as folder:
        clip_rig = skinlab.load_bvh(long_bvh(Path(folder)))
        clip_skeleton, clip = clip_rig.skeleton, clip_rig.animation
    for label, skeleton, animation in (
        ("Fox Walk", rig.skeleton, rig.animations["Walk"]),
        ("BVH", clip_skeleton, clip),
    ):
        posed = skeleton.copy()
        times = iter(np.random.default_rng(1).uniform(0.0, animation.duration, 10_000))
        apply = median_ms(lambda: animation.apply(posed, next(times)), repeats=201)
        kinematics = median_ms(posed.forward_kinematics, repeats=201)
        print(
            f"{label:8s} ({animation.n_bones} bones, {animation.n_keys} key times): apply {apply * 1e3:6.1f} us   "
            f"forward_kinematics {kinematics * 1e3:6.1f} us   ratio {apply / kinematics:4.2f}"
        )


def bench_palette() -> None:
    mesh, skeleton = skinlab.models.humanoid(12_000)
    small = skinlab.bind(mesh, skeleton)
    binding = tiled(small, int(np.ceil(100_000 / small.n_vertices)))
    posed = skeleton.copy()
    skinlab.walk_cycle(skeleton).apply(posed, 0.3)
    pose = posed.forward_kinematics()
    n = binding.n_vertices
    thesis = median_ms(lambda: skinlab.skin_reference(binding, pose), repeats=7)
    lbs = median_ms(lambda: skinlab.skin(binding, pose), repeats=7)
    palette = median_ms(lambda: skinlab.skin(binding, pose, method="palette"), repeats=7)
    print(f"CPU, {n} vertices: thesis local copies (skin_reference) {thesis:7.1f} ms   lbs {lbs:6.1f} ms")
    print(f"          palette {palette:6.1f} ms: {palette / thesis:4.2f}x the thesis path, {palette / lbs:4.2f}x lbs")
    print(f"          target: palette no slower than the thesis path: {verdict(palette / thesis, 1.0)}")
    try:
        renderer = skinlab.Renderer(64, 64)
    except Exception as exc:  # no OpenGL: the CPU rows stand alone
        print(f"GPU: unavailable ({exc})")
        return
    bytes_per_vertex = {"lbs": 32 * 4, "palette": 14 * 4}
    for method in ("lbs", "palette"):
        ms = median_ms(lambda: renderer.skin_on_gpu(binding, pose, method=method), repeats=7)
        print(f"GPU transform feedback, {method:7s}: {ms:7.1f} ms, {bytes_per_vertex[method]} bytes per vertex")
    renderer.close()


def main() -> None:
    """Print the four comparisons."""
    bench_gltf()
    bench_bvh()
    bench_sampling()
    bench_palette()


if __name__ == "__main__":
    main()
