"""Notebook 05, the shader: bones per vertex (thesis figure 8), the bone uniforms, one skinned vertex.

Figure ``bones_per_vertex`` with its fold counter :func:`folded_triangles`; exercises
``pack_bone_uniforms`` (the reference is :func:`skinlab.render.uniforms.pack_lbs`, the
packer the renderer uploads) and ``skin_vertex``.
"""

from __future__ import annotations

import re
from collections.abc import Callable

import numpy as np
from matplotlib.collections import PolyCollection

from skinlab.core import quaternion as quat
from skinlab.core.binding import bind
from skinlab.core.posing import joint_rotation
from skinlab.core.skeleton import Pose
from skinlab.core.skinning import skin, skin_reference
from skinlab.core.testing import random_skeleton
from skinlab.core.validation import check_int
from skinlab.course._checking import (
    agree,
    call,
    check_callable,
    exercise,
    make_cases,
    printer,
    random_unit_quaternion,
    run,
    same_rotations,
    show,
)
from skinlab.course._style import figure, new_figure
from skinlab.course.binding_weights import draw_bones, influence_rgb, strip_2d
from skinlab.render.colors import bone_colors
from skinlab.render.uniforms import pack_dqs, pack_lbs


def folded_triangles(positions, triangles) -> int:
    """Triangles of a planar mesh whose orientation flipped (pushed into one another).

    Parameters
    ----------
    positions : array_like, shape (n, 2) or (n, 3)
        Only x and y are used.
    triangles : array_like of int, shape (m, 3)

    Returns
    -------
    int
        Number of triangles with a non-positive signed area in the x-y plane.
    """
    p = np.asarray(positions, dtype=np.float64)[:, :2]
    t = np.asarray(triangles)
    a, b, c = p[t[:, 0]], p[t[:, 1]], p[t[:, 2]]
    area = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    return int(np.count_nonzero(area <= 0))


@figure(
    "bones_per_vertex",
    "One, two, three and four bones per vertex at a joint bent by "
    "90 degrees: one bone tears and folds, more bones blend",
    thesis_figure=8,
)
def bones_per_vertex(angle: float = 90.0, exponent: float = 2.0, joint: str = "b1"):
    """Thesis figure 8: the same bend skinned with 1, 2, 3 and 4 bones per vertex.

    Parameters
    ----------
    angle : float
        Bend of ``joint`` in degrees (counter-clockwise).
    exponent : float
        Falloff exponent of the binding.
    joint : str
        Bone of :func:`strip_2d` that is bent relative to its parent.

    Returns
    -------
    matplotlib.figure.Figure
        One panel per count, triangles coloured by the influence zones, with the number of
        folded (flipped) triangles and the largest edge stretch.
    """
    mesh, skeleton = strip_2d(n_bones=4, columns_per_bone=10, rows=6)
    posed = skeleton.copy()
    posed.set_rotation(joint, joint_rotation(skeleton.rotation(joint), bend_z=angle))
    pose = posed.forward_kinematics()
    colors = bone_colors(skeleton.n_bones)
    edges = np.concatenate([mesh.triangles[:, [0, 1]], mesh.triangles[:, [1, 2]], mesh.triangles[:, [2, 0]]])
    rest_length = np.linalg.norm(mesh.positions[edges[:, 0]] - mesh.positions[edges[:, 1]], axis=1)
    fig, axes = new_figure(1, 4, width=12.0, height=3.9)
    for k, ax in zip((1, 2, 3, 4), axes):
        binding = bind(mesh, skeleton, bones_per_vertex=k, exponent=exponent)
        positions, _ = skin(binding, pose)
        rgb = influence_rgb(binding.bone_indices, binding.weights, skeleton.n_bones)
        faces = positions[mesh.triangles][:, :, :2]
        collection = PolyCollection(
            faces, facecolors=rgb[mesh.triangles].mean(axis=1), edgecolors="0.15", linewidths=0.3, alpha=0.85
        )
        ax.add_collection(collection)
        draw_bones(ax, pose, colors)
        stretch = np.linalg.norm(positions[edges[:, 0]] - positions[edges[:, 1]], axis=1) / rest_length
        ax.set_title(
            f"{k} bone{'s' if k > 1 else ''} per vertex\n"
            f"folded triangles: {folded_triangles(positions, mesh.triangles)}, "
            f"max stretch ×{stretch.max():.2f}",
            fontsize=9,
        )
        ax.set_aspect("equal")
        ax.set_axis_off()
        everything = np.concatenate([positions[:, :2], pose.tails[:, :2], pose.heads[:, :2]])
        ax.set_xlim(everything[:, 0].min() - 0.2, everything[:, 0].max() + 0.2)
        ax.set_ylim(everything[:, 1].min() - 0.2, everything[:, 1].max() + 0.2)
    return fig


def _pack_bone_uniforms_reference(pose: Pose, max_bones: int):
    """The arrays uploaded to the shader's ``boneRotation[]`` and ``bonePosition[]`` uniforms.

    What the renderer's own packer, :func:`skinlab.render.uniforms.pack_lbs`, uploads.

    Parameters
    ----------
    pose : Pose
        Forward kinematics of the skeleton (n bones).
    max_bones : int
        Length of the uniform arrays (>= n).

    Returns
    -------
    rotations : numpy.ndarray of float32, shape (max_bones, 4)
        World orientations, w-first ``(s, x, y, z)`` as the shader reads them (scalar in
        ``.x``); unused slots hold the identity ``(1, 0, 0, 0)``.
    positions : numpy.ndarray of float32, shape (max_bones, 3)
        Bone heads; unused slots zero.
    """
    rotations = np.tile(np.array([1.0, 0.0, 0.0, 0.0], dtype=np.float32), (max_bones, 1))
    positions = np.zeros((max_bones, 3), dtype=np.float32)
    rotations[: pose.n_bones] = pose.orientations
    positions[: pose.n_bones] = pose.heads
    return rotations, positions


def _rows(array) -> str:
    values = np.round(np.asarray(array, dtype=np.float64), 4) + 0.0
    with np.printoptions(precision=4, suppress=True):
        return "\n      " + np.array2string(values, separator=", ").replace("\n", "\n      ")


@exercise(
    "pack_bone_uniforms",
    "05",
    "the float32 arrays uploaded to boneRotation[] and bonePosition[]",
    _pack_bone_uniforms_reference,
    forbidden=(pack_lbs, pack_dqs),
    allowed=("skinlab.core._pose.Pose",),
)
def check_pack_bone_uniforms(
    pack_bone_uniforms: Callable, n_cases: int = 10, seed: int = 22, verbose: bool = True
) -> bool:
    """Check ``pack_bone_uniforms(pose, max_bones) -> (rotations, positions)``.

    The expected result is :func:`_pack_bone_uniforms_reference`: float32 arrays of shape
    ``(max_bones, 4)`` (world orientations, w-first, identity padding; each row or its
    negative, the same rotation) and ``(max_bones, 3)`` (bone heads, zero padding).

    Parameters
    ----------
    pack_bone_uniforms : callable
        Your function.
    n_cases, seed, verbose
        As in :func:`check_nearest_bones`.

    Returns
    -------
    bool
    """
    name = "pack_bone_uniforms"
    check_callable(name, pack_bone_uniforms)
    say = printer(verbose)

    def random_case(rng):
        skeleton = random_skeleton(rng, lengths=(0.3, 1.5), prefix="bone", n_bones=int(rng.integers(1, 7)))
        return skeleton, skeleton.n_bones + int(rng.integers(0, 5))

    cases = make_cases(n_cases, seed, (), random_case)
    for number, (skeleton, max_bones) in enumerate(cases, start=1):
        pose = skeleton.forward_kinematics()
        where = f"   case {number}: a skeleton of {skeleton.n_bones} bones, max_bones = {max_bones}"
        ok, got = call(name, pack_bone_uniforms, (pose, max_bones), number, say, [where])
        if not ok or not _packed_agrees(name, skeleton, pose, max_bones, got, where, say):
            return False
        del got  # the next case's call finds no earlier result here
    say(f"✓ {name}: all {len(cases)} cases agree with the reference.")
    return True


def _packed_agrees(name: str, skeleton, pose: Pose, max_bones: int, got, where: str, say) -> bool:
    """Whether ``got`` is the packed uniforms of ``pose``; the reference is computed now, after the call."""
    if not isinstance(got, (tuple, list)) or len(got) != 2:
        say(f"✗ {name}: return two arrays, (rotations, positions); got {type(got).__name__}")
        return False
    for label, array, reference in zip(("rotations", "positions"), got, _pack_bone_uniforms_reference(pose, max_bones)):
        array = np.asarray(array)
        if array.shape != reference.shape:
            say(f"✗ {name}: {label} should have shape {reference.shape} (one row per uniform slot), got {array.shape}")
            say(where)
            return False
        if array.dtype != np.float32:
            say(f"✗ {name}: {label} should be float32 (the GPU's float), got {array.dtype}")
            return False
        same = same_rotations if label == "rotations" else np.allclose
        if not same(array, reference, atol=1e-6):
            say(f"✗ {name}: {label} differ from the reference")
            say(where)
            say(f"   expected:{_rows(reference)}")
            say(f"   got:{_rows(array)}")
            hint = _packing_hint(label, array, reference, skeleton, pose)
            if hint:
                say(f"   hint: {hint}")
            return False
    return True


def _packing_hint(label: str, array, reference, skeleton, pose: Pose) -> str | None:
    n = pose.n_bones
    if label == "positions":
        return (
            "the shader adds the bone's head B (pose.heads), not its tail"
            if np.allclose(array[:n], pose.tails, atol=1e-6)
            else None
        )
    if np.allclose(array[:n], quat.to_xyzw(pose.orientations), atol=1e-6):
        return "the shader expects w first (s, x, y, z); to_xyzw is for three.js only"
    if np.allclose(array[:n], quat.normalize(skeleton.rotations), atol=1e-6):
        return "upload the world orientations (pose.orientations), not the rotations relative to the parents"
    if np.allclose(array[:n], reference[:n], atol=1e-6):
        return "fill the unused slots with the identity (1, 0, 0, 0), not zeros"
    return None


def _skin_vertex_reference(local_positions, weights, heads, orientations):
    """``p = Σ_i w_i (rotate(p_i, q_i) + t_i)`` for one vertex with k influences."""
    moved = quat.rotate(local_positions, orientations) + heads
    return weights @ moved


@exercise(
    "skin_vertex",
    "05",
    "linear blend skinning of one vertex",
    _skin_vertex_reference,
    forbidden=(skin, skin_reference, bind),
    allowed=("skinlab.core.quaternion",),
)
def check_skin_vertex(skin_vertex, n_cases: int = 20, seed: int = 9, verbose: bool = True) -> bool:
    """Check ``skin_vertex(local_positions, weights, heads, orientations) -> (3,)``.

    Parameters
    ----------
    skin_vertex : callable
        Your function: ``local_positions`` (k, 3) in each bone's frame, ``weights`` (k,) summing
        to 1, the posed bones' ``heads`` (k, 3) and world ``orientations`` (k, 4) w-first in;
        the skinned position (3,) out.
    n_cases, seed, verbose
        As in :func:`check_complex_product`.

    Returns
    -------
    bool
    """

    def random_case(rng):
        k = int(rng.integers(1, 5))
        weights = rng.uniform(0.1, 1.0, k)
        return (
            rng.normal(size=(k, 3)),
            weights / weights.sum(),
            rng.normal(size=(k, 3)),
            np.array([random_unit_quaternion(rng) for _ in range(k)]),
        )

    cases = make_cases(n_cases, seed, (), random_case)

    def no_translation(args, expected, got):
        p, w, t, q = args
        return "add the bone's head t_i after rotating" if agree(got, w @ quat.rotate(p, q)) else None

    def unweighted(args, expected, got):
        p, w, t, q = args
        moved = quat.rotate(p, q) + t
        if agree(got, moved.sum(axis=0)) or agree(got, moved.mean(axis=0)):
            return "multiply each bone's result by its weight w_i before adding"
        return None

    return run(
        "skin_vertex",
        skin_vertex,
        cases,
        _skin_vertex_reference,
        ("local_positions", "weights", "heads", "orientations"),
        (no_translation, unweighted),
        verbose,
    )


_GLSL_NAME = "rotate_vector_glsl"
_GLSL_FILE = "your_rotateVector.glsl"
_GLSL_FORBIDDEN = ("multiplyQuaternions",)
"""skinlab's own GLSL function that the exercise asks the student to do without."""

_GLSL_REFERENCE = """\
// v' = v + 2 s (u x v) + 2 u x (u x v), for q = (s, u) = (q.x, q.yzw)
vec3 rotateVector(vec3 v, vec4 q)
{
    vec3 uv = cross(q.yzw, v);
    return v + 2.0 * q.x * uv + 2.0 * cross(q.yzw, uv);
}
"""


_GLSL_COMMENTS_AND_STRINGS = re.compile(r'//[^\n]*|/\*.*?\*/|"(?:\\.|[^"\\])*"', re.DOTALL)
_GLSL_PRODUCT_SIGNATURE = re.compile(r"\bvec4\s+(\w+)\s*\(\s*(?:in\s+)?vec4\s+\w+\s*,\s*(?:in\s+)?vec4\s+\w+\s*\)")


def glsl_quaternion_product(source: str) -> str | None:
    """How ``source`` uses a quaternion product, or None; comments and string literals are ignored.

    A call of skinlab's ``multiplyQuaternions`` is one, and so is a function of its own
    defined as ``vec4 name(vec4 a, vec4 b)`` (a renamed copy of the product).

    Parameters
    ----------
    source : str
        GLSL text.

    Returns
    -------
    str or None
        E.g. ``"uses multiplyQuaternions"`` or ``"defines vec4 qmul(vec4, vec4)"``.
    """
    code = _GLSL_COMMENTS_AND_STRINGS.sub(" ", source)
    for name in _GLSL_FORBIDDEN:
        if re.search(rf"\b{name}\b", code):
            return f"uses {name}"
    defined = _GLSL_PRODUCT_SIGNATURE.search(code)
    return f"defines vec4 {defined.group(1)}(vec4, vec4)" if defined else None


def _rotate_vector_glsl_reference() -> str:
    """The GLSL source of ``rotateVector`` in the expanded form (no quaternion product)."""
    return _GLSL_REFERENCE


def run_rotate_vector_glsl(source: str, vectors: np.ndarray, quaternions: np.ndarray) -> np.ndarray:
    """Compile ``source`` as ``rotateVector`` inside skinlab's skinning shader and run it on the GPU.

    The student's text replaces ``quaternion.glsl`` (as the file ``your_rotateVector.glsl``, so
    compile errors carry its own line numbers); ``skinning.glsl``, ``skin_feedback.vert`` and the
    other files are skinlab's, loaded by :func:`skinlab.render.shaders.compile_program`. Vertex ``i`` is bound to
    bone ``i`` alone (weight 1, head at the origin), so transform feedback returns
    ``rotateVector(vectors[i], quaternions[i])``. Runs on the shared renderer's GL thread.

    Parameters
    ----------
    source : str
        GLSL defining ``vec3 rotateVector(vec3 v, vec4 q)``.
    vectors : numpy.ndarray, shape (n, 3)
    quaternions : numpy.ndarray, shape (n, 4)
        Unit quaternions, w-first (the shader's ``.x``); ``n <= MAX_BONES``.

    Returns
    -------
    numpy.ndarray, shape (n, 3), float32

    Raises
    ------
    skinlab.render.shaders.ShaderError
        The source does not compile; the message names ``your_rotateVector.glsl:line(column)``.
    """
    import tempfile
    from pathlib import Path

    from skinlab.course._rendered import renderer
    from skinlab.render.shaders import ShaderError, compile_program, shader_dir
    from skinlab.render.uniforms import MAX_BONES

    n = len(vectors)
    data = np.zeros(n, dtype=[("p", "f4", 12), ("nrm", "f4", 12), ("b", "i4", 4), ("w", "f4", 4)])
    data["p"][:, :3] = vectors
    data["nrm"][:, :3] = vectors
    data["b"][:, 0] = np.arange(n)
    data["w"][:, 0] = 1.0
    rotations = np.tile(np.array([1.0, 0.0, 0.0, 0.0], dtype=np.float32), (MAX_BONES, 1))
    rotations[:n] = quaternions

    def on_gl_thread(ctx):
        with tempfile.TemporaryDirectory() as folder:
            folder = Path(folder)
            for file in shader_dir().iterdir():
                if file.name != "quaternion.glsl":
                    (folder / file.name).write_text(file.read_text())
            (folder / "quaternion.glsl").write_text(f'#include "{_GLSL_FILE}"\n')
            (folder / _GLSL_FILE).write_text(source if source.endswith("\n") else source + "\n")
            try:
                program = compile_program(
                    ctx, "skin_feedback.vert", varyings=("out_position", "out_normal"), folder=folder
                )
            except ShaderError:
                _ = ctx.error  # reading glGetError clears the flag the failed compile left behind
                raise
        program["boneRotation"].write(rotations.tobytes())
        program["bonePosition"].write(np.zeros((MAX_BONES, 3), dtype=np.float32).tobytes())
        vbo = ctx.buffer(data.tobytes())
        out = [ctx.buffer(reserve=n * 12), ctx.buffer(reserve=n * 12)]
        vao = ctx.vertex_array(
            program, [(vbo, "12f 12f 4i 4f", "in_positions", "in_normals", "in_bones", "in_weights")]
        )
        bound, fbo = ctx.fbo, ctx.simple_framebuffer((1, 1))
        try:
            fbo.use()  # surfaceless EGL captures zeros unless a framebuffer is bound
            vao.transform(out, 0, vertices=n)  # 0 = GL_POINTS
            return np.frombuffer(out[0].read(), dtype=np.float32).reshape(n, 3).copy()
        finally:
            # Rebind the framebuffer that was bound; on a fresh context there was none, and this
            # one stays bound (releasing a bound framebuffer breaks the context's next calls).
            kept = () if bound is None else (fbo,)
            if bound is not None:
                bound.use()
            for obj in (vao, vbo, *out, *kept, program):
                obj.release()

    return renderer().run_in_context(on_gl_thread)


@exercise(
    _GLSL_NAME,
    "05",
    "rotateVector in GLSL without the quaternion product, run by transform feedback",
    _rotate_vector_glsl_reference,
    kind="glsl",
)
def check_rotate_vector_glsl(source, n_cases: int = 32, seed: int = 51, verbose: bool = True) -> bool:
    """Check GLSL ``source`` defining ``vec3 rotateVector(vec3 v, vec4 q)`` on the GPU against numpy.

    Parameters
    ----------
    source : str
        Your GLSL (no ``#version``); it must not call skinlab's ``multiplyQuaternions``.
    n_cases : int
        Vectors and quaternions tried (at most ``MAX_BONES``), the first ones fixed.
    seed : int
        Seed of the random cases.
    verbose : bool
        Print the verdict.

    Returns
    -------
    bool
        True if the GPU's results agree with ``quat.rotate`` to float32 rounding (1e-5).
    """
    from skinlab.render.shaders import ShaderError
    from skinlab.render.uniforms import MAX_BONES

    say = printer(verbose)
    if not isinstance(source, str):
        raise TypeError(f"check_{_GLSL_NAME}: expected your GLSL source as a str, got {type(source).__name__}")
    if source.replace("...", "").strip() == "":
        say(f"○ {_GLSL_NAME}: not attempted yet (the source is still `...`). Write rotateVector and run again.")
        return False
    product = glsl_quaternion_product(source)
    if product:
        say(
            f"✗ {_GLSL_NAME}: your GLSL {product}, a quaternion product; this exercise asks for "
            "rotateVector without one (the expanded formula)."
        )
        return False
    n = min(check_int(n_cases, "n_cases", low=1), MAX_BONES)
    rng = np.random.default_rng(seed)
    vectors = np.concatenate([np.eye(3), rng.normal(size=(max(n - 3, 0), 3))])[:n]
    quaternions = np.array([random_unit_quaternion(rng) for _ in range(n)])
    try:
        got = run_rotate_vector_glsl(source, vectors, quaternions).astype(np.float64)
    except ShaderError as error:
        say(f"✗ {_GLSL_NAME}: your GLSL does not compile (lines of {_GLSL_FILE} are yours):\n{error}")
        return False
    expected = quat.rotate(vectors, quaternions)
    worst = float(np.max(np.abs(got - expected)))
    if not np.all(np.isfinite(got)) or worst > 1e-5:
        case = int(np.argmax(np.max(np.abs(got - expected), axis=1)))
        say(f"✗ {_GLSL_NAME}: case {case + 1} of {n} differs from numpy")
        say(f"   v = {show(vectors[case])}\n   q = {show(quaternions[case])}")
        say(f"   expected: {show(expected[case])}\n   GPU got:  {show(got[case])}")
        if np.max(np.abs(got - quat.rotate(vectors, quaternions * [1, -1, -1, -1]))) < 1e-5:
            say("   hint: that is the inverse rotation: check the sign of the s (u x v) term")
        return False
    say(f"✓ {_GLSL_NAME}: the GPU agrees with numpy on all {n} cases (largest difference {worst:.2g}).")
    return True
