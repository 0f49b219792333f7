import json
import os
import random
import stat

import pytest

from skinlab.core._io import atomic_write_bytes, atomic_write_text, nests_deeper, too_deep, warn_deprecated


def test_new_files_get_the_umask_default(tmp_path):
    path = atomic_write_text(tmp_path / "a.txt", "hello")
    plain = tmp_path / "plain.txt"
    plain.write_text("hello")
    assert stat.S_IMODE(path.stat().st_mode) == stat.S_IMODE(plain.stat().st_mode)
    assert path.read_text() == "hello"


def test_replacing_keeps_the_old_permissions(tmp_path):
    path = tmp_path / "b.bin"
    path.write_bytes(b"old")
    os.chmod(path, 0o640)
    atomic_write_bytes(path, b"new")
    assert stat.S_IMODE(path.stat().st_mode) == 0o640
    assert path.read_bytes() == b"new"


def test_missing_folder_is_named(tmp_path):
    with pytest.raises(FileNotFoundError, match="does not exist"):
        atomic_write_text(tmp_path / "nope" / "c.txt", "x")


def test_warn_deprecated_points_at_the_caller_of_the_old_function():
    def old():
        warn_deprecated("old()", "new()")

    with pytest.warns(
        DeprecationWarning, match=r"old\(\) is deprecated and goes in the next release; use new\(\)"
    ) as caught:
        old()
    assert caught[0].filename == __file__


def test_a_failing_write_names_the_target_not_the_temporary_file(tmp_path, monkeypatch):
    def full(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", full)
    with pytest.raises(OSError, match="No space left on device") as info:
        atomic_write_text(tmp_path / "model.obj", "v 0 0 0\n")
    assert info.value.filename == str(tmp_path / "model.obj")
    assert list(tmp_path.iterdir()) == []


def test_writing_through_a_link_replaces_its_target_and_keeps_the_link(tmp_path):
    target = tmp_path / "real.json"
    target.write_text("old")
    link = tmp_path / "link.json"
    link.symlink_to(target)
    atomic_write_text(link, "new")
    assert link.is_symlink() and target.read_text() == "new"


def _depth(value) -> int:
    """The nesting depth by its definition, recursively (the values here are shallow)."""
    if isinstance(value, dict):
        value = list(value.values())
    if not isinstance(value, list):
        return 0
    return 1 + max(map(_depth, value), default=0)


def _random_json(rng: random.Random, depth: int):
    """A random value up to ``depth`` deep, with strings full of brackets."""
    pick = rng.random()
    if depth == 0 or pick < 0.25:
        return rng.choice([1, 2.5, None, True, "".join(rng.choice('[]{}a\\"') for _ in range(rng.randrange(12)))])
    items = [_random_json(rng, depth - 1) for _ in range(rng.randrange(1, 4))]
    return items if pick < 0.6 else {f"k{i}]{{": v for i, v in enumerate(items)}


@pytest.mark.parametrize("seed", range(4))
def test_the_depth_checks_agree_with_the_definition(seed):
    """too_deep on the text and nests_deeper on the parsed value, against the recursive depth,
    on values whose strings hold brackets and escapes (closing ones too, which once hid a depth)."""
    rng = random.Random(seed)
    for _ in range(150):
        value = _random_json(rng, rng.randrange(1, 9))
        text = json.dumps(value, indent=rng.choice([None, 1]))
        limit = rng.randrange(1, 8)
        assert nests_deeper(value, limit) == (_depth(value) > limit)
        assert (too_deep(text, limit) is not None) == (_depth(value) > limit)
