"""OpenGL rendering: the offscreen renderer, its GL thread, the camera, images and media.

Imports core and models only. moderngl is imported when the first
:class:`~skinlab.render.renderer.Renderer` is created, Pillow and matplotlib when an image is
encoded or a figure exported, not when this package is imported.

- :mod:`~skinlab.render.renderer`: :class:`Renderer` (draw, read back, skin on the GPU);
- :mod:`~skinlab.render._gl`: its GL thread, the context's state, GPU buffers and layouts;
- :mod:`~skinlab.render.methods`: the table of GPU skinning methods (:data:`GPU_METHODS`, one
  :class:`GpuMethod` and one GLSL file each);
- :mod:`~skinlab.render.uniforms`: the bone uniforms (:func:`pack_lbs`, :func:`pack_dqs`);
- :mod:`~skinlab.render.shaders`: the shader loader (``#include``, ``#line``);
- :mod:`~skinlab.render.overlay`: bones, joint spheres and axes drawn over the mesh;
- :mod:`~skinlab.render.colors`: the influence palette and the weight heat map;
- :mod:`~skinlab.render.camera`: :class:`Camera` and auto-framing;
- :mod:`~skinlab.render.probe`: the one OpenGL probe (the renderer's own context);
- :mod:`~skinlab.render.images`: PNG/JPEG files and matplotlib figure export;
- :mod:`~skinlab.render.pool`: the bounded pool of shared renderers;
- :mod:`~skinlab.render.media`: GIF and MP4 writers for animations.
"""

from skinlab.render.camera import Camera
from skinlab.render.colors import WEIGHT_RAMP, bone_colors, weight_colors
from skinlab.render.images import encode_image, export_figure, save_figure_image, save_png
from skinlab.render.methods import GPU_METHODS, GpuMethod, gpu_method
from skinlab.render.pool import close_all, shared_renderer
from skinlab.render.probe import GL_INSTALL_HINT, probe
from skinlab.render.renderer import Renderer
from skinlab.render.shaders import load_shader, shader_dir
from skinlab.render.uniforms import MAX_BONES, pack_dqs, pack_lbs

__all__ = [
    "Camera",
    "Renderer",
    "GPU_METHODS",
    "GpuMethod",
    "gpu_method",
    "shared_renderer",
    "close_all",
    "bone_colors",
    "weight_colors",
    "WEIGHT_RAMP",
    "encode_image",
    "export_figure",
    "save_figure_image",
    "save_png",
    "load_shader",
    "shader_dir",
    "pack_lbs",
    "pack_dqs",
    "MAX_BONES",
    "GL_INSTALL_HINT",
    "probe",
]
