"""Seeded hostile mutations of every format: each input loads, or raises ValueError/TypeError naming the file.

One mutator per format applies a few of issue 23's classes of attack to a good file:

* **structure**: an entry deleted, duplicated, replaced by another type, lists and objects swapped;
* **sizes**: counts, lengths and offsets set to 0, -1, 2**31, 10**12 or 2**64 - 1;
* **URIs** (glTF): outside the folder, absolute, percent-encoded ``..``, schemes, NUL bytes,
  devices, malformed data URIs;
* **depth**: a value nested 200 to 100,000 levels deep, a BVH with a chain of 3,000 joints;
* **numbers**: 1e308, -1e-320, NaN and Infinity literals, 400-digit integers, superscript digits.

Every input must end in a loaded model or a ``ValueError``/``TypeError`` whose message names
the file; anything else (``KeyError``, ``IndexError``, ``RecursionError``, ``OverflowError``,
``UnicodeDecodeError``, ``MemoryError``...) fails with the seed that reproduces it. CI tries
:data:`EXAMPLES` inputs per format; ``SKINLAB_FUZZ_EXAMPLES=2000 pytest tests/formats/test_fuzz_hostile.py``
tries more (the seeds are ``range(count)``, so a longer run includes the shorter).
"""

from __future__ import annotations

import copy
import json
import os
import random
import struct
import warnings
from pathlib import Path

import numpy as np
import pytest

import skinlab

DATA = Path(skinlab.__file__).parent / "models" / "data"
EXAMPLES = int(os.environ.get("SKINLAB_FUZZ_EXAMPLES", "40"))
"""Inputs tried per format (``SKINLAB_FUZZ_EXAMPLES`` in the environment; default 40)."""

SIZES = [0, -1, 1, 3, 2**31, 10**12, 2**64 - 1]
NUMBERS = ["1e308", "-1e308", "-1e-320", "NaN", "Infinity", "-Infinity", "1" * 400, "-0", "1e999", "2e-308"]
URIS = [
    "../secret.bin",
    "%2e%2e/secret.bin",
    "%2E%2E%2Fsecret.bin",
    "/etc/passwd",
    "/dev/zero",
    "file:///etc/passwd",
    "C:\\secret.bin",
    "a%00b.bin",
    "%ff.bin",
    "missing.bin",
    "",
    "data:application/octet-stream;base64,@@@",
    "data:application/octet-stream,AAAA",
    "data:;base64,AAAA",
    "sub/../../secret.bin",
    "inside.bin",
]
_DEEP = "__DEEP__"
_NUMBER = "__NUMBER__"


SECRET = b"hunter2!" * 1536
"""The bytes of a file outside each model's folder: never part of a loaded mesh."""
SECRET_ROW = np.frombuffer(SECRET[:12], "<f4").astype(np.float64)


def _check(path: Path, load) -> None:
    """``load(path)`` gives a model, or a ValueError/TypeError naming ``path``'s file; anything else propagates."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            rig = load(path)
        except (ValueError, TypeError) as exc:
            if path.name not in str(exc):
                pytest.fail(f"{type(exc).__name__} does not name the file: {exc}")
            return
    if rig.mesh is not None and (rig.mesh.positions == SECRET_ROW).all(axis=1).any():
        pytest.fail("the mesh holds the bytes of a file outside the model's folder")


def _run(tmp_path: Path, make, load=skinlab.load) -> None:
    """Try ``EXAMPLES`` seeds: ``make(rng, folder)`` writes an input and returns its path."""
    for seed in range(EXAMPLES):
        folder = tmp_path / f"s{seed}" / "model"
        folder.mkdir(parents=True)
        (folder.parent / "secret.bin").write_bytes(SECRET)
        (folder / "inside.bin").write_bytes(bytes(len(SECRET)))
        path = make(random.Random(seed), folder)
        try:
            _check(path, load)
        except (Exception, pytest.fail.Exception) as exc:
            pytest.fail(f"seed {seed}: {type(exc).__name__}: {str(exc)[:300]}")


# ------------------------------------------------------------------------------ JSON trees
def _places(value, prefix=()):
    """Every (container, key) in a JSON tree, as paths."""
    if isinstance(value, dict):
        for key, item in value.items():
            yield prefix + (key,)
            yield from _places(item, prefix + (key,))
    elif isinstance(value, list):
        for k, item in enumerate(value):
            yield prefix + (k,)
            yield from _places(item, prefix + (k,))


def _mutate_tree(rng: random.Random, doc, extra_values=()) -> None:
    """Apply 1-4 structure, size, depth or number mutations to the JSON tree ``doc`` in place."""
    places = list(_places(doc))
    for _ in range(rng.randint(1, 4)):
        path = rng.choice(places)
        target = doc
        try:
            for key in path[:-1]:
                target = target[key]
            key = path[-1]
            kind = rng.choice(["delete", "duplicate", "type", "size", "deep", "number", "swap", "extra"])
            if kind == "delete" and isinstance(target, dict):
                del target[key]
            elif kind == "duplicate" and isinstance(target, list):
                target.insert(key, copy.deepcopy(target[key]))
            elif kind == "type":
                target[key] = rng.choice([None, "x", True, [], {}, [[0]], {"a": 1}, 0.5])
            elif kind == "size":
                target[key] = rng.choice(SIZES)
            elif kind == "deep":
                target[key] = _DEEP
            elif kind == "number":
                target[key] = _NUMBER
            elif kind == "swap":
                target[key] = list(target[key].values()) if isinstance(target[key], dict) else {"k": target[key]}
            elif extra_values:
                target[key] = rng.choice(extra_values)
        except (KeyError, IndexError, TypeError):
            continue


def _dump(rng: random.Random, doc) -> str:
    """``doc`` as JSON text, each placeholder replaced by deep nesting or a hostile number literal."""
    text = json.dumps(doc)
    while f'"{_DEEP}"' in text:
        depth = rng.choice([200, 1_100, 100_000])
        text = text.replace(f'"{_DEEP}"', "[" * depth + "]" * depth, 1)
    while f'"{_NUMBER}"' in text:
        text = text.replace(f'"{_NUMBER}"', rng.choice(NUMBERS), 1)
    return text


# ----------------------------------------------------------------------------------- glTF
GLTF_SOURCES = {name: json.loads((DATA / name).read_text()) for name in ("SimpleSkin.gltf", "RiggedSimple.gltf")}


def _gltf(rng: random.Random, folder: Path) -> Path:
    doc = copy.deepcopy(GLTF_SOURCES[rng.choice(sorted(GLTF_SOURCES))])
    attack = rng.random() < 0.5
    if attack:  # a URI attack on an external buffer read by the positions (alone, half the time)
        attributes = doc["meshes"][0]["primitives"][0]["attributes"]
        b, count = len(doc["buffers"]), doc["accessors"][attributes["POSITION"]]["count"]
        doc["buffers"].append({"byteLength": rng.choice([12 * count, len(SECRET), 10**12]), "uri": rng.choice(URIS)})
        doc["bufferViews"].append({"buffer": b, "byteLength": 12 * count})
        doc["accessors"].append(
            {"bufferView": len(doc["bufferViews"]) - 1, "componentType": 5126, "count": count, "type": "VEC3"}
        )
        doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = len(doc["accessors"]) - 1
    if not attack or rng.random() < 0.5:
        _mutate_tree(rng, doc, extra_values=URIS)
    path = folder / "fuzz.gltf"
    path.write_text(_dump(rng, doc))
    return path


def _glb(rng: random.Random, folder: Path) -> Path:
    """Fox.glb with its chunk lengths, header fields or bytes mutated."""
    raw = bytearray((DATA / "Fox.glb").read_bytes())
    json_length = struct.unpack_from("<I", raw, 12)[0]
    for _ in range(rng.randint(1, 3)):
        kind = rng.choice(["length", "chunk", "bin", "byte", "truncate"])
        value = rng.choice(SIZES) % 2**32
        if kind == "length":
            struct.pack_into("<I", raw, 8, value)
        elif kind == "chunk":
            struct.pack_into("<I", raw, 12, value)
        elif kind == "bin" and len(raw) > 20 + json_length + 8:
            struct.pack_into("<I", raw, 20 + json_length, value)
        elif kind == "byte":
            raw[rng.randrange(len(raw))] = rng.randrange(256)
        else:
            del raw[rng.randrange(len(raw)) :]
    path = folder / "fuzz.glb"
    path.write_bytes(bytes(raw))
    return path


def test_hostile_gltf_files_load_or_name_the_file(tmp_path):
    _run(tmp_path, _gltf)


def test_hostile_glb_containers_load_or_name_the_file(tmp_path):
    _run(tmp_path, _glb)


# ------------------------------------------------------------------------------ skinlab JSON
def _skinlab_source(name: str) -> dict:
    """A skeleton (version 2), a clip's first keys (version 2) and a glTF clip's tracks (version 3) as parsed JSON."""
    convert = skinlab.formats.skinlab_json
    if name == "skeleton":
        return convert.skeleton_to_dict(skinlab.sample("cmu_walk").skeleton)
    if name == "keys":
        keys = convert.animation_to_dict(skinlab.sample("cmu_walk").animation)
        return {**keys, "keys": keys["keys"][:3]}
    return convert.animation_to_dict(skinlab.load(DATA / "RiggedSimple.gltf").animation)


JSON_SOURCES = {name: _skinlab_source(name) for name in ("skeleton", "keys", "tracks")}


@pytest.mark.parametrize("kind", sorted(JSON_SOURCES))
def test_hostile_skinlab_json_files_load_or_name_the_file(tmp_path, kind):
    def make(rng, folder):
        doc = copy.deepcopy(JSON_SOURCES[kind])
        _mutate_tree(rng, doc, extra_values=["hips", "", " a", ["hips"]])
        path = folder / f"fuzz_{kind}.json"
        path.write_text(_dump(rng, doc))
        return path

    _run(tmp_path, make)


# ------------------------------------------------------------------------------------ BVH
BVH_TEXT = (DATA / "example.bvh").read_text().replace("\r\n", "\n")
BVH_WORDS = ["{", "}", "JOINT", "End", "Site", "OFFSET", "CHANNELS", "ROOT", "MOTION", "Frames:", "Time:", "\u00b3"]


def _bvh(rng: random.Random, folder: Path) -> Path:
    lines = BVH_TEXT.split("\n")
    for _ in range(rng.randint(1, 4)):
        k = rng.randrange(len(lines))
        kind = rng.choice(["word", "number", "size", "delete", "duplicate", "deep", "bytes"])
        words = lines[k].split()
        if kind in ("word", "number", "size") and words:
            choices = {"word": BVH_WORDS, "number": NUMBERS, "size": [str(s) for s in SIZES]}[kind]
            words[rng.randrange(len(words))] = rng.choice(choices)
            lines[k] = " ".join(words)
        elif kind == "delete":
            del lines[k]
        elif kind == "duplicate":
            lines.insert(k, lines[k])
        elif kind == "deep":
            depth = rng.choice([50, 3_000])
            chain = [f"JOINT deep{d} {{ OFFSET 0 1 0 CHANNELS 0" for d in range(depth)] + ["}"] * depth
            lines.insert(k, " ".join(chain))
        else:
            lines[k] += "\xe9\x00"
    path = folder / "fuzz.bvh"
    path.write_bytes("\n".join(lines).encode("utf-8", "surrogateescape"))
    return path


def test_hostile_bvh_files_load_or_name_the_file(tmp_path):
    _run(tmp_path, _bvh)


# ------------------------------------------------------------------------------------ OBJ
OBJ_TEXT = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0 1\nvt 0 0\nf 1//1 2//1 3//1\nf 2/1/1 4/1/1 3/1/1\n"


def _obj(rng: random.Random, folder: Path) -> bytes:
    lines = OBJ_TEXT.split("\n")
    for _ in range(rng.randint(1, 4)):
        k = rng.randrange(len(lines))
        words = lines[k].split()
        kind = rng.choice(["number", "index", "corners", "delete", "bytes", "record"])
        if kind == "number" and len(words) > 1:
            words[rng.randrange(1, len(words))] = rng.choice(NUMBERS)
        elif kind == "index" and words[:1] == ["f"]:
            words[rng.randrange(1, len(words))] = rng.choice(["0", "-9", "99", "1/2/3/4", "//", "1" * 400, "\u00b2"])
        elif kind == "corners":
            lines.append("f " + " ".join(["1", "2", "3"] * rng.choice([1, 5_000])))
        elif kind == "delete":
            del lines[k]
            continue
        elif kind == "record":
            words = [rng.choice(["v", "vn", "f", "o", "vp", "x"])] + words[1:]
        else:
            lines[k] += "\xe9"
            continue
        lines[k] = " ".join(words)
    path = folder / "fuzz.obj"
    text = "\n".join(lines)
    path.write_bytes(text.encode("latin-1", "replace") if rng.random() < 0.2 else text.encode("utf-8"))
    return path


def test_hostile_obj_files_load_or_name_the_file(tmp_path):
    _run(tmp_path, _obj)
