import json

import skinlab
from skinlab.cli import doctor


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


def test_disabled_extension_is_reported(tmp_path, monkeypatch):
    (tmp_path / "labconfig").mkdir()
    (tmp_path / "labconfig" / "page_config.json").write_text(
        json.dumps({"disabledExtensions": {"jupyter-threejs": True}})
    )
    monkeypatch.setenv("JUPYTER_CONFIG_DIR", str(tmp_path))
    assert doctor.widget_extensions()["jupyter-threejs"] == "disabled"
