import os
import stat

import pytest

from skinlab.core._io import JsonSource, atomic_write_bytes, atomic_write_text, warn_deprecated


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


TEXT = '{\n  "format": "f",\n  "items": [\n    {"name": "a"},\n    {"name": "b"}\n  ]\n}\n'


@pytest.mark.parametrize(("n", "line"), [(0, 4), (1, 5)])
def test_json_source_finds_the_nth_match_and_names_its_line(n, line):
    doc = JsonSource("x.json", TEXT)
    offset = doc.find(r'"name"\s*:', n)
    assert TEXT.splitlines()[line - 1].strip().startswith("{")
    assert TEXT[offset:].startswith('"name"')
    with pytest.raises(ValueError, match=rf"^x\.json, line {line}: bad$"):
        doc.fail("bad", offset)


def test_json_source_group_start_start_offset_and_misses():
    doc = JsonSource("x.json", TEXT)
    assert doc.find(r'[{,]\s*("name")', 0) == TEXT.index('"name"')
    assert doc.find(r'"name"', 0, TEXT.index('"b"') - 10) == TEXT.rindex('"name"')
    assert doc.find(r'"name"', 2) is None
    assert doc.find(r'"name"', 0, None) is None
    assert JsonSource("x.json").find(r'"name"') is None


@pytest.mark.parametrize("at", [None, 5])
def test_json_source_without_text_or_offset_names_the_source_only(at):
    with pytest.raises(ValueError, match=r"^data: bad$"):
        JsonSource("data").fail("bad", at)
    if at is None:
        with pytest.raises(ValueError, match=r"^x\.json: bad$"):
            JsonSource("x.json", TEXT).fail("bad", at)


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ([], "expected a JSON object at the top level"),
        (
            {"format": "other", "version": 1},
            r"not a skinlab thing file \(format is 'other', expected 'skinlab-thing'\)",
        ),
        ({"version": 1}, r"not a skinlab thing file \(format is None"),
        ({"format": "skinlab-thing", "version": 2}, "unknown thing format version 2; this skinlab reads version 1"),
        ({"format": "skinlab-thing", "version": True}, "unknown thing format version True"),
    ],
)
def test_check_header_refuses_other_formats_and_versions(data, message):
    with pytest.raises(ValueError, match=rf"^f\.json: {message}"):
        JsonSource("f.json").check_header(data, "skinlab-thing", 1, "thing")


def test_check_header_returns_a_good_document():
    data = {"format": "skinlab-thing", "version": 1, "x": 2}
    assert JsonSource("f.json").check_header(data, "skinlab-thing", 1, "thing") is data


def test_warn_deprecated_points_at_the_caller_of_the_old_function():
    def old():
        warn_deprecated("old()", "new()")

    with pytest.warns(
        DeprecationWarning, match=r"old\(\) is deprecated and goes in the next release; use new\(\)"
    ) as caught:
        old()
    assert caught[0].filename == __file__
