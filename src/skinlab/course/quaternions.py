"""Notebook 02, quaternions: a bone rotated in 3D, the float32 drift experiment and its cost.

Figures ``quaternion_rotation_3d`` and ``quaternion_drift``; experiments
:func:`rotation_drift` and :func:`renormalisation_cost`; exercises ``quaternion_product``
and ``rotate_vector``.
"""

from __future__ import annotations

import math
import timeit
from dataclasses import dataclass

import numpy as np
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from skinlab.core import quaternion as quat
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


DRIFT_METHODS = ("quaternion", "quaternion + normalise", "matrix", "matrix + Gram-Schmidt")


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
        (float64) one. Renormalising does not remove this error; it only stops the stretching.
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


def _normalise_keep_dtype(q: np.ndarray) -> np.ndarray:
    return q / np.sqrt(np.sum(q * q, axis=-1, keepdims=True))


def _gram_schmidt(R: np.ndarray) -> np.ndarray:
    """Re-orthonormalise the columns of ``R`` (..., 3, 3) by classical Gram-Schmidt, in R's dtype."""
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
    quaternions normalised after every product, matrices as they come, and matrices
    re-orthonormalised by Gram-Schmidt after every product. A float64 quaternion composition is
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
    up = np.array([0.0, 1.0, 0.0])

    q_raw = np.tile(quat.identity(), (n_trials, 1)).astype(dtype)
    q_fixed = q_raw.copy()
    R_raw = np.tile(np.eye(3), (n_trials, 1, 1)).astype(dtype)
    R_fixed = R_raw.copy()
    q_exact = np.tile(quat.identity(), (n_trials, 1))
    metrics = {name: {m: np.empty(len(samples)) for m in DRIFT_METHODS} for name in ("length", "direction")}
    norm_error = {m: np.empty(len(samples)) for m in DRIFT_METHODS[:2]}
    orthogonality_error = {m: np.empty(len(samples)) for m in DRIFT_METHODS[2:]}
    eye = np.eye(3)

    all_dq64 = quat.from_axis_angle(
        rng.normal(size=(n_steps, n_trials, 3)), step_angle * rng.uniform(0.5, 1.5, size=(n_steps, n_trials))
    )
    all_dq = all_dq64.astype(dtype)
    all_dR = quat.to_matrix(all_dq64).astype(dtype)
    for step in range(1, n_steps + 1):
        dq, dR = all_dq[step - 1], all_dR[step - 1]
        q_raw = _multiply_keep_dtype(q_raw, dq)
        q_fixed = _normalise_keep_dtype(_multiply_keep_dtype(q_fixed, dq))
        R_raw = R_raw @ dR
        R_fixed = _gram_schmidt(R_fixed @ dR)
        q_exact = _normalise_keep_dtype(_multiply_keep_dtype(q_exact, all_dq64[step - 1]))
        k = sample_index.get(step)
        if k is None:
            continue
        exact_dir = quat.rotate(up, q_exact)
        for method, q in (("quaternion", q_raw), ("quaternion + normalise", q_fixed)):
            q64 = q.astype(np.float64)
            squared = np.sum(q64 * q64, axis=-1)
            norm_error[method][k] = np.mean(np.abs(np.sqrt(squared) - 1.0))
            metrics["length"][method][k] = np.mean(np.abs(squared - 1.0))
            metrics["direction"][method][k] = np.mean(_angle_between(quat.rotate(up, q64), exact_dir))
        for method, R in (("matrix", R_raw), ("matrix + Gram-Schmidt", R_fixed)):
            R64 = R.astype(np.float64)
            gram = np.swapaxes(R64, -1, -2) @ R64 - eye
            orthogonality_error[method][k] = np.mean(np.linalg.norm(gram, axis=(-2, -1)))
            bone = R64[..., :, 1]
            metrics["length"][method][k] = np.mean(np.abs(np.linalg.norm(bone, axis=-1) - 1.0))
            metrics["direction"][method][k] = np.mean(_angle_between(bone, exact_dir))
    return DriftResult(
        samples, norm_error, orthogonality_error, metrics["length"], metrics["direction"], dtype, n_trials
    )


_FLOOR = 1e-10


def _log_plot(ax, steps, values, label, color, ls="-") -> None:
    ax.loglog(steps, np.maximum(values, _FLOOR), label=label, color=color, ls=ls)


@figure("quaternion_drift", "Rounding drift of N composed float32 rotations: renormalising a quaternion is enough")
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
    axes[1, 1].set_title("bone direction error vs float64 (not fixed by renormalising)")
    axes[1, 1].set_ylabel("angle error (rad)")
    eps = float(np.finfo(result.dtype).eps)
    for ax in axes.ravel():
        ax.set_xlabel(f"N composed rotations ({result.dtype.name}, mean of {result.n_trials})")
        ax.axhline(eps, color=PALETTE["muted"], lw=0.8, ls=":", label=f"{result.dtype.name} ε = {eps:.1e}")
        ax.legend(loc="upper left")
    return fig


@dataclass(frozen=True)
class CostReport:
    """What each representation costs per bone; see :func:`renormalisation_cost`.

    Attributes
    ----------
    floats : dict
        ``{"quaternion": 4, "matrix": 9}`` numbers stored and uploaded per bone per frame.
    flops : dict
        Arithmetic operations of one renormalisation (quaternion: normalise, 4 squares,
        3 additions, 1 square root, 4 divisions; matrix: classical Gram-Schmidt of 3 columns).
    seconds : dict
        Measured time per rotation of the numpy float32 renormalisation (best of the repeats).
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


_NORMALISE_FLOPS = 4 + 3 + 1 + 4


_GRAM_SCHMIDT_FLOPS = 9 + (5 + 6 + 9) + (2 * (5 + 6) + 9)


def renormalisation_cost(n_rotations: int = 100_000, repeats: int = 5, seed: int = 0) -> CostReport:
    """Storage and time of fixing drift: normalise a quaternion vs Gram-Schmidt a 3x3 matrix.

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
    timer_q = timeit.Timer(lambda: _normalise_keep_dtype(q32))
    timer_R = timeit.Timer(lambda: _gram_schmidt(R32))
    seconds = {
        "quaternion": min(timer_q.repeat(repeats, 1)) / n_rotations,
        "matrix": min(timer_R.repeat(repeats, 1)) / n_rotations,
    }
    return CostReport(
        {"quaternion": 4, "matrix": 9},
        {"quaternion": _NORMALISE_FLOPS, "matrix": _GRAM_SCHMIDT_FLOPS},
        seconds,
        n_rotations,
    )


def _quaternion_product_reference(p, q):
    """Thesis eq. 3: ``(s1, v1)(s2, v2) = (s1 s2 − v1·v2, s1 v2 + s2 v1 + v1 × v2)``."""
    s1, v1 = p[0], p[1:]
    s2, v2 = q[0], q[1:]
    return np.concatenate([[s1 * s2 - v1 @ v2], s1 * v2 + s2 * v1 + np.cross(v1, v2)])


def _rotate_vector_reference(v, q):
    """Thesis eq. 4: the vector part of ``q (0, v) q*``."""
    w = _quaternion_product_reference(
        _quaternion_product_reference(q, np.concatenate([[0.0], v])), q * np.array([1.0, -1.0, -1.0, -1.0])
    )
    return w[1:]


@exercise(
    "quaternion_product", "02", "the Hamilton product p q in the vector form (eq. 3)", _quaternion_product_reference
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
    "rotate_vector", "02", "rotate a 3-vector by a unit quaternion with q (0, v) q* (eq. 4)", _rotate_vector_reference
)
def check_rotate_vector(rotate_vector, n_cases: int = 25, seed: int = 4, verbose: bool = True) -> bool:
    """Check ``rotate_vector(v, q) -> (3,)``: the vector part of ``q (0, v) q*``.

    Parameters
    ----------
    rotate_vector : callable
        Your function: ``v`` of shape (3,) and a unit quaternion ``q`` (4,) in, shape (3,) out.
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
        v, q = args
        if agree(got, _rotate_vector_reference(v, q * np.array([1.0, -1.0, -1.0, -1.0]))):
            return "you rotated the wrong way (q* v q is the inverse rotation); compute q (0, v) q*"
        return None

    def half(args, expected, got):
        v, q = args
        if agree(got, _quaternion_product_reference(q, np.concatenate([[0.0], v]))[1:]):
            return "q (0, v) is only half of it; multiply by the conjugate q* on the right as well"
        return None

    def unchanged_vector(args, expected, got):
        return "the vector came back unchanged" if agree(got, args[0]) else None

    return run(
        "rotate_vector",
        rotate_vector,
        cases,
        _rotate_vector_reference,
        ("v", "q"),
        (inverse, half, unchanged_vector),
        verbose,
    )
