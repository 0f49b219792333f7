"""Fixtures of the course tests: small bound models."""

from __future__ import annotations

import pytest

import skinlab
from skinlab import models


@pytest.fixture(scope="module")
def tube():
    """A three-bone tube, ``(mesh, skeleton)``."""
    mesh, skeleton = models.tube(n_bones=3, rings_per_bone=10, segments=16)
    return mesh, skeleton


@pytest.fixture(scope="module")
def tube_binding(tube):
    """The tube bound with the default settings."""
    mesh, skeleton = tube
    return skinlab.bind(mesh, skeleton)


@pytest.fixture(scope="module")
def humanoid():
    """The 12,000-vertex humanoid, ``(mesh, skeleton)``."""
    return models.humanoid(12000)
