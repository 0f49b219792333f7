"""Fixtures of the ui tests."""

from __future__ import annotations

import pytest

from skinlab.ui import PosePanel


@pytest.fixture
def panel(tube, tube_binding, renderer, tmp_path):
    """A PosePanel of the tube (tests/conftest.py) with sliders for bone1 and bone2, closed after the test."""
    mesh, skeleton = tube
    p = PosePanel(
        tube_binding, skeleton, bones=["bone1", "bone2"], renderer=renderer, export_dir=tmp_path, idle_delay=0.05
    )
    yield p
    p.close()
