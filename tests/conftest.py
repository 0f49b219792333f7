"""Shared pytest fixtures, hypothesis without per-example deadlines, and the notebook runs.

Tests that execute notebooks, build the book, run a browser, build packages, draw every figure
or build the largest models carry the ``integration`` marker (``make check`` leaves them out;
``make test`` runs everything, the integration tests last).
When a selected test asks for the ``executed`` fixture, every course notebook starts executing,
two at a time in processes of their own, as soon as collection ends, so that the runs overlap
the unit tests; each notebook runs once per session (tests/notebook_client.py). The packaging
tests' builds and virtual environment start then too, in one more thread (tests/background.py).
"""

from __future__ import annotations

import pytest
from hypothesis import settings

import background
import notebook_client
import skinlab
from skinlab import models

# Hypothesis's default 200 ms deadline per example is a timing assertion: on a machine shared
# with other work it fails examples that are merely slow. Speed is measured in benchmarks/.
settings.register_profile("skinlab", deadline=None)
settings.load_profile("skinlab")

EXECUTED = notebook_client.ROOT / "test-artifacts" / "notebooks"
"""Where the session's executed notebooks and their timings go."""


def pytest_collection_modifyitems(items):
    """The integration tests last, in their files' order: the unit tests run while the notebooks execute."""
    items.sort(key=lambda item: item.get_closest_marker("integration") is not None)


def pytest_collection_finish(session):
    """Start the notebook runs and the other slow preparations that selected tests need (tests/background.py)."""
    if session.config.option.collectonly:
        return
    if any("executed" in getattr(item, "fixturenames", ()) for item in session.items):
        EXECUTED.mkdir(parents=True, exist_ok=True)
        notebook_client.start(EXECUTED)
    background.start_for(session.items)


def pytest_sessionfinish(session):
    """Stop the notebook runs and the preparations (those not started are cancelled)."""
    notebook_client.stop()
    background.stop()


@pytest.fixture(scope="session")
def executed():
    """``executed(path)``: the session's one run of the course notebook ``path`` (a notebook_client.Execution).

    A notebook that failed to execute fails the test with the failing cell's report.
    """
    EXECUTED.mkdir(parents=True, exist_ok=True)
    notebook_client.start(EXECUTED)

    def run(path):
        execution = notebook_client.execution(path)
        if execution.notebook is None:
            pytest.fail(f"{path.name} failed to execute:\n{execution.error}", pytrace=False)
        return execution

    return run


# ------------------------------------------------------------------------ models
@pytest.fixture(scope="module")
def tube():
    """A three-bone tube, ``(mesh, skeleton)``."""
    return models.tube(n_bones=3, rings_per_bone=10, segments=16)


@pytest.fixture(scope="module")
def tube_binding(tube):
    """The tube bound with the default settings."""
    mesh, skeleton = tube
    return skinlab.bind(mesh, skeleton)


@pytest.fixture(scope="module")
def humanoid():
    """The 12,000-vertex humanoid, ``(mesh, skeleton)``."""
    return models.humanoid(12000)


# ------------------------------------------------------------------------ OpenGL
@pytest.fixture(scope="module")
def gl_renderer():
    """One offscreen Renderer per test module (creating a context costs ~50 ms)."""
    from skinlab.render.renderer import Renderer

    with Renderer(256, 256, samples=4) as renderer:
        yield renderer


@pytest.fixture
def renderer(gl_renderer):
    """The module's Renderer; after the test, the GL error flag must be clear."""
    yield gl_renderer
    if not gl_renderer.closed:
        assert gl_renderer.run_in_context(lambda ctx: ctx.error) == "GL_NO_ERROR"
