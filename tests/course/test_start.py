"""skinlab.course.start (notebook 00): the setup check and the references of its exercises."""

from __future__ import annotations

import importlib
import sys

import numpy as np
import pytest

from skinlab.course import registry, start


def test_check_setup_reports_without_raising(capsys):
    report = start.check_setup()
    assert {"skinlab", "python", "numpy", "matplotlib", "ipywidgets", "rendering"} <= set(report)
    assert report["rendering"].startswith(("ok:", "unavailable:"))
    assert "rendering:" in capsys.readouterr().out


def test_check_setup_survives_a_missing_renderer(monkeypatch):
    monkeypatch.setitem(sys.modules, "skinlab.render.probe", None)
    report = start.check_setup(verbose=False)
    assert report["rendering"].startswith("unavailable: skinlab.render.probe cannot be imported")


def test_check_setup_reports_the_renderers_own_probe(monkeypatch):
    probe = importlib.import_module("skinlab.render.probe")  # the module: skinlab.render.probe is also its function
    failed = {"ok": False, "error": "RuntimeError: no display", "help": probe.GL_INSTALL_HINT}
    monkeypatch.setattr(probe, "probe", lambda backend=None: failed)
    report = start.check_setup(verbose=False)
    assert report["rendering"] == f"unavailable: no OpenGL context (RuntimeError: no display). {probe.GL_INSTALL_HINT}"
    working = {"ok": True, "vendor": "Mesa", "renderer": "llvmpipe", "version": "4.5", "max_samples": 4}
    monkeypatch.setattr(probe, "probe", lambda backend=None: working)
    assert start.check_setup(verbose=False)["rendering"] == "ok: llvmpipe 4.5"


def test_start_references_match_numpy():
    rng = np.random.default_rng(101)
    for degrees in rng.uniform(-720, 720, 10):
        assert registry._reference("radians")(degrees) == pytest.approx(np.radians(degrees))
    for v in rng.normal(size=(10, 3)):
        assert np.allclose(registry._reference("normalize")(v), v / np.linalg.norm(v))
