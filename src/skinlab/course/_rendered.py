"""Offscreen renders in figures: the shared renderer, the cached bound humanoid, rows of images.

Used by the figures of :mod:`skinlab.course.artifacts` and :mod:`skinlab.course.gallery`.
"""

from __future__ import annotations

import functools

import numpy as np

from skinlab.core.binding import bind
from skinlab.course._style import new_figure
from skinlab.models import shapes as models
from skinlab.render import media
from skinlab.render.camera import Camera

FIGURE_VERTICES = 11735
"""Vertices of the humanoid in the figures: the size of the thesis's original model."""


_PANEL = (520, 680)


def renderer(width: int = _PANEL[0], height: int = _PANEL[1]):
    """The offscreen renderer the figures draw with (one per size, shared with the widgets).

    Parameters
    ----------
    width, height : int
        Image size in pixels.

    Returns
    -------
    Renderer
        4x MSAA.
    """
    from skinlab.render.pool import shared_renderer

    return shared_renderer(width, height, samples=4)


@functools.lru_cache(maxsize=6)
def _bound_humanoid(n_vertices: int, method: str):
    mesh, skeleton = models.humanoid(n_vertices)
    return bind(mesh, skeleton, method=method), skeleton


def humanoid_binding(n_vertices: int = FIGURE_VERTICES, method: str = "distance"):
    """The humanoid bound with 4 bones per vertex and exponent 2 (the thesis's settings), cached.

    Parameters
    ----------
    n_vertices : int
        500 to 100,000.
    method : str
        Binding method (:data:`skinlab.BIND_METHODS`); the thesis's is ``"distance"``.

    Returns
    -------
    binding : Binding
        Shared between calls: do not modify it.
    skeleton : Skeleton
        A fresh copy of the bound skeleton in its rest pose.
    """
    binding, skeleton = _bound_humanoid(int(n_vertices), method)
    return binding, skeleton.copy()


def show_image(ax, image: np.ndarray, title: str | None = None) -> None:
    ax.imshow(image)
    ax.set_axis_off()
    if title:
        ax.set_title(title)


def image_row(images, titles, height: float):
    """A figure of renders side by side, cropped alike (:func:`skinlab.media.crop_to_content`).

    Parameters
    ----------
    images : sequence of numpy.ndarray, each shape (height, width, 4)
        RGBA renders of one size, left to right.
    titles : sequence of str
        One title for each image.
    height : float
        Figure height in inches; the width is 6.4.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = new_figure(1, len(images), width=6.4, height=height)
    for ax, image, title in zip(np.atleast_1d(axes), media.crop_to_content(images), titles):
        show_image(ax, image, title)
    return fig


def camera_for_points(points: np.ndarray, render, azimuth: float, elevation: float, margin: float = 1.15) -> Camera:
    return Camera.frame(
        points.min(axis=0),
        points.max(axis=0),
        azimuth=azimuth,
        elevation=elevation,
        aspect=render.width / render.height,
        margin=margin,
    )


CLEAR = (1.0, 1.0, 1.0, 0.0)
