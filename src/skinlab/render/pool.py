"""A bounded pool of offscreen renderers shared by every panel, figure and command.

Creating a :class:`~skinlab.render.renderer.Renderer` costs an EGL context and a GL thread,
so panels of one image size share one. The pool keeps the :data:`POOL_SIZE` most recently
requested renderers; an older one leaves the pool but keeps working for whoever still holds
it, and its context and thread end when the last reference goes (the renderer's finalizer).
"""

from __future__ import annotations

import threading
from collections import OrderedDict

from skinlab.core.validation import check_int
from skinlab.render.renderer import Renderer

__all__ = ["POOL_SIZE", "shared_renderer", "close_all"]

POOL_SIZE = 6
"""How many renderers (distinct ``(width, height, samples)``) the pool keeps alive."""

_POOL: OrderedDict[tuple[int, int, int], Renderer] = OrderedDict()
_LOCK = threading.Lock()


def shared_renderer(width: int = 480, height: int = 400, samples: int = 4) -> Renderer:
    """The shared offscreen renderer of one image size and sample count.

    Parameters
    ----------
    width, height : int
        Image size in pixels, at least 1.
    samples : int
        MSAA samples (0 for none).

    Returns
    -------
    Renderer
        Created on first use (and again if it was closed). Its methods are thread-safe.
    """
    key = (check_int(width, "width", low=1), check_int(height, "height", low=1), check_int(samples, "samples", low=0))
    with _LOCK:
        renderer = _POOL.pop(key, None)
        if renderer is None or renderer.closed:
            renderer = Renderer(*key)
        _POOL[key] = renderer
        while len(_POOL) > POOL_SIZE:
            _POOL.popitem(last=False)
        return renderer


def close_all() -> None:
    """Close every pooled renderer and empty the pool (their holders get closed renderers)."""
    with _LOCK:
        renderers = list(_POOL.values())
        _POOL.clear()
    for renderer in renderers:
        renderer.close()
