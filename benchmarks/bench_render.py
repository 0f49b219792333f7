"""GPU skinning and rendering speed (issue 3), beside the thesis's table (section 4.3).

Run: ``make bench`` or ``.venv/bin/python benchmarks/bench_render.py``.

Every figure is the median of repeated calls through the public API, from the Python call to
the numpy result: the bone uniforms are uploaded, the frame drawn and resolved (MSAA) and
read back into a ``(height, width, 4)`` array; ``skin_on_gpu`` includes the transform
feedback read-back and the float64 conversion. Poses change from call to call (a slider
drag); the mesh is uploaded once per binding, before timing.

The thesis measured a Core2 Duo E6550 with an ATI Radeon HD 2400 at 1680x1050 without
antialiasing; its "double", "quadruple" and "sextuple" models repeat the original model, so
here the 11,735-vertex humanoid's binding is repeated (the copies drawn in place) and the
thesis's table is repeated at its own resolution and without antialiasing, static (the rest
mesh, no skinning) and skinned.

This machine's speed drifts from run to run (a shared virtual machine), so the same process
also times the issue's reference, a "simple test shader" in a bare moderngl context (no
skinlab): the rest mesh drawn with a transform-only vertex shader and a constant colour at
512x512 without antialiasing, and a pass-through transform feedback of the vertex positions
(the issue measured about 6 ms and 0.5 ms). Every row prints its ratio to the reference. The
reference also times what 4x MSAA costs with nothing drawn (clear, resolve, read back), the
floor under every antialiased frame.
"""

from __future__ import annotations

import contextlib
import os
import sys
from pathlib import Path

import moderngl
import numpy as np

import skinlab
from skinlab import models
from skinlab import quaternion as Q
from skinlab.course.speed import THESIS_TABLE
from skinlab.render.renderer import Renderer

sys.path.insert(0, str(Path(__file__).parent))
from _timing import tiled, timed, verdict  # noqa: E402

THESIS_SIZE = (1680, 1050)
# The issue's "simple test shader" figures on this machine (ms): a frame of the 12,000-vertex
# humanoid at 512x512, and its transform feedback.
ISSUE_REFERENCE_MS = {"frame": 6.0, "feedback": 0.5}

_SIMPLE_VERTEX = """#version 330 core
uniform mat4 m_mvp;
in vec3 in_position;
void main() { gl_Position = m_mvp * vec4(in_position, 1.0); }
"""
_SIMPLE_FRAGMENT = """#version 330 core
out vec4 f_color;
void main() { f_color = vec4(0.8, 0.5, 0.3, 1.0); }
"""
_PASS_THROUGH = """#version 330 core
in vec3 in_position;
out vec3 out_position;
void main() { out_position = in_position; }
"""


def poses(skeleton: skinlab.Skeleton, count: int = 8, seed: int = 0) -> list:
    """``count`` random poses (every bone bent up to 0.5 rad about a random axis)."""
    rng = np.random.default_rng(seed)
    result = []
    for _ in range(count):
        posed = skeleton.copy()
        bends = Q.from_axis_angle(rng.normal(size=(skeleton.n_bones, 3)), rng.uniform(-0.5, 0.5, skeleton.n_bones))
        posed.set_rotations(Q.multiply(skeleton.rotations, bends))
        result.append(posed.forward_kinematics())
    return result


class SimpleShaderReference:
    """The issue's reference measurement, in a bare moderngl context on the calling thread.

    Parameters
    ----------
    mesh : skinlab.Mesh
        Drawn in its rest pose: ``positions`` (n, 3) and ``triangles`` (m, 3).
    camera : skinlab.Camera
        The view of the skinlab frames it is compared with.
    size : tuple of int
        Framebuffer (width, height), one sample per pixel.
    """

    def __init__(self, mesh: skinlab.Mesh, camera: skinlab.Camera, size: tuple = (512, 512)):
        self.ctx = moderngl.create_standalone_context(backend="egl")
        ctx = self.ctx
        self.size = size
        self.fbo = ctx.framebuffer(
            color_attachments=[ctx.renderbuffer(size, 4)], depth_attachment=ctx.depth_renderbuffer(size)
        )
        program = ctx.program(vertex_shader=_SIMPLE_VERTEX, fragment_shader=_SIMPLE_FRAGMENT)
        mvp = camera.projection_matrix(size[0] / size[1]) @ camera.view_matrix()
        program["m_mvp"].write(mvp.T.astype(np.float32).tobytes())
        self.vbo = ctx.buffer(mesh.positions.astype(np.float32).tobytes())
        self.ibo = ctx.buffer(mesh.triangles.astype(np.int32).tobytes())
        self.draw_vao = ctx.vertex_array(
            program, [(self.vbo, "3f", "in_position")], index_buffer=self.ibo, index_element_size=4
        )
        feedback = ctx.program(vertex_shader=_PASS_THROUGH, varyings=["out_position"])
        self.feedback_vao = ctx.vertex_array(feedback, [(self.vbo, "3f", "in_position")])
        self.n = mesh.n_vertices
        self.captured = ctx.buffer(reserve=12 * self.n)

    def frame(self) -> np.ndarray:
        """Clear, draw, read back: (height, width, 4) uint8."""
        self.fbo.use()
        self.fbo.clear(1.0, 1.0, 1.0, 1.0, depth=1.0)
        self.ctx.enable_only(moderngl.DEPTH_TEST)
        self.draw_vao.render(moderngl.TRIANGLES)
        image = np.empty((self.size[1], self.size[0], 4), dtype=np.uint8)
        self.fbo.read_into(image, components=4, alignment=1)
        return image

    def feedback(self) -> np.ndarray:
        """Pass the positions through transform feedback and read them back: (n, 3) float32."""
        self.fbo.use()
        self.feedback_vao.transform(self.captured, moderngl.POINTS, vertices=self.n)
        positions = np.empty((self.n, 3), dtype=np.float32)
        self.captured.read_into(positions)
        return positions

    def measure(self) -> dict:
        """Median ms of :meth:`frame` and :meth:`feedback` (keys "frame", "feedback")."""
        return {"frame": timed(self.frame, 40, 5)[0], "feedback": timed(self.feedback, 200, 20)[0]}

    @contextlib.contextmanager
    def empty_frame(self, size: tuple, samples: int = 4):
        """An empty multisampled frame of ``size`` (width, height), as a callable.

        Yields ``(draw, image)``: ``draw()`` clears colour and depth, resolves into one sample
        per pixel and reads the result back into ``image`` ((height, width, 4) uint8).
        """
        ctx = self.ctx
        msaa = ctx.framebuffer(
            color_attachments=[ctx.renderbuffer(size, 4, samples=samples)],
            depth_attachment=ctx.depth_renderbuffer(size, samples=samples),
        )
        resolved = ctx.framebuffer(color_attachments=[ctx.renderbuffer(size, 4)])
        image = np.zeros((size[1], size[0], 4), dtype=np.uint8)

        def draw():
            msaa.use()
            msaa.clear(1.0, 1.0, 1.0, 1.0, depth=1.0)
            ctx.copy_framebuffer(resolved, msaa)
            resolved.read_into(image, components=4, alignment=1)

        try:
            yield draw, image
        finally:
            for framebuffer in (msaa, resolved):
                for attachment in (*framebuffer.color_attachments, framebuffer.depth_attachment):
                    if attachment is not None:
                        attachment.release()
                framebuffer.release()

    def msaa_floor_ms(self, size: tuple, samples: int = 4) -> float:
        """Median ms of :meth:`empty_frame`: the cost of a frame with nothing drawn."""
        with self.empty_frame(size, samples) as (draw, _):
            return timed(draw, 30, 3)[0]

    def release(self) -> None:
        self.ctx.release()


def frame_ms(renderer: Renderer, obj, pose_list, repeats: int = 30, **kwargs) -> tuple:
    """``(median, best)`` ms of ``renderer.render`` cycling through ``pose_list`` (None: no pose)."""
    calls = iter(range(10**9))
    camera = renderer.camera_for(obj)

    def one():
        renderer.render(obj, pose_list[next(calls) % len(pose_list)] if pose_list else None, camera=camera, **kwargs)

    return timed(one, repeats, warmup=3)


def skin_ms(renderer: Renderer, binding, pose_list, repeats: int = 30) -> tuple:
    calls = iter(range(10**9))
    return timed(lambda: renderer.skin_on_gpu(binding, pose_list[next(calls) % len(pose_list)]), repeats, warmup=2)


def load() -> str:
    return f"load average {os.getloadavg()[0]:.2f}" if hasattr(os, "getloadavg") else "load unknown"


def main() -> None:
    mesh12, skeleton = models.humanoid(12_000)
    binding12 = skinlab.bind(mesh12, skeleton)
    mesh100, skeleton100 = models.humanoid(100_000)
    binding100 = skinlab.bind(mesh100, skeleton100)
    million = tiled(binding12, -(-1_000_000 // binding12.n_vertices))
    pose_list = poses(skeleton)
    pose_list100 = poses(skeleton100)

    with Renderer(512, 512, samples=4) as renderer:
        reference = SimpleShaderReference(mesh12, renderer.camera_for(binding12))
        before = reference.measure()
        info = renderer.info
        print(
            f"skinlab {skinlab.__version__} GPU benchmark on {info['GL_RENDERER']} ({info['GL_VERSION']}), "
            f"{os.cpu_count()} CPU cores ({load()}); humanoid with {skeleton.n_bones} bones, 4 bones per vertex"
        )
        print("median of repeated calls, read-back included; default colours (influence view), lit;")
        print("'4x MSAA' is the default, 'none' is render(..., antialias=False) (the widgets' frames while a")
        print("slider moves)")
        print()
        rows = []
        with Renderer(1024, 1024, samples=4) as large:
            for antialias in (True, False):
                label = "4x MSAA" if antialias else "none"
                rows.append(
                    (
                        "render",
                        binding12,
                        "512x512",
                        label,
                        frame_ms(renderer, binding12, pose_list, antialias=antialias),
                        8.0,
                        "frame",
                    )
                )
                rows.append(
                    (
                        "render",
                        binding12,
                        "1024x1024",
                        label,
                        frame_ms(large, binding12, pose_list, antialias=antialias),
                        12.0,
                        "frame",
                    )
                )
                rows.append(
                    (
                        "render",
                        binding100,
                        "512x512",
                        label,
                        frame_ms(renderer, binding100, pose_list100, repeats=15, antialias=antialias),
                        50.0,
                        "frame",
                    )
                )
        rows.append(
            ("skin_on_gpu", binding12, "-", "-", skin_ms(renderer, binding12, pose_list, repeats=200), 1.0, "feedback")
        )
        rows.append(
            ("skin_on_gpu", million, "-", "-", skin_ms(renderer, million, pose_list, repeats=15), 60.0, "feedback")
        )
        renderer.clear_cache()
        del million
        after = reference.measure()
        floors = {size: reference.msaa_floor_ms((size, size)) for size in (512, 1024)}
        reference.release()
    today = {key: 0.5 * (before[key] + after[key]) for key in before}
    print(
        "reference, the issue's simple test shader (bare moderngl, 12,000 vertices, median ms before / after the rows):"
    )
    print(
        f"  frame 512x512, no antialiasing: {before['frame']:.2f} / {after['frame']:.2f} "
        f"(issue: about {ISSUE_REFERENCE_MS['frame']:.0f}); transform feedback: {before['feedback']:.2f} / "
        f"{after['feedback']:.2f} (issue: about {ISSUE_REFERENCE_MS['feedback']:.1f})"
    )
    print(
        f"  an empty 4x MSAA frame (clear, resolve, read back): {floors[512]:.2f} at 512x512, "
        f"{floors[1024]:.2f} at 1024x1024"
    )
    print("'x ref' is the median over the mean reference of its kind (frame or transform feedback)")
    print()
    header = (
        f"{'what':<12} | {'vertices':>9} | {'image':<9} | {'antialias':<9} | {'median ms':>9} | "
        f"{'best ms':>7} | {'x ref':>6} | {'target':>6} |"
    )
    print(header)
    print("-" * len(header))
    for what, binding, image, antialias, (ms, best), target, kind in rows:
        print(
            f"{what:<12} | {binding.n_vertices:>9,} | {image:<9} | {antialias:<9} | {ms:>9.2f} | "
            f"{best:>7.2f} | {ms / today[kind]:>6.2f} | {target:>6.1f} | {verdict(ms, target)}"
        )
    print()
    width, height = THESIS_SIZE
    print(f"The thesis's table (section 4.3: Radeon HD 2400, {width}x{height}, no antialiasing, skinned) beside")
    print("skinlab on this machine at the same size, no antialiasing, plain colour; static = the rest mesh")
    print("without skinning (mesh.vert), skinned = the thesis's shader (skin.vert); copies drawn in place")
    print()
    originals = {n: skinlab.bind(*models.humanoid(n)) for n in (547, 2_501)}
    originals[11_735] = skinlab.bind(*models.humanoid(11_735))
    header = (
        f"{'model':<12} | {'vertices':>8} | {'triangles':>9} | {'thesis ms':>9} | {'fps':>4} | "
        f"{'static ms':>9} | {'skinned ms':>10} | {'fps':>5} | {'speed-up':>8}"
    )
    print(header)
    print("-" * len(header))
    with Renderer(width, height, samples=0) as renderer:
        for row in THESIS_TABLE:
            binding = originals.get(row.vertices) or tiled(originals[11_735], row.vertices // 11_735)
            static, _ = frame_ms(renderer, binding.mesh, None, color="plain")
            skinned, _ = frame_ms(renderer, binding, pose_list, color="plain")
            print(
                f"{row.model:<12} | {binding.n_vertices:>8,} | {binding.mesh.n_triangles:>9,} | {row.ms:>9.0f} | "
                f"{row.fps:>4.0f} | {static:>9.2f} | {skinned:>10.2f} | {1e3 / skinned:>5.0f} | "
                f"{row.ms / skinned:>7.1f}x"
            )
            renderer.clear_cache()
    print()
    print("The thesis's frame times include ~8 ms of its UI and housekeeping; its triangle counts")
    print("differ slightly from the procedural humanoid's. Medians; other processes on the same")
    print(f"cores inflate them ({load()} at the end).")


if __name__ == "__main__":
    main()
