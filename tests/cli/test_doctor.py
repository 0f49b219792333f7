import json

import pytest

import skinlab
from skinlab.cli import doctor
from skinlab.render.renderer import Renderer


def test_report_names_versions_gl_and_extensions():
    text = doctor.report()
    assert f"skinlab     {skinlab.__version__}" in text
    assert "OpenGL      ok: " in text
    assert "@jupyter-widgets/jupyterlab-manager: enabled" in text
    assert "jupyter-threejs: enabled" in text


def test_missing_gl_gives_the_install_hint(monkeypatch):
    import moderngl

    def no_gl(**kwargs):
        raise Exception("cannot open display")

    monkeypatch.setattr(moderngl, "create_standalone_context", no_gl)
    info = doctor.gl_info()
    assert info["ok"] is False
    assert "libegl-mesa0" in info["help"] and "cannot open display" in info["error"]


def test_doctor_fails_where_the_renderer_fails(monkeypatch):
    """A driver that makes contexts, but none of OpenGL 3.3: doctor must not say OK."""
    import moderngl

    real = moderngl.create_standalone_context

    def only_gl_31(**kwargs):
        if kwargs.get("require", 0) > 310:
            raise moderngl.Error("this driver supports OpenGL 3.1 only")
        return real(**kwargs)

    monkeypatch.setattr(moderngl, "create_standalone_context", only_gl_31)
    info = doctor.gl_info()
    assert info["ok"] is False and "OpenGL 3.1 only" in info["error"]
    assert "OpenGL      FAILED" in doctor.report()
    with pytest.raises(RuntimeError, match="OpenGL 3.1 only"):
        Renderer(16, 16)


def test_disabled_extension_is_reported(tmp_path, monkeypatch):
    (tmp_path / "labconfig").mkdir()
    (tmp_path / "labconfig" / "page_config.json").write_text(
        json.dumps({"disabledExtensions": {"jupyter-threejs": True}})
    )
    monkeypatch.setenv("JUPYTER_CONFIG_DIR", str(tmp_path))
    assert doctor.widget_extensions()["jupyter-threejs"] == "disabled"
