"""skinlab.render.pool: the bounded pool of shared renderers."""

from __future__ import annotations

import numpy as np
import pytest

import skinlab
from skinlab import models
from skinlab.render import pool


@pytest.fixture
def empty_pool():
    pool.close_all()
    yield
    pool.close_all()


def test_the_pool_keeps_the_most_recent_pool_size_renderers(empty_pool):
    sizes = [(16 + k, 16, 0) for k in range(pool.POOL_SIZE + 1)]
    renderers = [pool.shared_renderer(*size) for size in sizes]
    assert len({id(r) for r in renderers}) == len(sizes)
    # The last POOL_SIZE are kept (asking again gives the same renderer, most recent first) ...
    assert all(pool.shared_renderer(*size) is r for size, r in reversed(list(zip(sizes[1:], renderers[1:]))))
    # ... the first one asked for left: asking again makes a new one.
    first_again = pool.shared_renderer(*sizes[0])
    assert first_again is not renderers[0] and (first_again.width, first_again.height) == (16, 16)


def test_a_renderer_that_left_the_pool_still_renders(empty_pool):
    binding = skinlab.bind(*models.tube(n_bones=2))
    left = pool.shared_renderer(40, 30, 0)
    for k in range(pool.POOL_SIZE):
        pool.shared_renderer(41 + k, 30, 0)
    image = left.render(binding)
    assert not left.closed and image.shape == (30, 40, 4)
    assert np.any(image[..., :3] != 255)
    assert pool.shared_renderer(40, 30, 0) is not left  # it had left the pool


def test_a_closed_renderer_is_replaced_and_close_all_closes_every_one(empty_pool):
    first = pool.shared_renderer(20, 20, 0)
    first.close()
    second = pool.shared_renderer(20, 20, 0)
    assert second is not first and not second.closed
    pool.close_all()
    assert second.closed
    assert pool.shared_renderer(20, 20, 0) is not second


def test_the_pool_checks_its_arguments(empty_pool):
    with pytest.raises(TypeError, match="width"):
        pool.shared_renderer(20.0, 20)
    with pytest.raises(ValueError, match="samples"):
        pool.shared_renderer(20, 20, -1)
