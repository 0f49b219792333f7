"""Fixtures of the render tests: in tests/render the tube comes bound."""

from __future__ import annotations

import pytest

import skinlab
from skinlab import models


@pytest.fixture(scope="module")
def tube():
    """The three-bone tube bound with the default settings, ``(binding, skeleton)``."""
    mesh, skeleton = models.tube(n_bones=3)
    return skinlab.bind(mesh, skeleton), skeleton
