"""JSON documents whose errors name the file and line (skinlab.formats.skinlab_json.source)."""

import pytest

from skinlab.formats.skinlab_json.source import JsonSource, read_json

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


def test_read_json_names_the_line_of_malformed_json(tmp_path):
    path = tmp_path / "bad.json"
    path.write_text('{\n  "a": 1,\n  "b": \n}\n')
    with pytest.raises(ValueError, match=r"bad\.json, line 4: malformed JSON"):
        read_json(path)
    path.write_text('{"a": [1, 2]}')
    assert read_json(path) == ({"a": [1, 2]}, '{"a": [1, 2]}')
