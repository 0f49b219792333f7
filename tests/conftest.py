"""Shared pytest fixtures, and hypothesis without per-example deadlines."""

from __future__ import annotations

import pytest
from hypothesis import settings

# Hypothesis's default 200 ms deadline per example is a timing assertion: on a machine shared
# with other work it fails examples that are merely slow. Speed is measured in benchmarks/.
settings.register_profile("skinlab", deadline=None)
settings.load_profile("skinlab")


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
