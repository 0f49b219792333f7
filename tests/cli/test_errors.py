"""The CLI's one error handler: one line on stderr, exit status 2 for usage and 1 for a failure, no traceback."""

from __future__ import annotations

import pytest

import skinlab.cli
from skinlab.cli import EXIT_STATUS, build_parser, doctor, main
from skinlab.models.samples import sample_path


def _usage_error(capsys, arguments) -> str:
    """The one line a usage error prints; fails unless ``main`` exits with status 2."""
    with pytest.raises(SystemExit) as exit_info:
        main(arguments)
    err = capsys.readouterr().err
    if exit_info.value.code != 2:
        pytest.fail(f"exit status {exit_info.value.code}, expected 2: {err}")
    assert err.count("\n") == 1 and "Traceback" not in err
    return err


@pytest.mark.parametrize(
    "arguments, message",
    [
        (["--samples", "1000"], "--samples: must be 0..64, got 1000"),
        (["--time", "nan", "--model", "tube", "--animation", "twist"], "--time: expected a finite number, got 'nan'"),
        (["--time", "inf", "--model", "tube", "--animation", "twist"], "expected a finite number, got 'inf'"),
        (["--azimuth", "nan"], "--azimuth: expected a finite number"),
        (["--elevation=-inf"], "--elevation: expected a finite number"),
        (["--model", "dragon"], "--model: expected one of humanoid, tube, helix, a sample (fox, "),
        (["--model", "{broken}"], "--model: cannot read"),
        (["--model", "fox", "--skeleton", "{cmu}"], "--skeleton applies to a mesh file without bones"),
        (["--model", "{obj}"], "is a mesh without bones; give its skeleton with --skeleton"),
        (["--model", "cmu_walk", "--weights", "heat"], "is a skeleton without a mesh"),
    ],
)
def test_render_usage_errors_are_one_line(tmp_path, capsys, arguments, message):
    (tmp_path / "broken.glb").write_bytes(b"glTF\x02\x00\x00\x00garbage")
    (tmp_path / "tri.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    names = {"broken": tmp_path / "broken.glb", "cmu": sample_path("cmu_01_02"), "obj": tmp_path / "tri.obj"}
    arguments = [a.format(**names) for a in arguments]
    err = _usage_error(capsys, ["render", *arguments, "--out", str(tmp_path / "x.png")])
    assert err.startswith("skinlab render: error: ") and message in err
    assert not (tmp_path / "x.png").exists()


def test_more_samples_than_the_driver_has_is_a_usage_error(tmp_path, capsys):
    from skinlab.render.probe import probe

    most = probe().get("max_samples", 0)
    if not 0 < most < 64:
        pytest.skip(f"this driver reports {most} MSAA samples")
    err = _usage_error(capsys, ["render", "--model", "tube", "--samples", "64", "--out", str(tmp_path / "x.png")])
    assert f"--samples: samples: this OpenGL supports at most {most} MSAA samples, got 64" in err


@pytest.mark.parametrize("command", ["render", "convert"])
@pytest.mark.parametrize("where", ["a folder", "in a missing folder"])
def test_an_output_that_cannot_be_written_is_refused_before_any_work(tmp_path, capsys, monkeypatch, command, where):
    def no_work(*args, **kwargs):
        raise AssertionError("the command read its input before checking its output")

    monkeypatch.setattr(skinlab.formats, "load", no_work)
    monkeypatch.setattr(skinlab.models.shapes, "humanoid", no_work)
    out = tmp_path / ("out.glb" if command == "convert" else "out.png")
    if where == "a folder":
        out.mkdir()
    else:
        out = tmp_path / "missing" / out.name
    if command == "render":
        arguments = ["render", "--out", str(out)]
    else:
        arguments = ["convert", str(sample_path("cmu_01_02")), str(out), "--model", "humanoid"]
    err = _usage_error(capsys, arguments)
    assert ("is a folder; give a file name" if where == "a folder" else "does not exist") in err


def test_an_unexpected_error_is_one_line_with_status_1_and_debug_shows_the_traceback(monkeypatch, capsys):
    def broken(args):
        raise RuntimeError("the GPU\nmelted")

    monkeypatch.setattr(skinlab.cli.doctor, "run", broken)
    assert main(["doctor"]) == 1
    err = capsys.readouterr().err
    assert err == "skinlab doctor: error: RuntimeError: the GPU melted (--debug shows where)\n"
    with pytest.raises(RuntimeError, match="melted"):
        main(["--debug", "doctor"])
    with pytest.raises(RuntimeError, match="melted"):
        main(["doctor", "--debug"])


def test_the_exit_statuses_are_in_the_help(capsys):
    text = build_parser().format_help()
    for code, meaning in EXIT_STATUS.items():
        assert f"{code} {meaning}" in " ".join(text.split())
    assert "--debug" in text


def test_an_unreadable_file_is_one_line_naming_it(tmp_path, capsys):
    bad = tmp_path / "bad.bvh"
    bad.write_text("HIERARCHY\nROOT Hips\n{\n")
    err = _usage_error(capsys, ["render", "--model", str(bad), "--out", str(tmp_path / "x.png")])
    assert err.startswith(f"skinlab render: error: --model: cannot read {str(bad)!r}")
    unreadable = tmp_path / "folder.glb"
    unreadable.mkdir()
    assert "--model: no such file" in _usage_error(capsys, ["render", "--model", str(unreadable), "--out", "x.png"])


# ----------------------------------------------------------------------------- doctor
def test_doctor_exits_1_when_opengl_fails(monkeypatch, capsys):
    monkeypatch.setattr(doctor, "gl_info", lambda: {"ok": False, "error": "no EGL display", "help": "apt-get ..."})
    assert main(["doctor"]) == 1
    out = capsys.readouterr().out
    assert "OpenGL      FAILED: no EGL display" in out
    assert out.rstrip().endswith("FAILED: OpenGL: no EGL display")


def test_doctor_reports_the_optional_parts_present_and_absent(monkeypatch, capsys):
    import importlib.util

    from skinlab.render import media

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "DracoPy" else real(name, *a))
    monkeypatch.setattr(media, "mp4_encoder", lambda: None)
    assert main(["doctor"]) == 0  # optional parts missing are not a failure
    lines = {line.split(":")[0]: line for line in capsys.readouterr().out.splitlines() if line.startswith("optional")}
    assert lines["optional    DracoPy"].startswith("optional    DracoPy: absent, not installed: for Draco")
    assert "skinlab[draco]" in lines["optional    DracoPy"]
    assert lines["optional    embreex"].startswith("optional    embreex: present")
    assert 'bind(method="geodesic"), bind(method="heat")' in lines["optional    embreex"]
    assert lines["optional    robust-laplacian"].endswith('for bind(method="heat")')
    assert lines["optional    MP4 encoder"].startswith("optional    MP4 encoder: absent, MP4 export unavailable")
