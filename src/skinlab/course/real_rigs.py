"""Notebook 10, real rigs: glTF skins, inverse bind matrices, the matrix palette, motion capture.

Figure ``rig_skeletons`` (the Fox's joints and the CMU walk's skeleton); :func:`path_camera`, a
camera that keeps a skeleton walking across the scene in view; exercises ``joint_matrix``
(glTF's ``jointMatrix = global(joint) inverseBind``) and ``decode_accessor`` (one accessor's
bytes read by hand).
"""

from __future__ import annotations

import numpy as np

from skinlab.core import quaternion as quat
from skinlab.core.animation import SkeletonAnimation
from skinlab.core.skeleton import Skeleton
from skinlab.core.validation import as_float_array, check_instance
from skinlab.course._checking import agree, exercise, make_cases, run
from skinlab.course._style import PALETTE, axes_3d, figure, new_figure
from skinlab.models.samples import sample
from skinlab.render.camera import Camera

_DTYPES = {5120: "<i1", 5121: "<u1", 5122: "<i2", 5123: "<u2", 5125: "<u4", 5126: "<f4"}


def _draw_skeleton(ax, pose, color, title: str) -> None:
    for head, tail in zip(pose.heads, pose.tails):
        ax.plot(*np.stack([head, tail]).T, color=color, lw=2)
    ax.scatter(*pose.heads.T, color=PALETTE["highlight"], s=8, depthshade=False)
    points = np.concatenate([pose.heads, pose.tails])
    lower, upper = points.min(axis=0), points.max(axis=0)
    axes_3d(ax, 0.55 * float((upper - lower).max()), (lower + upper) / 2)
    ax.set_title(title)


@figure(
    "rig_skeletons",
    "Two real skeletons: the Fox's 24 joints (glTF, walking at 0.3 s) and the 31 joints of CMU's "
    "subject 35 walking (BVH, frame 21, right foot forward), each bone drawn from its joint towards its child",
)
def rig_skeletons(fox_time: float = 0.3, mocap_frame: int = 21):
    """The Fox (left) and the CMU motion capture skeleton (right), posed by their animations.

    Parameters
    ----------
    fox_time : float
        Seconds into the Fox's ``Walk``.
    mocap_frame : int
        Frame of the CMU walk (``skinlab.models.sample("cmu_walk")``; 0 is its T-pose).

    Returns
    -------
    matplotlib.figure.Figure
    """
    rig = sample("fox")
    fox = rig.skeleton.copy()
    rig.animations["Walk"].apply(fox, fox_time, loop=False)
    clip = sample("cmu_walk")
    mocap, motion = clip.skeleton.copy(), clip.animation
    motion.apply(mocap, float(motion.times[min(mocap_frame, motion.n_keys - 1)]), loop=False)
    fig, axes = new_figure(1, 2, width=8.0, height=4.2, projection="3d")
    _draw_skeleton(axes[0], fox.forward_kinematics(), PALETTE["c1"], "Fox (glTF)")
    _draw_skeleton(axes[1], mocap.forward_kinematics(), PALETTE["c2"], "CMU 35_01 walk (BVH)")
    return fig


def path_camera(
    renderer, skeleton: Skeleton, animation: SkeletonAnimation, times, azimuth: float = 70.0, elevation: float = 8.0
) -> Camera:
    """A camera that keeps a skeleton moving across the scene (a retargeted walk) in view.

    It frames the box of every joint over all of ``times``, widened by a tenth of the
    skeleton's height on each side for the flesh around the bones.

    Parameters
    ----------
    renderer : Renderer
        The renderer the frames are drawn with (its width / height is the aspect).
    skeleton : Skeleton
        The animated skeleton in its rest pose (not modified; a copy is posed).
    animation : SkeletonAnimation
        With the skeleton's bone names, translations included.
    times : array_like, shape (n,)
        Seconds, played without looping.
    azimuth, elevation : float
        Degrees, as in :class:`~skinlab.render.camera.Camera`; the default 70 looks at the
        humanoid's left side, across a walk along +Z.

    Returns
    -------
    Camera
    """
    check_instance(skeleton, "skeleton", Skeleton)
    check_instance(animation, "animation", SkeletonAnimation)
    times = as_float_array(times, "times").reshape(-1)
    if len(times) == 0:
        raise ValueError("times: expected at least one time")
    posed = skeleton.copy()
    points = []
    for t in times:
        animation.apply(posed, float(t), loop=False)
        pose = posed.forward_kinematics()
        points += [pose.heads, pose.tails]
    points = np.concatenate(points)
    lower, upper = points.min(axis=0), points.max(axis=0)
    flesh = 0.1 * float(upper[1] - lower[1])
    aspect = renderer.width / renderer.height
    return Camera.frame(lower - flesh, upper + flesh, azimuth=azimuth, elevation=elevation, aspect=aspect)


# -------------------------------------------------------------------------------- exercises
def _joint_matrix_reference(global_matrix, inverse_bind):
    """glTF's joint matrix: the joint's world matrix after its inverse bind matrix.

    Parameters
    ----------
    global_matrix : numpy.ndarray, shape (4, 4)
        The joint's world transform in the current pose (column vectors).
    inverse_bind : numpy.ndarray, shape (4, 4)
        The inverse of the joint's world transform at binding time.

    Returns
    -------
    numpy.ndarray, shape (4, 4)
        ``global_matrix @ inverse_bind``: rest space to joint space to the posed world.
    """
    return np.asarray(global_matrix) @ np.asarray(inverse_bind)


def _decode_accessor_reference(data, byte_offset, count, component_type, width, byte_stride):
    """The ``count`` elements of a glTF accessor, read from the bytes of its buffer view.

    Parameters
    ----------
    data : bytes
        The buffer view's bytes.
    byte_offset : int
        The accessor's ``byteOffset`` into the view.
    count : int
        Number of elements.
    component_type : int
        5120 (int8), 5121 (uint8), 5122 (int16), 5123 (uint16), 5125 (uint32) or 5126 (float32),
        little-endian.
    width : int
        Components per element (1 SCALAR, 2 VEC2, 3 VEC3, 4 VEC4, 16 MAT4).
    byte_stride : int
        Bytes from one element's start to the next (0: tightly packed).

    Returns
    -------
    numpy.ndarray, shape (count, width), float64
    """
    dtype = np.dtype(_DTYPES[component_type])
    stride = byte_stride or dtype.itemsize * width
    rows = [np.frombuffer(data, dtype, width, byte_offset + k * stride) for k in range(count)]
    return np.array(rows, dtype=np.float64).reshape(count, width)


def _random_rigid(rng) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = quat.to_matrix(rng.normal(size=4))
    m[:3, 3] = rng.normal(size=3)
    return m


@exercise(
    "joint_matrix",
    "10",
    "glTF's joint matrix from a joint's world matrix and its inverse bind",
    _joint_matrix_reference,
)
def check_joint_matrix(joint_matrix, n_cases: int = 12, seed: int = 91, verbose: bool = True) -> bool:
    """Check ``joint_matrix(global_matrix, inverse_bind) -> (4, 4)``.

    Parameters
    ----------
    joint_matrix : callable
        Your function: two 4x4 matrices in, the 4x4 joint matrix out.
    n_cases : int
        Number of cases (the first is fixed).
    seed : int
        Seed of the random cases.
    verbose : bool
        Print the verdict.

    Returns
    -------
    bool
    """
    turned = np.eye(4)
    turned[:3, :3] = quat.to_matrix(quat.from_axis_angle([0, 0, 1], np.pi / 2))
    moved = np.eye(4)
    moved[:3, 3] = [0.0, -1.0, 0.0]
    cases = make_cases(n_cases, seed, [(turned, moved)], lambda rng: (_random_rigid(rng), _random_rigid(rng)))

    def swapped(args, expected, got):
        global_matrix, inverse_bind = args
        if agree(got, inverse_bind @ global_matrix):
            return "the inverse bind matrix acts first: global_matrix @ inverse_bind, not the other way round"
        return None

    def inverted(args, expected, got):
        global_matrix, inverse_bind = args
        if agree(got, global_matrix @ np.linalg.inv(inverse_bind)):
            return "inverse_bind is already the inverse of the bind matrix: use it as it is"
        return None

    return run(
        "joint_matrix",
        joint_matrix,
        cases,
        _joint_matrix_reference,
        ("global_matrix", "inverse_bind"),
        (swapped, inverted),
        verbose,
    )


@exercise("decode_accessor", "10", "one glTF accessor decoded from its buffer view's bytes", _decode_accessor_reference)
def check_decode_accessor(decode_accessor, n_cases: int = 12, seed: int = 92, verbose: bool = True) -> bool:
    """Check ``decode_accessor(data, byte_offset, count, component_type, width, byte_stride)``.

    Parameters
    ----------
    decode_accessor : callable
        Your function; returns an array of shape (count, width).
    n_cases : int
        Number of cases (the first two are fixed: packed float VEC3, interleaved uint16 VEC4).
    seed : int
        Seed of the random cases.
    verbose : bool
        Print the verdict.

    Returns
    -------
    bool
    """
    packed = np.arange(12, dtype="<f4").tobytes()
    interleaved = np.zeros((3, 6), dtype="<u2")
    interleaved[:, 2:] = [[0, 1, 2, 3], [4, 5, 6, 7], [8, 9, 10, 11]]
    fixed = [(packed, 0, 4, 5126, 3, 0), (interleaved.tobytes(), 4, 3, 5123, 4, 12)]

    def random_case(rng):
        component = int(rng.choice(list(_DTYPES)))
        dtype = np.dtype(_DTYPES[component])
        width = int(rng.choice([1, 2, 3, 4]))
        size = dtype.itemsize * width
        stride = 0 if rng.uniform() < 0.5 else size + 4 * int(rng.integers(1, 3))
        count = int(rng.integers(1, 6))
        offset = 4 * int(rng.integers(0, 3))
        data = bytearray(rng.integers(0, 256, size=offset + count * (stride or size) + 8, dtype=np.uint8).tobytes())
        for k in range(count):  # finite values where the elements are; padding stays random
            if component == 5126:
                values = rng.normal(scale=10.0, size=width).astype(dtype)
            else:
                values = rng.integers(np.iinfo(dtype).min, np.iinfo(dtype).max, size=width, endpoint=True).astype(dtype)
            start = offset + k * (stride or size)
            data[start : start + size] = values.tobytes()
        return bytes(data), offset, count, component, width, stride

    cases = make_cases(n_cases, seed, fixed, random_case)

    def no_stride(args, expected, got):
        data, offset, count, component, width, stride = args
        if stride and agree(got, _decode_accessor_reference(data, offset, count, component, width, 0)):
            return "byte_stride is the distance between elements' starts: element k is at byte_offset + k * byte_stride"
        return None

    return run(
        "decode_accessor",
        decode_accessor,
        cases,
        _decode_accessor_reference,
        ("data", "byte_offset", "count", "component_type", "width", "byte_stride"),
        (no_stride,),
        verbose,
    )
