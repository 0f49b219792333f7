"""Parse times of deep and wide files: 100,000 joints or nodes in a chain or as siblings.

Issue 23's target: each of these loads in under :data:`TARGET_SECONDS` (issue 23 measured a
40,000-node glTF chain at 7-14 s and 20,000 BVH siblings at 26 s, both quadratic). Met on
2026-12-25 on the shared 2-core machine when quiet (medians of 3, CPU = wall): slowest the glTF
joint chain at 0.84 s, the BVH chain 0.76 s, the skeleton JSON siblings 0.66 s
(``docs/file_formats.md``, "Time", lists every case). Every file
is built here (:func:`build`), written once, then loaded in rounds; a row is the median wall
time over :data:`ROUNDS` loads, the best, and the median CPU time of the loading thread; the
last line is the verdict on the slowest CPU time.
``tests/formats/test_hostile_sizes.py`` builds the same files smaller and checks that the
time grows linearly (a ratio, not a bound).

Run: ``.venv/bin/python benchmarks/bench_parse.py [count]`` (count default 100000).
"""

from __future__ import annotations

import base64
import json
import struct
import sys
import tempfile
import time
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import skinlab  # noqa: E402
from _timing import rounds_ms, timed, verdict  # noqa: E402

ROUNDS = 5
TARGET_SECONDS = 1.0
DATA = Path(skinlab.__file__).parent / "models" / "data"


# ------------------------------------------------------------------------------- BVH
def bvh_chain(n: int) -> str:
    """A BVH whose ``n`` joints nest one inside the other, with one frame."""
    lines = ["HIERARCHY"]
    for k in range(n):
        kind = "ROOT" if k == 0 else "JOINT"
        lines += [f"{kind} j{k}", "{", "OFFSET 0 1 0", "CHANNELS 3 Zrotation Xrotation Yrotation"]
    lines += ["End Site", "{", "OFFSET 0 1 0", "}"] + ["}"] * n
    return "\n".join(lines + ["MOTION", "Frames: 1", "Frame Time: 0.04", " ".join(["0"] * (3 * n))]) + "\n"


def bvh_siblings(n: int) -> str:
    """A BVH whose root has ``n - 1`` leaf joints as children, with one frame."""
    lines = ["HIERARCHY", "ROOT r", "{", "OFFSET 0 0 0", "CHANNELS 3 Zrotation Xrotation Yrotation"]
    for k in range(1, n):
        lines += [f"JOINT j{k}", "{", f"OFFSET {k % 7} 1 0", "CHANNELS 0", "End Site", "{", "OFFSET 0 1 0", "}", "}"]
    return "\n".join(lines + ["}", "MOTION", "Frames: 1", "Frame Time: 0.04", "0 0 0"]) + "\n"


# ------------------------------------------------------------------------------ glTF
def _simple_skin() -> dict:
    return json.loads((DATA / "SimpleSkin.gltf").read_text())


def gltf_node_chain(n: int) -> dict:
    """SimpleSkin with ``n`` more nodes in one chain, listed deepest first (issue 23's case)."""
    doc = _simple_skin()
    first = len(doc["nodes"])
    doc["nodes"] += [{"children": [first + k - 1]} if k else {} for k in range(n)]
    return doc


def gltf_node_siblings(n: int) -> dict:
    """SimpleSkin with one more node that has ``n`` children."""
    doc = _simple_skin()
    first = len(doc["nodes"])
    doc["nodes"] += [{} for _ in range(n)] + [{"children": list(range(first, first + n))}]
    return doc


def _joints_document(parents: list) -> dict:
    """A glTF with one triangle skinned to joint 0 of a skin whose joint ``k`` is node ``k``,
    child of node ``parents[k]`` (-1: a scene root), every joint one unit above its parent."""
    n = len(parents)
    nodes = [{"translation": [0.0, 1.0, 0.0]} for _ in range(n)]
    for k, p in enumerate(parents):
        if p >= 0:
            nodes[p].setdefault("children", []).append(k)
    nodes.append({"mesh": 0, "skin": 0})
    blob = struct.pack("<9f12H12f", 0, 0, 0, 1, 0, 0, 0, 1, 0, *[0] * 12, *[1, 0, 0, 0] * 3)
    uri = "data:application/octet-stream;base64," + base64.b64encode(blob).decode()
    return {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [parents.index(-1), n]}],
        "nodes": nodes,
        "skins": [{"joints": list(range(n))}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "JOINTS_0": 1, "WEIGHTS_0": 2}}]}],
        "buffers": [{"byteLength": len(blob), "uri": uri}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36},
            {"buffer": 0, "byteOffset": 36, "byteLength": 24},
            {"buffer": 0, "byteOffset": 60, "byteLength": 48},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5123, "count": 3, "type": "VEC4"},
            {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC4"},
        ],
    }


def gltf_joint_chain(n: int) -> dict:
    """A skin of ``n`` joints in one chain, listed deepest first."""
    return _joints_document([k + 1 for k in range(n - 1)] + [-1])


def gltf_joint_siblings(n: int) -> dict:
    """A skin of a root joint with ``n - 1`` leaf joints as children, the root listed last."""
    return _joints_document([n - 1] * (n - 1) + [-1])


# ------------------------------------------------------------------------ skinlab JSON
def _bone(name: str, parent: str | None) -> dict:
    return {"name": name, "parent": parent, "length": 1.0, "rotation": [1, 0, 0, 0]}


def skeleton_siblings(n: int) -> dict:
    """A skinlab skeleton file of a root with ``n - 1`` children, listed children first."""
    bones = [_bone(f"b{k}", "root") for k in range(1, n)] + [_bone("root", None)]
    return {"format": "skinlab-skeleton", "version": 1, "bones": bones}


def skeleton_chain(n: int) -> dict:
    """A skinlab skeleton file of ``n`` bones in one chain, listed deepest first."""
    bones = [_bone(f"b{k}", f"b{k - 1}" if k else None) for k in range(n)]
    return {"format": "skinlab-skeleton", "version": 1, "bones": bones[::-1]}


BUILDERS = {
    "BVH chain": (bvh_chain, ".bvh"),
    "BVH siblings": (bvh_siblings, ".bvh"),
    "glTF node chain": (gltf_node_chain, ".gltf"),
    "glTF node siblings": (gltf_node_siblings, ".gltf"),
    "glTF joint chain": (gltf_joint_chain, ".gltf"),
    "glTF joint siblings": (gltf_joint_siblings, ".gltf"),
    "skeleton JSON chain": (skeleton_chain, ".json"),
    "skeleton JSON siblings": (skeleton_siblings, ".json"),
}
"""Case name -> (builder of ``n``, suffix)."""


def build(case: str, n: int, folder: Path) -> Path:
    """Write case ``case`` with ``n`` joints or nodes into ``folder``; its path."""
    builder, suffix = BUILDERS[case]
    made = builder(n)
    path = folder / f"{case.replace(' ', '_')}_{n}{suffix}"
    path.write_text(made if isinstance(made, str) else json.dumps(made))
    return path


def load_quietly(path: Path):
    """``skinlab.load(path)`` with its warnings (more than four influences, ...) silenced."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return skinlab.load(path)


LINEAR_BOUND = 9.0
"""The largest CPU ratio of loading n against n/4 joints taken as linear (linear: 4, quadratic: 16). Measured
here, not in a test: timing is a benchmark's business (a timed unit test failed on a loaded machine)."""


def main(n: int = 100_000) -> None:
    """Print the median wall time, its best and the median CPU time of loading every case with ``n``
    joints or nodes and with ``n / 4`` (the growth), then the verdicts on the slowest median wall time
    (the issue's "load in under 1 s", on a quiet machine) and on the steepest growth (CPU time, this
    thread's: on a shared machine the wall time also counts the other processes' turns)."""
    worst, slowest_wall, steepest = 0.0, 0.0, 0.0
    with tempfile.TemporaryDirectory() as folder:
        for case in BUILDERS:
            path, quarter = build(case, n, Path(folder)), build(case, n // 4, Path(folder))
            median, best = timed(lambda: load_quietly(path), repeats=ROUNDS, warmup=1)
            (cpu, cpu_quarter), _ = rounds_ms(
                [lambda: load_quietly(path), lambda: load_quietly(quarter)], clock=time.thread_time, repeats=ROUNDS
            )
            worst, steepest = max(worst, cpu / 1e3), max(steepest, cpu / cpu_quarter)
            slowest_wall = max(slowest_wall, median / 1e3)
            size = path.stat().st_size / 1e6
            print(
                f"{case:24s} n={n:>7d} {size:6.1f} MB  wall median {median:8.1f} ms  best {best:8.1f} ms"
                f"  CPU median {cpu:8.1f} ms  ({cpu / cpu_quarter:4.1f}x the CPU of n/4; linear: 4)"
            )
    print(
        f"slowest median wall time {slowest_wall:.2f} s (CPU {worst:.2f} s), target {TARGET_SECONDS} s on a quiet "
        f"machine: {verdict(slowest_wall, TARGET_SECONDS)}"
    )
    print(
        f"steepest growth, n against n/4: {steepest:.1f}x (linear 4, quadratic 16; target < {LINEAR_BOUND}): "
        f"{verdict(steepest, LINEAR_BOUND)}"
    )


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 100_000)
