"""Shared pytest fixtures."""

from __future__ import annotations

import pytest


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
