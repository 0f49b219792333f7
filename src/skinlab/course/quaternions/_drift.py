"""Notebook 02's float32 drift experiment: N composed rotations as quaternions and as matrices,
with and without renormalizing, and what renormalizing costs (:func:`rotation_drift`,
figure ``quaternion_drift``, :func:`renormalization_cost`).

Part of :mod:`skinlab.course.quaternions`, which re-exports its public names.
"""

from __future__ import annotations

import timeit
from dataclasses import dataclass

import numpy as np
from matplotlib.figure import Figure

from skinlab.core import quaternion as quat
from skinlab.core._io import warn_deprecated
from skinlab.core.validation import check_int, check_real
from skinlab.course._style import PALETTE, figure, new_figure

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


def gram_schmidt(R: np.ndarray) -> np.ndarray:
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
        R_fixed = gram_schmidt(R_fixed @ dR)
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
    timer_R = timeit.Timer(lambda: gram_schmidt(R32))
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
