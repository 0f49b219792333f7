"""OpenGL rendering: the offscreen renderer, its GL thread, the camera, images and media.

Imports core and models only. moderngl is imported when the first
:class:`~skinlab.render.renderer.Renderer` is created, not when this package is imported.

- :mod:`~skinlab.render.renderer`: :class:`Renderer` (draw, read back, skin on the GPU);
- :mod:`~skinlab.render.camera`: :class:`Camera` and auto-framing;
- :mod:`~skinlab.render.pool`: the bounded pool of shared renderers;
- :mod:`~skinlab.render.media`: GIF and MP4 writers for animations.
"""

from skinlab.render.camera import Camera
from skinlab.render.pool import close_all, shared_renderer
from skinlab.render.renderer import (
    GPU_SKINNING_METHODS,
    MAX_BONES,
    Renderer,
    bone_colors,
    encode_image,
    save_figure_image,
    save_png,
)

__all__ = [
    "Camera",
    "Renderer",
    "shared_renderer",
    "close_all",
    "bone_colors",
    "encode_image",
    "save_figure_image",
    "save_png",
    "MAX_BONES",
    "GPU_SKINNING_METHODS",
]
