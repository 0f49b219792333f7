"""glTF file references stay inside the model's folder and read regular files only, at most byteLength bytes.

Each case is one of issue 23's attacks (reliability review D1): a buffer URI that names a file
outside the folder (relative, absolute, percent-encoded, through a link, by scheme), a device,
a FIFO, a folder, a NUL byte. Before the sandbox the outside file's bytes became mesh
positions and ``skinlab convert`` copied them into its output; ``/dev/zero`` read until
MemoryError and a FIFO blocked forever.
"""

from __future__ import annotations

import json
import os
import struct
import sys
from pathlib import Path

import numpy as np
import pytest

import skinlab
from skinlab.cli import main
from skinlab.formats.gltf import load_gltf

DATA = Path(skinlab.__file__).parent / "models" / "data"
SECRET = b"hunter2-" * 15  # 120 bytes: ten float VEC3 positions


def _evil(folder: Path, uri: str, length: int = len(SECRET)) -> Path:
    """SimpleSkin in ``folder`` with its positions read from a buffer at ``uri`` (issue 23's reproducer)."""
    doc = json.loads((DATA / "SimpleSkin.gltf").read_text())
    b, v = len(doc["buffers"]), len(doc["bufferViews"])
    doc["buffers"].append({"byteLength": length, "uri": uri})
    doc["bufferViews"].append({"buffer": b, "byteLength": length})
    doc["accessors"].append({"bufferView": v, "componentType": 5126, "count": 10, "type": "VEC3"})
    doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = len(doc["accessors"]) - 1
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "evil.gltf"
    path.write_text(json.dumps(doc))
    return path


@pytest.fixture
def layout(tmp_path):
    """``tmp_path/secret.txt`` outside the model's folder ``tmp_path/m``."""
    (tmp_path / "secret.txt").write_bytes(SECRET)
    return tmp_path / "m"


@pytest.mark.parametrize(
    "uri, reason",
    [
        ("../secret.txt", "climbs out"),
        ("%2e%2e%2fsecret.txt", "climbs out"),
        ("%2E%2E/secret.txt", "climbs out"),
        ("sub/..%5c..%5csecret.txt", "climbs out"),
        ("{tmp}/secret.txt", "not a relative path"),
        ("%2F{tmp_rel}/secret.txt", "not a relative path"),
        ("file://{tmp}/secret.txt", "has a scheme"),
        ("C:secret.txt", "has a scheme or a drive"),
        ("\\\\server\\share\\secret.txt", "not a relative path"),
        ("a%00b", "NUL byte"),
        ("%ff%fe", "not UTF-8"),
        ("", "not a relative path"),
    ],
)
def test_buffer_uris_outside_the_folder_are_refused(layout, uri, reason):
    tmp = str(layout.parent)
    path = _evil(layout, uri.replace("{tmp}", tmp).replace("{tmp_rel}", tmp.lstrip("/")))
    with pytest.raises(ValueError, match=r"evil\.gltf: buffers\[\d+\]\.uri: .*" + reason):
        load_gltf(path)


def test_a_link_out_of_the_folder_is_refused_and_one_inside_is_read(layout):
    path = _evil(layout, "link.bin")
    (layout / "link.bin").symlink_to(layout.parent / "secret.txt")
    with pytest.raises(ValueError, match=r"buffers\[\d+\]\.uri: 'link.bin' resolves outside the model's folder"):
        load_gltf(path)
    (layout / "inside.bin").write_bytes(np.arange(30, dtype="<f4").tobytes())
    (layout / "link.bin").unlink()
    (layout / "link.bin").symlink_to(layout / "inside.bin")
    np.testing.assert_array_equal(load_gltf(path).mesh.positions, np.arange(30).reshape(10, 3))


def test_a_file_in_a_subfolder_with_an_encoded_name_is_read(tmp_path):
    path = _evil(tmp_path, "buffers/two%20words.bin")
    (tmp_path / "buffers").mkdir()
    (tmp_path / "buffers" / "two words.bin").write_bytes(np.arange(30, dtype="<f4").tobytes())
    np.testing.assert_array_equal(load_gltf(path).mesh.positions, np.arange(30).reshape(10, 3))


@pytest.mark.skipif(not Path("/dev/zero").exists(), reason="needs /dev/zero")
def test_a_device_is_never_read(tmp_path):
    (tmp_path / "zero.bin").symlink_to("/dev/zero")  # a link inside the folder, to a device
    with pytest.raises(ValueError, match=r"buffers\[\d+\]\.uri: .*resolves outside"):
        load_gltf(_evil(tmp_path, "zero.bin", 10**12))
    with pytest.raises(ValueError, match=r"buffers\[\d+\]\.uri: .*not a relative path"):
        load_gltf(_evil(tmp_path, "/dev/zero", 10**12))


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
def test_a_fifo_or_a_folder_is_refused_without_blocking(tmp_path):
    os.mkfifo(tmp_path / "pipe.bin")  # opened for reading, a FIFO without a writer blocks forever
    with pytest.raises(ValueError, match=r"buffers\[\d+\]\.uri: 'pipe.bin': not a regular file"):
        load_gltf(_evil(tmp_path, "pipe.bin"))
    (tmp_path / "folder.bin").mkdir()
    with pytest.raises(ValueError, match=r"buffers\[\d+\]\.uri: 'folder.bin': not a regular file"):
        load_gltf(_evil(tmp_path, "folder.bin"))


def test_at_most_byte_length_bytes_are_read(tmp_path, monkeypatch):
    values = np.arange(30, dtype="<f4").tobytes()
    (tmp_path / "long.bin").write_bytes(values + b"\x00" * 5_000_000)
    path = _evil(tmp_path, "long.bin")
    given = []
    real_read = os.read

    def counted(fd, n):
        data = real_read(fd, n)
        given.append(len(data))
        return data

    monkeypatch.setattr(os, "read", counted)
    rig = load_gltf(path)
    monkeypatch.undo()
    np.testing.assert_array_equal(rig.mesh.positions, np.arange(30).reshape(10, 3))
    main_file, buffer = path.stat().st_size, len(values)
    assert sum(given) <= main_file + buffer  # SimpleSkin's own buffer is a data URI: the model file, then 120 bytes


def test_a_truncated_external_buffer_names_its_length(tmp_path):
    (tmp_path / "short.bin").write_bytes(SECRET[:50])
    with pytest.raises(ValueError, match=r"buffers\[\d+\]\.byteLength: says 120 bytes, the data has 50"):
        load_gltf(_evil(tmp_path, "short.bin"))


def test_convert_cannot_copy_an_outside_file(layout, tmp_path, capsys):
    out = tmp_path / "out.glb"
    with pytest.raises(SystemExit):
        main(["convert", str(_evil(layout, "../secret.txt")), str(out)])
    assert "climbs out" in capsys.readouterr().err
    assert not out.exists()


def test_images_are_not_opened(tmp_path):
    doc = json.loads((DATA / "SimpleSkin.gltf").read_text())
    doc["images"] = [{"uri": "/etc/passwd"}, {"uri": "../../x.png"}, {"uri": "data:image/png;base64,AAAA"}]
    path = tmp_path / "with_images.gltf"
    path.write_text(json.dumps(doc))
    assert load_gltf(path).mesh.n_vertices == load_gltf(DATA / "SimpleSkin.gltf").mesh.n_vertices


def test_a_glb_too_short_for_its_header_says_so(tmp_path):
    path = tmp_path / "short.glb"
    path.write_bytes(b"glTF" + struct.pack("<I", 2) + b"\x00\x00\x00")
    with pytest.raises(ValueError, match=r"short\.glb: GLB header: the file has 11 bytes, a header 12"):
        load_gltf(path)


@pytest.mark.skipif(sys.platform == "win32", reason="FIFOs and devices are POSIX")
def test_the_model_file_itself_must_be_a_regular_file(tmp_path):
    os.mkfifo(tmp_path / "pipe.gltf")
    for suffix in (".gltf", ".bvh", ".obj", ".json"):
        fifo = tmp_path / f"pipe{suffix}"
        if not fifo.exists():
            os.mkfifo(fifo)
        with pytest.raises(ValueError, match=rf"pipe\{suffix}: not a regular file"):
            skinlab.load(fifo)
