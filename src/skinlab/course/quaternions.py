"""Notebook 02, quaternions: a bone rotated in 3D, the half angle, the double cover, slerp on
the unit sphere of R^4, Euler angles and gimbal lock, the float32 drift experiment and its cost.

Figures ``quaternion_rotation_3d``, ``quaternion_drift``, ``sandwich_half_angle``,
``double_cover``, ``slerp_stereographic`` and ``gimbal_lock``; the belt-trick animation
:func:`belt_trick_frames`; :func:`gimbal_view`, the figure of
:class:`skinlab.ui.EulerQuaternionPanel`; experiments :func:`rotation_drift` and
:func:`renormalization_cost`; exercises ``quaternion_product`` and ``rotate_vector``, and the derivation step
``rotation_angle``.
"""

from __future__ import annotations

import math
import timeit
from dataclasses import dataclass

import numpy as np
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from skinlab.core import _kernels as kernels
from skinlab.core import quaternion as quat
from skinlab.core._io import warn_deprecated
from skinlab.core.validation import check_int, check_real
from skinlab.course._checking import agree, exercise, make_cases, random_unit_quaternion, run
from skinlab.course._style import PALETTE, axes_3d, figure, new_figure


def _bone_solid(length: float = 1.0, width: float = 0.14):
    """Octahedral "bone" along +y like a modelling program draws it: (6, 3) corners, 8 faces."""
    w = width * length
    corners = np.array(
        [
            [0, 0, 0],
            [w, 0.2 * length, 0],
            [0, 0.2 * length, w],
            [-w, 0.2 * length, 0],
            [0, 0.2 * length, -w],
            [0, length, 0],
        ],
        dtype=np.float64,
    )
    faces = [(0, 1, 2), (0, 2, 3), (0, 3, 4), (0, 4, 1), (5, 2, 1), (5, 3, 2), (5, 4, 3), (5, 1, 4)]
    return corners, faces


@figure(
    "quaternion_rotation_3d", "A bone rotated by the unit quaternion q = (cos θ/2, sin θ/2 · axis) with v' = q v q*"
)
def quaternion_rotation_3d(axis=(1.0, -0.5, 1.0), angle=math.radians(80)) -> Figure:
    """A bone-shaped solid rotated about ``axis`` by ``angle`` with :func:`skinlab.quaternion.rotate`.

    The faces on the bone's +x side are orange and on its -x side blue, so a twist about the
    bone's own axis is visible. The rest pose is drawn grey, the rotation axis dashed.

    Parameters
    ----------
    axis : array_like, shape (3,)
        Rotation axis ``(x, y, z)``, any non-zero length.
    angle : float
        Angle in radians (right-hand rule about ``axis``).

    Returns
    -------
    matplotlib.figure.Figure
        One 3D axes labelled x, y, z; the title shows ``q`` as ``(s, x, y, z)``.
    """
    angle = check_real(angle, "angle")
    q = quat.from_axis_angle(axis, angle)
    unit_axis = quat.normalize(np.concatenate([[0.0], np.asarray(axis, dtype=np.float64)]))[1:]
    corners, faces = _bone_solid()
    rotated = quat.rotate(corners, q)
    side_colours = [PALETTE["c2"], PALETTE["c1"], PALETTE["c1"], PALETTE["c2"]] * 2
    fig, ax = new_figure(width=5.6, height=5.4, projection="3d")
    axes_3d(ax, 1.1)
    for name, direction in zip("xyz", np.eye(3)):
        ax.plot(*np.stack([np.zeros(3), 0.9 * direction]).T, color=PALETTE[name], lw=1.2)
        ax.text(*(0.98 * direction), name, color=PALETTE[name])
    ax.add_collection3d(
        Poly3DCollection(
            [corners[list(f)] for f in faces],
            facecolors=PALETTE["light"],
            edgecolors=PALETTE["muted"],
            alpha=0.35,
            linewidths=0.6,
        )
    )
    ax.add_collection3d(
        Poly3DCollection(
            [rotated[list(f)] for f in faces],
            facecolors=side_colours,
            edgecolors=PALETTE["joint"],
            alpha=0.9,
            linewidths=0.6,
        )
    )
    ax.plot(*np.stack([-1.05 * unit_axis, 1.05 * unit_axis]).T, ls="--", color=PALETTE["axis"], lw=1.8)
    ax.text(*(1.08 * unit_axis), "axis", color=PALETTE["axis"])
    s, x, y, z = q
    ax.set_title(f"θ = {math.degrees(angle):.0f}°   q = ({s:.3f}, {x:.3f}, {y:.3f}, {z:.3f})")
    return fig


DRIFT_METHODS = ("quaternion", "quaternion + normalize", "matrix", "matrix + Gram-Schmidt")


class _MethodErrors(dict):
    """Method -> errors, where the old spelling of ``"quaternion + normalize"`` still reads for one
    release (with a ``DeprecationWarning``)."""

    def __missing__(self, key):
        if key == "quaternion + normalise":
            warn_deprecated(f"the key {key!r}", repr(DRIFT_METHODS[1]))
            return self[DRIFT_METHODS[1]]
        raise KeyError(key)


@dataclass(frozen=True, eq=False)
class DriftResult:
    """Result of :func:`rotation_drift`; every array has shape (n_samples,), one value per sampled N.

    Attributes
    ----------
    steps : numpy.ndarray of int, shape (n_samples,)
        Number of composed rotations N at each sample.
    norm_error : dict
        Quaternion methods -> mean ``| |q| - 1 |``.
    orthogonality_error : dict
        Matrix methods -> mean Frobenius norm ``||R^T R - I||``.
    length_error : dict
        All of :data:`DRIFT_METHODS` -> mean ``| |rotated (0, 1, 0)| - 1 |``: how much a unit
        bone is stretched or shrunk (``q v q*`` scales by ``|q|^2``).
    direction_error : dict
        All methods -> mean angle in radians between the rotated bone direction and the exact
        (float64) one. Renormalizing does not remove this error; it only stops the stretching.
    dtype : numpy.dtype
        Precision of the composition (float32, like the thesis and the GPU).
    n_trials : int
        Independent random sequences averaged.
    """

    steps: np.ndarray
    norm_error: dict
    orthogonality_error: dict
    length_error: dict
    direction_error: dict
    dtype: np.dtype
    n_trials: int

    def final(self) -> dict:
        """The values after the last step: method -> {metric: value}."""
        out = {}
        for method in DRIFT_METHODS:
            row = {
                "length_error": float(self.length_error[method][-1]),
                "direction_error": float(self.direction_error[method][-1]),
            }
            if method in self.norm_error:
                row["norm_error"] = float(self.norm_error[method][-1])
            else:
                row["orthogonality_error"] = float(self.orthogonality_error[method][-1])
            out[method] = row
        return out


def _multiply_keep_dtype(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Hamilton product in the vector form (thesis eq. 3) computed in the inputs' own dtype.

    :func:`skinlab.quaternion.multiply` works in float64; the experiment needs float32 arithmetic.
    """
    s1, v1 = p[..., :1], p[..., 1:]
    s2, v2 = q[..., :1], q[..., 1:]
    scalar = s1 * s2 - np.sum(v1 * v2, axis=-1, keepdims=True)
    return np.concatenate([scalar, s1 * v2 + s2 * v1 + np.cross(v1, v2)], axis=-1)


def _normalize_keep_dtype(q: np.ndarray) -> np.ndarray:
    return q / np.sqrt(np.sum(q * q, axis=-1, keepdims=True))


def _gram_schmidt(R: np.ndarray) -> np.ndarray:
    """Re-orthonormalize the columns of ``R`` (..., 3, 3) by classical Gram-Schmidt, in R's dtype."""
    c0 = R[..., :, 0]
    c0 = c0 / np.sqrt(np.sum(c0 * c0, axis=-1, keepdims=True))
    c1 = R[..., :, 1]
    c1 = c1 - np.sum(c0 * c1, axis=-1, keepdims=True) * c0
    c1 = c1 / np.sqrt(np.sum(c1 * c1, axis=-1, keepdims=True))
    c2 = R[..., :, 2]
    c2 = c2 - np.sum(c0 * c2, axis=-1, keepdims=True) * c0 - np.sum(c1 * c2, axis=-1, keepdims=True) * c1
    c2 = c2 / np.sqrt(np.sum(c2 * c2, axis=-1, keepdims=True))
    return np.stack([c0, c1, c2], axis=-1)


def _angle_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    cross = np.linalg.norm(np.cross(a, b), axis=-1)
    return np.arctan2(cross, np.sum(a * b, axis=-1))


_UP = np.array([0.0, 1.0, 0.0])
"""The unit bone whose rotated length and direction :func:`rotation_drift` measures."""


def _empty_errors(n_samples: int):
    """The error tables of :func:`rotation_drift`, ``n_samples`` values per method: the length and
    direction errors of every method (``{"length": ..., "direction": ...}``), the quaternions'
    norm errors and the matrices' orthogonality errors."""
    metrics = {name: _MethodErrors((m, np.empty(n_samples)) for m in DRIFT_METHODS) for name in ("length", "direction")}
    norm_error = _MethodErrors((m, np.empty(n_samples)) for m in DRIFT_METHODS[:2])
    orthogonality_error = {m: np.empty(n_samples) for m in DRIFT_METHODS[2:]}
    return metrics, norm_error, orthogonality_error


def _record_quaternion_errors(k: int, metrics: dict, norm_error, method: str, q, exact_direction) -> None:
    """Sample ``k`` of a quaternion method: mean ``| |q| - 1 |``, ``| |q|^2 - 1 |`` (how much
    ``q v q*`` stretches the bone) and the angle of ``q (0, 1, 0) q*`` from ``exact_direction``."""
    q64 = q.astype(np.float64)
    squared = np.sum(q64 * q64, axis=-1)
    norm_error[k] = np.mean(np.abs(np.sqrt(squared) - 1.0))
    metrics["length"][method][k] = np.mean(np.abs(squared - 1.0))
    metrics["direction"][method][k] = np.mean(_angle_between(quat.rotate(_UP, q64), exact_direction))


def _record_matrix_errors(k: int, metrics: dict, orthogonality_error, method: str, R, exact_direction) -> None:
    """Sample ``k`` of a matrix method: mean ``||R^T R - I||``, the stretch of ``R (0, 1, 0)``
    (its second column) and its angle from ``exact_direction``."""
    R64 = R.astype(np.float64)
    gram = np.swapaxes(R64, -1, -2) @ R64 - np.eye(3)
    orthogonality_error[k] = np.mean(np.linalg.norm(gram, axis=(-2, -1)))
    bone = R64[..., :, 1]
    metrics["length"][method][k] = np.mean(np.abs(np.linalg.norm(bone, axis=-1) - 1.0))
    metrics["direction"][method][k] = np.mean(_angle_between(bone, exact_direction))


def rotation_drift(
    n_steps: int = 10_000,
    step_angle: float = 0.05,
    n_trials: int = 16,
    seed: int = 0,
    n_samples: int = 120,
    dtype=np.float32,
) -> DriftResult:
    """Measure rounding drift when many small rotations are composed, as quaternions and as matrices.

    Each trial draws ``n_steps`` random rotations by 0.5 to 1.5 times ``step_angle`` about random
    axes and
    composes them one after another (``q = q dq`` and ``R = R dR``, like a long bone chain or
    many animation frames) in ``dtype`` arithmetic, four ways: quaternions as they come,
    quaternions normalized after every product, matrices as they come, and matrices
    re-orthonormalized by Gram-Schmidt after every product. A float64 quaternion composition is
    the exact reference.

    Parameters
    ----------
    n_steps : int
        Rotations composed per trial (N).
    step_angle : float
        Typical angle of each small rotation in radians.
    n_trials : int
        Independent random sequences, run side by side and averaged.
    seed : int
        Seed of the random axes.
    n_samples : int
        Number of log-spaced values of N at which errors are recorded.
    dtype : numpy dtype
        Arithmetic precision; ``numpy.float32`` like the thesis (GLfloat) and the GPU.

    Returns
    -------
    DriftResult
    """
    n_steps = check_int(n_steps, "n_steps", 1, 10_000_000)
    n_trials = check_int(n_trials, "n_trials", 1, 10_000)
    n_samples = check_int(n_samples, "n_samples", 1, 100_000)
    step_angle = check_real(step_angle, "step_angle")
    dtype = np.dtype(dtype)
    if dtype.kind != "f":
        raise ValueError(f"dtype: expected a floating point dtype, got {dtype}")
    rng = np.random.default_rng(seed)
    samples = np.unique(np.geomspace(1, n_steps, num=min(n_samples, n_steps)).astype(int))
    sample_index = {int(n): k for k, n in enumerate(samples)}

    q_raw = np.tile(quat.identity(), (n_trials, 1)).astype(dtype)
    q_fixed = q_raw.copy()
    R_raw = np.tile(np.eye(3), (n_trials, 1, 1)).astype(dtype)
    R_fixed = R_raw.copy()
    q_exact = np.tile(quat.identity(), (n_trials, 1))
    metrics, norm_error, orthogonality_error = _empty_errors(len(samples))

    all_dq64 = quat.from_axis_angle(
        rng.normal(size=(n_steps, n_trials, 3)), step_angle * rng.uniform(0.5, 1.5, size=(n_steps, n_trials))
    )
    all_dq = all_dq64.astype(dtype)
    all_dR = quat.to_matrix(all_dq64).astype(dtype)
    for step in range(1, n_steps + 1):
        dq, dR = all_dq[step - 1], all_dR[step - 1]
        q_raw = _multiply_keep_dtype(q_raw, dq)
        q_fixed = _normalize_keep_dtype(_multiply_keep_dtype(q_fixed, dq))
        R_raw = R_raw @ dR
        R_fixed = _gram_schmidt(R_fixed @ dR)
        q_exact = _normalize_keep_dtype(_multiply_keep_dtype(q_exact, all_dq64[step - 1]))
        k = sample_index.get(step)
        if k is None:
            continue
        exact_direction = quat.rotate(_UP, q_exact)
        for method, q in (("quaternion", q_raw), ("quaternion + normalize", q_fixed)):
            _record_quaternion_errors(k, metrics, norm_error[method], method, q, exact_direction)
        for method, R in (("matrix", R_raw), ("matrix + Gram-Schmidt", R_fixed)):
            _record_matrix_errors(k, metrics, orthogonality_error[method], method, R, exact_direction)
    return DriftResult(
        samples, norm_error, orthogonality_error, metrics["length"], metrics["direction"], dtype, n_trials
    )


_FLOOR = 1e-10


def _log_plot(ax, steps, values, label, color, ls="-") -> None:
    ax.loglog(steps, np.maximum(values, _FLOOR), label=label, color=color, ls=ls)


@figure("quaternion_drift", "Rounding drift of N composed float32 rotations: renormalizing a quaternion is enough")
def quaternion_drift(result: DriftResult | None = None, **experiment) -> Figure:
    """Plot :func:`rotation_drift`: norm, orthogonality, bone length and direction errors against N.

    Parameters
    ----------
    result : DriftResult, optional
        A finished experiment; if omitted, ``rotation_drift(**experiment)`` is run.
    **experiment
        Keyword arguments of :func:`rotation_drift` (only without ``result``).

    Returns
    -------
    matplotlib.figure.Figure
        2 x 2 log-log axes. Values below 1e-10 (exactly representable results) are drawn at 1e-10.
    """
    if result is None:
        result = rotation_drift(**experiment)
    elif experiment:
        raise TypeError("quaternion_drift: pass either a result or experiment arguments, not both")
    if not isinstance(result, DriftResult):
        raise TypeError(f"result: expected a DriftResult from rotation_drift(), got {type(result).__name__}")
    colours = dict(
        zip(
            DRIFT_METHODS,
            (PALETTE["quaternion"], PALETTE["quaternion_fixed"], PALETTE["matrix"], PALETTE["matrix_fixed"]),
        )
    )
    styles = dict(zip(DRIFT_METHODS, ("-", "--", "-", "--")))
    fig, axes = new_figure(2, 2, width=10.0, height=7.2)
    n = result.steps
    for method, values in result.norm_error.items():
        _log_plot(axes[0, 0], n, values, method, colours[method], styles[method])
    axes[0, 0].set_title("quaternion: | |q| − 1 |")
    axes[0, 0].set_ylabel("norm error")
    for method, values in result.orthogonality_error.items():
        _log_plot(axes[0, 1], n, values, method, colours[method], styles[method])
    axes[0, 1].set_title("matrix: ‖RᵀR − I‖")
    axes[0, 1].set_ylabel("orthogonality error")
    for method in DRIFT_METHODS:
        _log_plot(axes[1, 0], n, result.length_error[method], method, colours[method], styles[method])
        _log_plot(axes[1, 1], n, result.direction_error[method], method, colours[method], styles[method])
    axes[1, 0].set_title("bone stretch: | |rotated (0, 1, 0)| − 1 |")
    axes[1, 0].set_ylabel("relative length error")
    axes[1, 1].set_title("bone direction error vs float64 (not fixed by renormalizing)")
    axes[1, 1].set_ylabel("angle error (rad)")
    eps = float(np.finfo(result.dtype).eps)
    for ax in axes.ravel():
        ax.set_xlabel(f"N composed rotations ({result.dtype.name}, mean of {result.n_trials})")
        ax.axhline(eps, color=PALETTE["muted"], lw=0.8, ls=":", label=f"{result.dtype.name} ε = {eps:.1e}")
        ax.legend(loc="upper left")
    return fig


@dataclass(frozen=True)
class CostReport:
    """What each representation costs per bone; see :func:`renormalization_cost`.

    Attributes
    ----------
    floats : dict
        ``{"quaternion": 4, "matrix": 9}`` numbers stored and uploaded per bone per frame.
    flops : dict
        Arithmetic operations of one renormalization (quaternion: normalize, 4 squares,
        3 additions, 1 square root, 4 divisions; matrix: classical Gram-Schmidt of 3 columns).
    seconds : dict
        Measured time per rotation of the numpy float32 renormalization (best of the repeats).
    n_rotations : int
        Rotations per timed batch.
    """

    floats: dict
    flops: dict
    seconds: dict
    n_rotations: int

    def __str__(self) -> str:
        lines = [f"{'':12}{'floats/bone':>12}{'bytes/bone':>12}{'flops to fix':>14}{'ns to fix':>11}"]
        for name in ("quaternion", "matrix"):
            lines.append(
                f"{name:12}{self.floats[name]:>12}{4 * self.floats[name]:>12}{self.flops[name]:>14}"
                f"{1e9 * self.seconds[name]:>11.1f}"
            )
        ratio = self.seconds["matrix"] / self.seconds["quaternion"]
        lines.append(f"(numpy float32, batches of {self.n_rotations}; Gram-Schmidt took {ratio:.1f}x as long)")
        return "\n".join(lines)


_NORMALIZE_FLOPS = 4 + 3 + 1 + 4


_GRAM_SCHMIDT_FLOPS = 9 + (5 + 6 + 9) + (2 * (5 + 6) + 9)


def renormalization_cost(n_rotations: int = 100_000, repeats: int = 5, seed: int = 0) -> CostReport:
    """Storage and time of fixing drift: normalize a quaternion vs Gram-Schmidt a 3x3 matrix.

    Parameters
    ----------
    n_rotations : int
        Batch size for the timing (numpy, float32).
    repeats : int
        Timing repeats; the best is reported.
    seed : int
        Seed of the random rotations.

    Returns
    -------
    CostReport
        ``print(report)`` shows a table.
    """
    n_rotations = check_int(n_rotations, "n_rotations", 1, 10_000_000)
    repeats = check_int(repeats, "repeats", 1, 1000)
    rng = np.random.default_rng(seed)
    q = quat.normalize(rng.normal(size=(n_rotations, 4)))
    noise = 1e-4 * rng.normal(size=(n_rotations, 4))
    q32 = (q + noise).astype(np.float32)
    R32 = (quat.to_matrix(q) + 1e-4 * rng.normal(size=(n_rotations, 3, 3))).astype(np.float32)
    timer_q = timeit.Timer(lambda: _normalize_keep_dtype(q32))
    timer_R = timeit.Timer(lambda: _gram_schmidt(R32))
    seconds = {
        "quaternion": min(timer_q.repeat(repeats, 1)) / n_rotations,
        "matrix": min(timer_R.repeat(repeats, 1)) / n_rotations,
    }
    return CostReport(
        {"quaternion": 4, "matrix": 9},
        {"quaternion": _NORMALIZE_FLOPS, "matrix": _GRAM_SCHMIDT_FLOPS},
        seconds,
        n_rotations,
    )


def renormalisation_cost(n_rotations: int = 100_000, repeats: int = 5, seed: int = 0) -> CostReport:
    """Deprecated spelling of :func:`renormalization_cost` (goes in the next release).

    Returns
    -------
    CostReport
        ``renormalization_cost(n_rotations, repeats, seed)``, after a ``DeprecationWarning``.
    """
    warn_deprecated("renormalisation_cost", "renormalization_cost")
    return renormalization_cost(n_rotations, repeats, seed)


_ROTATIONS = (quat.rotate, kernels.rotate, quat.to_matrix, kernels.to_matrix)
"""The package functions that rotate a vector for a student (Exercise 2.2 allows the product, ``quat.multiply``)."""


def _quaternion_product_reference(p, q):
    """Thesis eq. 3: ``(s1, v1)(s2, v2) = (s1 s2 − v1·v2, s1 v2 + s2 v1 + v1 × v2)``."""
    s1, v1 = p[0], p[1:]
    s2, v2 = q[0], q[1:]
    return np.concatenate([[s1 * s2 - v1 @ v2], s1 * v2 + s2 * v1 + np.cross(v1, v2)])


def _rotate_vector_reference(p, q):
    """Thesis eq. 4: the vector part of ``q (0, p) q*``."""
    w = _quaternion_product_reference(
        _quaternion_product_reference(q, np.concatenate([[0.0], p])), q * np.array([1.0, -1.0, -1.0, -1.0])
    )
    return w[1:]


@exercise(
    "quaternion_product",
    "02",
    "the Hamilton product p q in the vector form (eq. 3)",
    _quaternion_product_reference,
    forbidden=(quat.multiply, quat.multiply_vector_form),
)
def check_quaternion_product(quaternion_product, n_cases: int = 25, seed: int = 3, verbose: bool = True) -> bool:
    """Check ``quaternion_product(p, q) -> (4,)``, the Hamilton product ``p q`` (w-first).

    Parameters
    ----------
    quaternion_product : callable
        Your function: two arrays ``(s, x, y, z)`` of shape (4,) in, shape (4,) out.
    n_cases, seed, verbose
        As in :func:`check_complex_product`.

    Returns
    -------
    bool
    """
    unit = np.eye(4)
    fixed = [(unit[1], unit[2]), (unit[2], unit[1]), (unit[0], unit[3])]
    cases = make_cases(n_cases, seed, fixed, lambda rng: (rng.normal(size=4), rng.normal(size=4)))

    def reversed_order(args, expected, got):
        p, q = args
        if agree(got, _quaternion_product_reference(q, p)):
            return "you computed q p instead of p q: the cross product v1 × v2 changes sign when the order flips"
        return None

    def no_cross(args, expected, got):
        p, q = args
        if agree(got[1:], p[0] * q[1:] + q[0] * p[1:]):
            return "the vector part needs the cross product term v1 × v2 too"
        return None

    def dot_sign(args, expected, got):
        p, q = args
        if agree(got[0], p[0] * q[0] + p[1:] @ q[1:]):
            return "the scalar part is s1 s2 − v1·v2 (minus: i² = j² = k² = −1)"
        return None

    return run(
        "quaternion_product",
        quaternion_product,
        cases,
        _quaternion_product_reference,
        ("p", "q"),
        (reversed_order, no_cross, dot_sign),
        verbose,
    )


@exercise(
    "rotate_vector",
    "02",
    "rotate a 3-vector by a unit quaternion with q (0, p) q* (eq. 4)",
    _rotate_vector_reference,
    forbidden=_ROTATIONS,
    allowed=("skinlab.core.quaternion.multiply", "skinlab.core.quaternion.conjugate"),
)
def check_rotate_vector(rotate_vector, n_cases: int = 25, seed: int = 4, verbose: bool = True) -> bool:
    """Check ``rotate_vector(p, q) -> (3,)``: the vector part of ``q (0, p) q*``.

    The notebook writes the rotated vector **p** (``v`` is a quaternion's vector part).
    ``quat.multiply`` and ``quat.conjugate`` are allowed, as the exercise's text says.

    Parameters
    ----------
    rotate_vector : callable
        Your function: ``p`` of shape (3,) and a unit quaternion ``q`` (4,) in, shape (3,) out.
    n_cases, seed, verbose
        As in :func:`check_complex_product`.

    Returns
    -------
    bool
    """
    fixed = [
        (np.array([1.0, 0.0, 0.0]), quat.from_axis_angle((0, 0, 1), np.pi / 2)),
        (np.array([0.0, 1.0, 0.0]), quat.from_axis_angle((1, 0, 0), np.pi / 3)),
    ]
    cases = make_cases(n_cases, seed, fixed, lambda rng: (rng.normal(size=3), random_unit_quaternion(rng)))

    def inverse(args, expected, got):
        p, q = args
        if agree(got, _rotate_vector_reference(p, q * np.array([1.0, -1.0, -1.0, -1.0]))):
            return "you rotated the wrong way (q* p q is the inverse rotation); compute q (0, p) q*"
        return None

    def half(args, expected, got):
        p, q = args
        if agree(got, _quaternion_product_reference(q, np.concatenate([[0.0], p]))[1:]):
            return "q (0, p) is only half of it; multiply by the conjugate q* on the right as well"
        return None

    def unchanged_vector(args, expected, got):
        return "the vector came back unchanged" if agree(got, args[0]) else None

    return run(
        "rotate_vector",
        rotate_vector,
        cases,
        _rotate_vector_reference,
        ("p", "q"),
        (inverse, half, unchanged_vector),
        verbose,
    )


# ---------------------------------------------------------------- the half angle and the double cover
def _draw_bone(ax, q, faces_alpha: float = 0.9) -> None:
    """The bone solid of :func:`quaternion_rotation_3d` rotated by ``q`` (4,), +x faces orange."""
    corners, faces = _bone_solid()
    rotated = quat.rotate(corners, q)
    side_colours = [PALETTE["c2"], PALETTE["c1"], PALETTE["c1"], PALETTE["c2"]] * 2
    ax.add_collection3d(
        Poly3DCollection(
            [rotated[list(f)] for f in faces],
            facecolors=side_colours,
            edgecolors=PALETTE["joint"],
            alpha=faces_alpha,
            linewidths=0.6,
        )
    )


def sandwich_steps(angle: float = math.radians(90), axis=(0.0, 1.0, 0.0), v=(1.0, 0.0, 0.0)) -> dict:
    """The two halves of ``q (0, v) q*`` for ``v`` perpendicular to the axis: each turns it by half.

    Parameters
    ----------
    angle : float
        Rotation angle θ in radians.
    axis : array_like, shape (3,)
        Rotation axis ``n`` (normalized here).
    v : array_like, shape (3,)
        A vector; its part perpendicular to ``axis`` is used.

    Returns
    -------
    dict
        ``"q"`` (4,) ``(cos θ/2, sin θ/2 n)``; ``"v"`` (3,) the perpendicular vector;
        ``"left"`` (4,) ``q (0, v)``; ``"sandwich"`` (4,) ``q (0, v) q*``; ``"left_angle"`` and
        ``"sandwich_angle"`` (radians), how far the vector parts are turned from ``v`` about ``n``.
    """
    angle = check_real(angle, "angle")
    n = quat.normalize(np.concatenate([[0.0], np.asarray(axis, dtype=np.float64)]), "axis")[1:]
    v = np.asarray(v, dtype=np.float64)
    v = v - (v @ n) * n
    if np.linalg.norm(v) < 1e-12:
        raise ValueError("v: must not be parallel to axis")
    q = quat.from_axis_angle(n, angle)
    left = quat.multiply(q, np.concatenate([[0.0], v]))
    sandwich = quat.multiply(left, quat.conjugate(q))

    def turned(u):
        return float(np.arctan2(np.cross(v, u) @ n, v @ u))

    return {
        "q": q,
        "v": v,
        "left": left,
        "sandwich": sandwich,
        "left_angle": turned(left[1:]),
        "sandwich_angle": turned(sandwich[1:]),
    }


@figure("sandwich_half_angle", "Why q = (cos θ/2, sin θ/2 n): q (0, v) turns v by θ/2, the q* on the right by θ/2 more")
def sandwich_half_angle(angle=math.radians(120)) -> Figure:
    """Top view (down the axis ``n = y``) of ``v``, the vector part of ``q (0, v)`` and of ``q (0, v) q*``.

    Parameters
    ----------
    angle : float
        Rotation angle θ in radians.

    Returns
    -------
    matplotlib.figure.Figure
        One 2D axes in the z-x plane seen from +y; the title gives both turned angles.
    """
    steps = sandwich_steps(angle)
    fig, ax = new_figure(width=5.0, height=5.0)
    for vector, colour, label in (
        (steps["v"], PALETTE["muted"], "v"),
        (steps["left"][1:], PALETTE["c1"], "vector part of q (0, v)"),
        (steps["sandwich"][1:], PALETTE["c2"], "q (0, v) q*"),
    ):
        # seen from +y with x to the right, z points down the page
        x, z = vector[0], vector[2]
        ax.annotate("", (x, -z), (0, 0), arrowprops=dict(arrowstyle="-|>", color=colour, lw=2.2))
        ax.plot([], [], color=colour, lw=2.2, label=label)
    ax.text(0, 0, " n = y (towards you)", va="bottom", fontsize=9)
    ax.set_aspect("equal")
    ax.set_xlim(-1.3, 1.3)
    ax.set_ylim(-1.3, 1.3)
    ax.set_xlabel("x")
    ax.set_ylabel("−z")
    ax.legend(loc="lower left")
    ax.set_title(
        f"θ = {math.degrees(angle):.0f}°: q (0, v) turns v by {math.degrees(steps['left_angle']):.0f}°, "
        f"the sandwich by {math.degrees(steps['sandwich_angle']):.0f}°"
    )
    return fig


def belt_rotations(turn: float, untwist: float = 0.0, n_points: int = 25) -> np.ndarray:
    """Orientations along a belt from a fixed wall (s = 0) to a plate (s = 1), the plate turned by ``turn`` about y.

    With ``untwist = 0`` the belt point at ``s`` is turned by ``s * turn`` about the belt's axis
    ``y``: its quaternions ``(cos(s turn / 2), sin(s turn / 2) y)`` run along a great circle of
    the unit quaternions from 1 to ``q(turn)``. For a 720° turn that path is a closed loop
    (``q(720°) = 1``) and ``untwist`` in [0, 1] shrinks it, through smaller circles on the unit
    sphere that all start and end at 1, to the constant path: the belt untwists while both
    ends stay put (the plate's rotation stays the identity). For a 360° turn the path ends at
    ``-1``, so no deformation with fixed ends exists; ``untwist`` then only tips the axis of
    the half circle from 1 to -1 (through z): the twist moves but stays.

    Parameters
    ----------
    turn : float
        The plate's rotation angle, radians: ``2π`` (360°) or ``4π`` (720°) for ``untwist > 0``.
    untwist : float
        Fraction of the deformation, 0 (the plain twist) to 1.
    n_points : int
        Points along the belt.

    Returns
    -------
    numpy.ndarray, shape (n_points, 4)
        Unit quaternions, w-first, from the wall (row 0) to the plate (last row).
    """
    turn = check_real(turn, "turn")
    untwist = check_real(untwist, "untwist")
    n_points = check_int(n_points, "n_points", 2, 10_000)
    if not 0.0 <= untwist <= 1.0:
        raise ValueError(f"untwist: expected a fraction in [0, 1], got {untwist}")
    s = np.linspace(0.0, 1.0, n_points)[:, None]
    one, m, n = np.eye(4)[0], np.eye(4)[3], np.eye(4)[2]  # 1, the pure unit z, the belt axis y
    if untwist == 0.0:
        return quat.from_axis_angle(n[1:], s[:, 0] * turn)
    if math.isclose(turn, 4 * math.pi):
        rho = (1.0 - untwist) * math.pi / 2
        centre = math.cos(rho) * one + math.sin(rho) * m
        e1 = math.sin(rho) * one - math.cos(rho) * m
        circle = np.cos(2 * math.pi * s) * e1 + np.sin(2 * math.pi * s) * n
        return quat.normalize(math.cos(rho) * centre + math.sin(rho) * circle)
    if math.isclose(turn, 2 * math.pi):
        tip = untwist * math.pi / 2
        axis = math.cos(tip) * n + math.sin(tip) * m
        return np.cos(math.pi * s) * one + np.sin(math.pi * s) * axis
    raise ValueError(f"turn: the belt can be deformed only for 360° or 720° (2π or 4π), got {turn:.4g}")


def _draw_belt(ax, rotations: np.ndarray, width: float = 0.35) -> None:
    """A belt along y from 0 to 1: its cross-line at each point is that point's rotated x, patches between."""
    s = np.linspace(0.0, 1.0, len(rotations))
    centre = np.stack([np.zeros_like(s), s, np.zeros_like(s)], axis=1)
    across = 0.5 * width * quat.rotate(np.array([1.0, 0.0, 0.0]), rotations)
    left, right = centre - across, centre + across
    faces = [np.array([left[i], right[i], right[i + 1], left[i + 1]]) for i in range(len(s) - 1)]
    facing = quat.rotate(np.array([0.0, 0.0, 1.0]), rotations)[:-1, 2]
    colours = [PALETTE["c2"] if f >= 0 else PALETTE["c1"] for f in facing]
    ax.add_collection3d(Poly3DCollection(faces, facecolors=colours, edgecolors=PALETTE["joint"], linewidths=0.3))
    plate = np.array([[-1, 0, -1], [1, 0, -1], [1, 0, 1], [-1, 0, 1]], dtype=np.float64) * 0.3
    plate = quat.rotate(plate, rotations[-1]) + centre[-1]
    ax.add_collection3d(Poly3DCollection([plate], facecolors=PALETTE["light"], edgecolors=PALETTE["joint"]))
    wall = np.array([[-0.4, 0, -0.4], [0.4, 0, -0.4], [0.4, 0, 0.4], [-0.4, 0, 0.4]])
    ax.add_collection3d(Poly3DCollection([wall], facecolors=PALETTE["muted"], alpha=0.5))
    axes_3d(ax, 0.6, centre=(0.0, 0.5, 0.0))


def _belt_title(turn_degrees: float, rotations: np.ndarray) -> str:
    s, x, y, z = np.round(rotations[-1]) + 0.0
    return f"plate turned {turn_degrees:.0f}°\nplate q = ({s:.0f}, {x:.0f}, {y:.0f}, {z:.0f})"


@figure(
    "double_cover",
    "The double cover: q and −q are one rotation; a belt turned 360° stays twisted, one turned 720° untwists",
)
def double_cover(untwist: float = 0.5) -> Figure:
    """Left, ``q(φ) = (cos φ/2, sin φ/2 n)`` against the angle φ; right, belts turned 360° and 720°.

    Parameters
    ----------
    untwist : float
        How far both belts are deformed (see :func:`belt_rotations`), 0 to 1.

    Returns
    -------
    matplotlib.figure.Figure
        A 2D axes (the scalar part ``s`` and ``sin φ/2``, φ from 0 to 720°)
        and two 3D axes (the 360° and the 720° belt).
    """
    fig = Figure(figsize=(11.0, 4.2))
    ax = fig.add_subplot(1, 3, 1)
    phi = np.linspace(0.0, 720.0, 361)
    ax.plot(phi, np.cos(np.radians(phi) / 2), color=PALETTE["c1"], label="s = cos φ/2")
    ax.plot(phi, np.sin(np.radians(phi) / 2), color=PALETTE["c2"], label="sin φ/2, with v = sin φ/2 · n")
    for degrees, text in ((0, "q = 1"), (360, "q = −1\n(same rotation)"), (720, "q = 1")):
        ax.axvline(degrees, color=PALETTE["muted"], lw=0.8, ls=":")
        ax.annotate(text, (degrees, np.cos(np.radians(degrees) / 2)), textcoords="offset points", xytext=(4, 6))
    ax.set_xticks([0, 180, 360, 540, 720])
    ax.set_xlabel("rotation angle φ about n (°)")
    ax.set_ylim(-1.35, 1.35)
    ax.legend(loc="lower left")
    ax.set_title("one turn of the rotation, half a turn of q")
    for k, degrees in enumerate((360, 720)):
        ax3 = fig.add_subplot(1, 3, k + 2, projection="3d")
        ax3.view_init(elev=18, azim=35, vertical_axis="y")
        rotations = belt_rotations(math.radians(degrees), untwist)
        _draw_belt(ax3, rotations)
        ax3.set_title(_belt_title(degrees, rotations) + f", deformed {untwist:.0%}")
    return fig


def belt_trick_frames(n_frames: int = 48, width: float = 7.0, height: float = 3.8, dpi: int = 72) -> list:
    """Frames of the belt (plate) trick: both plates turn, then both belts are deformed with fixed ends.

    The first half of the frames turns the plates from 0 to 360° (left) and 720° (right);
    the second half runs :func:`belt_rotations`' ``untwist`` from 0 to 1 with the plates
    still: the 720° belt comes out flat, the 360° one keeps its twist.

    Parameters
    ----------
    n_frames : int
        Number of frames, at least 2.
    width, height : float
        Frame size in inches.
    dpi : int
        Pixels per inch.

    Returns
    -------
    list of numpy.ndarray, each shape (height * dpi, width * dpi, 4), uint8
        RGBA frames for :func:`skinlab.render.media.save_gif`.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    n_frames = check_int(n_frames, "n_frames", 2, 10_000)
    turning = n_frames // 2
    frames = []
    for k in range(n_frames):
        fig = Figure(figsize=(width, height), dpi=dpi)
        canvas = FigureCanvasAgg(fig)
        for column, degrees in enumerate((360, 720)):
            ax = fig.add_subplot(1, 2, column + 1, projection="3d")
            ax.view_init(elev=18, azim=35, vertical_axis="y")
            if k < turning:
                done = k / max(turning - 1, 1)
                rotations = belt_rotations(math.radians(degrees * done), 0.0)
                title = _belt_title(degrees * done, rotations)
            else:
                untwist = (k - turning) / max(n_frames - turning - 1, 1)
                rotations = belt_rotations(math.radians(degrees), untwist)
                title = _belt_title(degrees, rotations) + f"\nends fixed, belt moved {untwist:.0%}"
            _draw_belt(ax, rotations)
            ax.set_title(title, fontsize=9)
        canvas.draw()
        frames.append(np.asarray(canvas.buffer_rgba()).copy())
    return frames


# ---------------------------------------------------------------- slerp on the unit sphere of R^4
def stereographic(q) -> np.ndarray:
    """Stereographic projection of unit quaternions to 3D from the pole ``-1``: ``v / (1 + s)``.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Unit quaternions ``(s, x, y, z)`` (normalized here), not ``-1`` itself.

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        ``1`` goes to the origin, the 180° rotations (``s = 0``) to the unit sphere, ``-q`` to
        the inversion ``-p / |p|²`` of ``q``'s image ``p``; great circles go to circles or lines.
    """
    q = quat.normalize(q)
    return q[..., 1:] / (1.0 + q[..., :1])


@figure(
    "slerp_stereographic",
    "Slerp runs along a great circle of the unit quaternions (stereographic projection to 3D, from −1)",
)
def slerp_stereographic(q0=None, q1=None, n_steps: int = 9) -> Figure:
    """The slerp arc from ``q0`` to ``q1`` and the long way to ``-q1``, projected by :func:`stereographic`.

    Parameters
    ----------
    q0, q1 : array_like, shape (4,), optional
        Unit quaternions, w-first; default 100° about x and 120° about (0.3, 1, 0.5).
    n_steps : int
        Equal steps of t drawn as dots (slerp, evenly spaced in angle) and as rings (nlerp, the
        same arc at an uneven speed).

    Returns
    -------
    matplotlib.figure.Figure
        One 3D axes; the unit sphere drawn is the image of the 180° rotations.
    """
    q0 = quat.from_axis_angle((1.0, 0.0, 0.0), math.radians(100)) if q0 is None else quat.normalize(q0, "q0")
    q1 = quat.from_axis_angle((0.3, 1.0, 0.5), math.radians(120)) if q1 is None else quat.normalize(q1, "q1")
    n_steps = check_int(n_steps, "n_steps", 2, 1000)
    fig, ax = new_figure(width=6.4, height=6.0, projection="3d")
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 25), np.linspace(0, np.pi, 13))
    ax.plot_wireframe(
        np.cos(u) * np.sin(v), np.cos(v), np.sin(u) * np.sin(v), color=PALETTE["light"], lw=0.5, rstride=1, cstride=1
    )
    fine = np.linspace(0.0, 1.0, 200)
    arc = stereographic(quat.slerp(q0, q1, fine))
    ax.plot(*arc.T, color=PALETTE["c1"], lw=2.2, label="slerp q0 → q1 (the short way)")
    # the long way: the same great circle on to -q1, cut where it runs off towards the pole -1
    far = _great_arc(q0, -q1, fine)
    far = far[np.linalg.norm(far, axis=1) < 2.5]
    ax.plot(*far.T, color=PALETTE["c2"], lw=1.6, ls="--", label="q0 → −q1 (the long way, same rotations)")
    t = np.linspace(0.0, 1.0, n_steps)
    ax.scatter(*stereographic(quat.slerp(q0, q1, t)).T, color=PALETTE["c1"], s=22, label="slerp, equal t")
    ax.scatter(
        *stereographic(quat.nlerp(q0, q1, t)).T,
        facecolors="none",
        edgecolors=PALETTE["joint"],
        s=60,
        label="nlerp, equal t",
    )
    for q, name in ((q0, "q0"), (q1, "q1"), (-q1, "−q1"), (quat.identity(), "1 (identity)")):
        ax.scatter(*stereographic(q), color=PALETTE["joint"], s=8)
        ax.text(*stereographic(q), f" {name}", fontsize=10)
    axes_3d(ax, 1.6)
    ax.legend(loc="upper left", fontsize=8)
    return fig


def _great_arc(q0: np.ndarray, q1: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Stereographic image of the great-circle arc from ``q0`` to ``q1`` without the shortest-path flip."""
    omega = math.acos(float(np.clip(q0 @ q1, -1.0, 1.0)))
    points = (np.sin((1 - t) * omega)[:, None] * q0 + np.sin(t * omega)[:, None] * q1) / math.sin(omega)
    keep = points[:, 0] > -0.999
    return stereographic(points[keep])


# ---------------------------------------------------------------- Euler angles and gimbal lock
def gimbal_axes(yaw: float, pitch: float, roll: float) -> np.ndarray:
    """The world axes that the yaw, pitch and roll sliders turn about, at these Euler angles.

    For ``R = R_y(yaw) R_x(pitch) R_z(roll)`` (:func:`skinlab.quaternion.from_euler`), changing
    yaw turns about ``y``, pitch about ``R_y(yaw) x`` and roll about ``R_y(yaw) R_x(pitch) z``.

    Parameters
    ----------
    yaw, pitch, roll : float
        Radians.

    Returns
    -------
    numpy.ndarray, shape (3, 3)
        Rows: the unit yaw, pitch and roll axes ``(x, y, z)``. At ``pitch = ±90°`` the first
        and last rows are parallel: gimbal lock.
    """
    yaw, pitch = check_real(yaw, "yaw"), check_real(pitch, "pitch")
    check_real(roll, "roll")
    q_yaw = quat.from_euler(yaw, 0.0, 0.0)
    q_pitch = quat.from_euler(yaw, pitch, 0.0)
    return np.stack(
        [np.array([0.0, 1.0, 0.0]), quat.rotate([1.0, 0.0, 0.0], q_yaw), quat.rotate([0.0, 0.0, 1.0], q_pitch)]
    )


_GIMBAL_COLOURS = ("y", "x", "z")


def gimbal_view(rotation=None, euler=None) -> Figure:
    """A bone rotated by ``rotation``, and the three axes its Euler sliders turn about.

    The figure :class:`skinlab.ui.EulerQuaternionPanel` shows.

    Parameters
    ----------
    rotation : array_like, shape (4,), optional
        Unit quaternion, w-first; default ``from_euler(*euler)``.
    euler : array_like, shape (3,), optional
        ``(yaw, pitch, roll)`` in radians describing the same rotation; default
        :func:`skinlab.quaternion.to_euler` of ``rotation``.

    Returns
    -------
    matplotlib.figure.Figure
        One 3D axes; the title shows ``q`` and the Euler angles, and says when two axes
        coincide.
    """
    if rotation is None and euler is None:
        rotation = quat.identity()
    euler = quat.to_euler(rotation) if euler is None else np.asarray(euler, dtype=np.float64)
    rotation = quat.from_euler(*euler) if rotation is None else quat.normalize(rotation, "rotation")
    fig, ax = new_figure(width=5.0, height=5.0, projection="3d")
    axes_3d(ax, 1.1)
    _draw_bone(ax, rotation)
    axes = gimbal_axes(*euler)
    for axis, name, colour in zip(axes, ("yaw", "pitch", "roll"), _GIMBAL_COLOURS):
        ax.plot(*np.stack([-axis, axis]).T, color=PALETTE[colour], lw=2.0, ls="--")
        ax.text(*(1.05 * axis), name, color=PALETTE[colour])
    locked = abs(float(axes[0] @ axes[2])) > 1.0 - 1e-6
    s, x, y, z = rotation
    yaw, pitch, roll = np.degrees(euler)
    title = f"q = ({s:.2f}, {x:.2f}, {y:.2f}, {z:.2f})\nyaw {yaw:.0f}°, pitch {pitch:.0f}°, roll {roll:.0f}°"
    if locked:
        title += "\ngimbal lock: yaw and roll turn about the same axis"
    ax.set_title(title, fontsize=10)
    return fig


@figure(
    "gimbal_lock",
    "Gimbal lock: at pitch 90° the yaw and roll sliders sweep the bone along the same circle",
)
def gimbal_lock(free_pitch=math.radians(30)) -> Figure:
    """Paths of the bone's tip as yaw or roll sweeps a full turn, at ``free_pitch`` and at 90°.

    Parameters
    ----------
    free_pitch : float
        Pitch of the left panel, radians (the right panel is at 90°).

    Returns
    -------
    matplotlib.figure.Figure
        Two 3D axes with the tip paths (yaw swept with roll 0, roll swept with yaw 0) and the
        bone at yaw = roll = 0.
    """
    free_pitch = check_real(free_pitch, "free_pitch")
    fig, axes = new_figure(1, 2, width=10.0, height=5.0, projection="3d")
    sweep = np.linspace(-np.pi, np.pi, 121)
    tip = np.array([0.0, 1.0, 0.0])
    for ax, pitch in zip(axes, (free_pitch, math.pi / 2)):
        axes_3d(ax, 1.1)
        _draw_bone(ax, quat.from_euler(0.0, pitch, 0.0), faces_alpha=0.6)
        yaw_path = quat.rotate(tip, quat.from_euler(sweep, pitch, 0.0))
        roll_path = quat.rotate(tip, quat.from_euler(0.0, pitch, sweep))
        ax.plot(*yaw_path.T, color=PALETTE["y"], lw=3.0, label="sweep yaw")
        ax.plot(*roll_path.T, color=PALETTE["z"], lw=1.6, ls="--", label="sweep roll")
        ax.set_title(f"pitch {math.degrees(pitch):.0f}°")
        ax.legend(loc="upper left")
    return fig


def _rotation_angle_reference(q):
    """The angle in ``[0, π]`` by which ``v -> q v q*`` turns, for a unit quaternion ``q`` (4,), w-first.

    ``q = (cos(θ/2), sin(θ/2) n)`` turns by ``θ`` about ``n``; ``-q`` turns by ``2π - θ``
    about ``-n``, the same rotation, so the angle about the rotation's own axis is
    ``2 atan2(|v|, |s|)``.
    """
    return 2.0 * math.atan2(math.sqrt(q[1] ** 2 + q[2] ** 2 + q[3] ** 2), abs(q[0]))


@exercise(
    "rotation_angle",
    "02",
    "the angle q (0, p) q* turns by, derived from q's half angle",
    _rotation_angle_reference,
    kind="derivation",
    forbidden=(quat.to_axis_angle, *_ROTATIONS, quat.multiply, quat.multiply_vector_form),
)
def check_rotation_angle(rotation_angle, n_cases: int = 25, seed: int = 5, verbose: bool = True) -> bool:
    """Check ``rotation_angle(q) -> float`` in ``[0, π]``, the angle of the rotation ``v -> q v q*``.

    The cases include ``q`` and ``-q`` (the same rotation, the same angle) and the 180° turns.

    Parameters
    ----------
    rotation_angle : callable
        Your function: a unit quaternion ``(s, x, y, z)`` of shape (4,) in, an angle in radians out.
    n_cases, seed, verbose
        As in :func:`check_complex_product`.

    Returns
    -------
    bool
    """
    z120 = quat.from_axis_angle((0, 0, 1), 2 * math.pi / 3)
    fixed = [(z120,), (-z120,), (np.array([0.0, 0.0, 0.0, 1.0]),), (quat.identity(),)]
    cases = make_cases(n_cases, seed, fixed, lambda rng: (random_unit_quaternion(rng),))

    def half(args, expected, got):
        if agree(got, expected / 2):
            return "q = (cos(θ/2), sin(θ/2) n) holds the half angle; the sandwich q (0, p) q* turns by twice it"
        return None

    def sign(args, expected, got):
        (q,) = args
        if q[0] < 0 and agree(got, 2 * math.pi - expected):
            return "q and -q are the same rotation: with s < 0 the angle 2 arccos(s) exceeds π; use |s| (or -q)"
        return None

    def degrees(args, expected, got):
        return "return radians, not degrees" if agree(got, math.degrees(expected)) else None

    return run(
        "rotation_angle", rotation_angle, cases, _rotation_angle_reference, ("q",), (half, sign, degrees), verbose
    )
