"""The thesis's figures and the course's experiments as matplotlib figures.

Every function here returns a :class:`matplotlib.figure.Figure` built without ``pyplot`` (no
global figure list, nothing to close) in one house style: :data:`STYLE` (fonts, grid, sizes)
and :data:`PALETTE` (colour-blind safe colours, the same meaning in every figure). A notebook
shows a figure by making it the last expression of a cell or with ``display(fig)``.

The registry :data:`FIGURES` maps a name to ``FigureSpec(function, caption, thesis_figure)``;
the ``skinlab figures`` command and :func:`export_all` iterate it. Other modules add their own
figures with the :func:`register` decorator::

    from skinlab import figures

    @figures.register("influence_zones", "Nearest bones and their influence zones", thesis_figure=7)
    def influence_zones(exponent=2.0):
        fig, ax = figures.new_figure()
        ...
        return fig

A registered function must work when called without arguments; it runs inside :func:`style`
and its caption becomes the figure's title line.
"""

from __future__ import annotations

import functools
import io
import math
import textwrap
import timeit
from collections.abc import Callable
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import matplotlib
import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Arc, Circle, Polygon
from matplotlib.ticker import MaxNLocator
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from skinlab.core import complex2d
from skinlab.core import quaternion as quat
from skinlab.core._io import atomic_write_bytes
from skinlab.core.skeleton import Pose, Skeleton

__all__ = [
    "PALETTE",
    "STYLE",
    "FIGURES",
    "FigureSpec",
    "style",
    "styled",
    "new_figure",
    "register",
    "export",
    "export_all",
    "complex_plane",
    "rotation_2d",
    "composition_2d",
    "quaternion_rotation_3d",
    "DriftResult",
    "rotation_drift",
    "quaternion_drift",
    "CostReport",
    "renormalisation_cost",
    "planar_chain",
    "draw_chain_2d",
    "draw_pose_3d",
    "chain_2d",
    "skeleton_3d",
    "relative_angles_2d",
    "relative_angles_3d",
]

# ----------------------------------------------------------------------------- style
PALETTE = {
    "c1": "#0072B2",
    "c2": "#E69F00",
    "product": "#009E73",
    "highlight": "#D55E00",
    "axis": "#CC79A7",
    "muted": "#8C8C8C",
    "light": "#D9D9D9",
    "bone": "#0072B2",
    "joint": "#1A1A1A",
    "x": "#D55E00",
    "y": "#009E73",
    "z": "#0072B2",
    "quaternion": "#0072B2",
    "quaternion_fixed": "#56B4E9",
    "matrix": "#D55E00",
    "matrix_fixed": "#E69F00",
}
"""Named colours (Okabe-Ito, colour-blind safe). Axes x, y, z are red-ish, green, blue."""

STYLE = {
    "font.family": "DejaVu Sans",
    "font.size": 10.0,
    "axes.titlesize": 10.5,
    "axes.labelsize": 10.0,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "grid.linewidth": 0.6,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "axes.prop_cycle": matplotlib.cycler(color=["#0072B2", "#E69F00", "#009E73", "#D55E00", "#CC79A7", "#56B4E9"]),
    "lines.linewidth": 2.0,
    "legend.fontsize": 9.0,
    "legend.frameon": False,
    "figure.titlesize": 11.5,
    "figure.facecolor": "white",
    "figure.dpi": 100,
    "figure.constrained_layout.use": True,
    "savefig.facecolor": "white",
}
"""matplotlib rcParams of the house style, applied by :func:`style`."""


@contextmanager
def style():
    """Context manager applying :data:`STYLE` while a figure is built.

    matplotlib reads most style settings when an artist is created, so build the whole figure
    inside the ``with`` block (registered functions and :func:`styled` functions already do).
    """
    with matplotlib.rc_context(STYLE):
        yield


def styled(function: Callable) -> Callable:
    """Decorator: run ``function`` inside :func:`style`."""

    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        with style():
            return function(*args, **kwargs)

    return wrapper


def new_figure(
    nrows: int = 1,
    ncols: int = 1,
    *,
    width: float = 6.4,
    height: float = 4.0,
    projection: str | None = None,
    caption: str | None = None,
):
    """A styled, constrained-layout figure with a grid of axes.

    Call it inside :func:`style` (registered and :func:`styled` functions are).

    Parameters
    ----------
    nrows, ncols : int
        Grid of axes.
    width, height : float
        Figure size in inches.
    projection : str, optional
        ``"3d"`` for 3D axes (shown Y-up, like skinlab's world).
    caption : str, optional
        Title line above all axes (``fig.suptitle``).

    Returns
    -------
    fig : matplotlib.figure.Figure
    axes : matplotlib.axes.Axes or numpy.ndarray of Axes, shape (nrows, ncols) squeezed
    """
    fig = Figure(figsize=(width, height))
    subplot_kw = {} if projection is None else {"projection": projection}
    axes = fig.subplots(nrows, ncols, squeeze=True, subplot_kw=subplot_kw)
    if caption:
        fig.suptitle(caption)
    if projection == "3d":
        for ax in np.atleast_1d(axes).ravel():
            ax.view_init(elev=20, azim=30, vertical_axis="y")
    return fig, axes


# -------------------------------------------------------------------------- registry
class FigureSpec(NamedTuple):
    """One registered figure: ``(function, caption, thesis_figure)``."""

    function: Callable[..., Figure]
    caption: str
    thesis_figure: int | None


FIGURES: dict[str, FigureSpec] = {}
"""Registered figures, name -> :class:`FigureSpec`, in registration order."""


def register(name: str, caption: str, thesis_figure: int | None = None) -> Callable:
    """Decorator adding a figure function to :data:`FIGURES`.

    The decorated function runs inside :func:`style` and gets ``caption`` as its title line
    (``fig.suptitle``); it must return a Figure and work without arguments.

    Parameters
    ----------
    name : str
        Unique registry key, also the default file name stem of :func:`export_all`.
    caption : str
        One-line caption, the same text the notebooks use.
    thesis_figure : int, optional
        Number of the thesis figure this reproduces; ``None`` for figures the thesis lacks.

    Raises
    ------
    ValueError
        If ``name`` is already registered by a different function.
    """
    if not isinstance(name, str) or not name.isidentifier():
        raise ValueError(f"name: a figure name must be an identifier-like string, got {name!r}")
    if not isinstance(caption, str) or not caption.strip():
        raise ValueError("caption: must be a non-empty string")
    if thesis_figure is not None and (not isinstance(thesis_figure, int) or thesis_figure < 1):
        raise ValueError(f"thesis_figure: must be a positive int or None, got {thesis_figure!r}")

    def decorator(function: Callable) -> Callable:
        old = FIGURES.get(name)
        if old is not None and _qualified(old.function) != _qualified(function):
            raise ValueError(f"name: figure {name!r} is already registered by {_qualified(old.function)}")

        @functools.wraps(function)
        def wrapper(*args, **kwargs):
            with style():
                fig = function(*args, **kwargs)
                if not isinstance(fig, Figure):
                    raise TypeError(
                        f"{name}: figure functions must return a matplotlib Figure, got {type(fig).__name__}"
                    )
                fig.suptitle(textwrap.fill(caption, max(30, int(10.5 * fig.get_figwidth()))))
            return fig

        FIGURES[name] = FigureSpec(wrapper, caption, thesis_figure)
        return wrapper

    return decorator


def _qualified(function: Callable) -> str:
    inner = getattr(function, "__wrapped__", function)
    return f"{inner.__module__}.{inner.__qualname__}"


_FORMATS = {
    "png": {"Software": None},
    "svg": {"Date": None},
    "pdf": {"CreationDate": None},
}


def export(fig: Figure, path_stem, formats=("png", "svg", "pdf"), dpi: int = 150) -> list[Path]:
    """Save a figure in several formats, each file written atomically.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path_stem : str or os.PathLike
        Path without extension, e.g. ``"figures/01_complex_plane"``; ``.png``, ``.svg`` and
        ``.pdf`` are appended. Missing folders are created.
    formats : sequence of str
        Any of ``"png"``, ``"svg"``, ``"pdf"``.
    dpi : int
        Resolution of raster output (PNG).

    Returns
    -------
    list of pathlib.Path
        The written files, in the order of ``formats``.
    """
    if not isinstance(fig, Figure):
        raise TypeError(f"fig: expected a matplotlib Figure, got {type(fig).__name__}")
    if isinstance(formats, str):
        formats = (formats,)
    formats = tuple(formats)
    unknown = [f for f in formats if f not in _FORMATS]
    if unknown or not formats:
        raise ValueError(f"formats: choose from {sorted(_FORMATS)}, got {list(formats)}")
    if not isinstance(dpi, (int, np.integer)) or not 10 <= dpi <= 1200:
        raise ValueError(f"dpi: expected an int in 10..1200, got {dpi!r}")
    stem = Path(path_stem)
    if not stem.name:
        raise ValueError(f"path_stem: needs a file name, got {str(path_stem)!r}")
    stem.parent.mkdir(parents=True, exist_ok=True)
    written = []
    for fmt in formats:
        buffer = io.BytesIO()
        with matplotlib.rc_context({"svg.hashsalt": "skinlab"}):
            fig.savefig(buffer, format=fmt, dpi=int(dpi), metadata=_FORMATS[fmt])
        written.append(atomic_write_bytes(stem.parent / f"{stem.name}.{fmt}", buffer.getvalue()))
    return written


def export_all(folder, names=None, formats=("png", "svg", "pdf"), dpi: int = 150) -> dict[str, list[Path]]:
    """Draw registered figures with their default arguments and export each to ``folder``.

    Parameters
    ----------
    folder : str or os.PathLike
        Output folder (created if missing); files are ``folder/<name>.<format>``.
    names : iterable of str, optional
        Registry names; default all of :data:`FIGURES`.
    formats, dpi
        As in :func:`export`.

    Returns
    -------
    dict
        name -> list of written paths.
    """
    names = list(FIGURES) if names is None else list(names)
    missing = [n for n in names if n not in FIGURES]
    if missing:
        raise KeyError(f"names: no figures called {missing}; registered are {list(FIGURES)}")
    folder = Path(folder)
    return {name: export(FIGURES[name].function(), folder / name, formats, dpi) for name in names}


# ------------------------------------------------------------------- small helpers
def _complex_scalar(value, name: str) -> complex:
    try:
        c = complex(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name}: expected a complex number, got {type(value).__name__}") from None
    if not (math.isfinite(c.real) and math.isfinite(c.imag)):
        raise ValueError(f"{name}: must be finite, got {c}")
    return c


def _finite_float(value, name: str) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name}: expected a number, got {type(value).__name__}") from None
    if not math.isfinite(x):
        raise ValueError(f"{name}: must be finite, got {value!r}")
    return x


def _arrow(ax, start, end, color, label=None, width=2.0) -> None:
    ax.annotate(
        "",
        xy=end,
        xytext=start,
        arrowprops={"arrowstyle": "-|>", "color": color, "lw": width, "shrinkA": 0, "shrinkB": 0, "mutation_scale": 14},
    )
    if label:
        ax.plot([], [], color=color, label=label)


def _angle_arc(ax, center, radius, start_deg, end_deg, color, label=None, label_radius=None) -> None:
    lo, hi = sorted((start_deg, end_deg))
    if hi - lo < 0.5:
        return
    ax.add_patch(Arc(center, 2 * radius, 2 * radius, theta1=lo, theta2=hi, color=color, lw=1.5))
    if label:
        mid = math.radians(0.5 * (lo + hi))
        r = label_radius if label_radius is not None else 1.35 * radius
        ax.text(
            center[0] + r * math.cos(mid), center[1] + r * math.sin(mid), label, color=color, ha="center", va="center"
        )


def _rays(ax, points) -> None:
    for p in points:
        ax.plot([0, p[0]], [0, p[1]], ls=":", lw=1.0, color=PALETTE["muted"])


def _plane_axes(ax, limit: float, xlabel="Re", ylabel="Im") -> None:
    ax.set_aspect("equal")
    ax.set_xlim(-limit, limit)
    ax.set_ylim(-limit, limit)
    ax.axhline(0, color=PALETTE["muted"], lw=0.8, zorder=0)
    ax.axvline(0, color=PALETTE["muted"], lw=0.8, zorder=0)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)


def _polygon_plane(points: np.ndarray):
    """A figure of the complex plane with the polygon ``points`` (n, 2) drawn as the original.

    Returns
    -------
    fig : matplotlib.figure.Figure
    ax : matplotlib.axes.Axes
        Square, with room for the polygon turned about the origin.
    """
    limit = 1.25 * max(1.0, float(np.max(np.linalg.norm(points, axis=1))))
    fig, ax = new_figure(width=5.2, height=5.0)
    _plane_axes(ax, limit, "x (Re)", "y (Im)")
    ax.add_patch(Polygon(points, closed=True, fc=PALETTE["light"], ec=PALETTE["muted"], lw=1.2, label="original"))
    return fig, ax


def _default_shape() -> np.ndarray:
    """A small asymmetric "flag" polygon, shape (n, 2), so rotations are easy to read."""
    return np.array([[0.0, 0.0], [0.1, 0.0], [0.1, 0.55], [0.8, 0.72], [0.1, 0.95], [0.0, 0.95]])


def _check_shape(shape) -> np.ndarray:
    if shape is None:
        return _default_shape()
    points = np.asarray(shape, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 2 or points.shape[0] < 3 or not np.all(np.isfinite(points)):
        raise ValueError(f"shape: expected a finite polygon of shape (n >= 3, 2), got shape {points.shape}")
    return points


# ------------------------------------------------------------- 2D rotation figures
@register(
    "complex_plane",
    "Complex numbers in the Gaussian plane: c, then c1 and c2, then their product c1 c2",
    thesis_figure=1,
)
def complex_plane(c1=1.1 + 0.45j, c2=complex(math.cos(0.9), math.sin(0.9))) -> Figure:
    """Thesis figure 1: a number in the Gaussian plane, ``c1`` and ``c2``, and ``c1 c2``.

    Left: ``c1`` as a vector with its real and imaginary parts, modulus ``r1`` and argument
    ``α``. Middle: ``c1`` and ``c2`` with the unit circle. Right: the product, whose argument
    is ``α + β`` and modulus ``r1 r2`` (just ``r1`` when ``|c2| = 1``, so it is ``c1`` rotated
    by ``β``).

    Parameters
    ----------
    c1, c2 : complex
        The two numbers. The thesis assumes ``|c2| = 1``; any other modulus also scales.

    Returns
    -------
    matplotlib.figure.Figure
        Three axes labelled Re and Im.
    """
    c1 = _complex_scalar(c1, "c1")
    c2 = _complex_scalar(c2, "c2")
    product = complex(complex2d.multiply(c1, c2))
    r1, a = abs(c1), math.atan2(c1.imag, c1.real)
    r2, b = abs(c2), math.atan2(c2.imag, c2.real)
    limit = 1.25 * max(1.0, r1, r2, abs(product))
    fig, axes = new_figure(1, 3, width=11.0, height=4.1)
    circle_t = np.linspace(0, 2 * np.pi, 200)
    for ax in axes:
        _plane_axes(ax, limit)
        ax.plot(np.cos(circle_t), np.sin(circle_t), color=PALETTE["light"], lw=1.0, zorder=0)
        ax.text(1.02, 0.03 * limit, "1", color=PALETTE["muted"])
        ax.text(0.04 * limit, 1.02, "i", color=PALETTE["muted"])

    left = axes[0]
    _arrow(left, (0, 0), (c1.real, c1.imag), PALETTE["c1"])
    left.plot([c1.real, c1.real], [0, c1.imag], ls="--", color=PALETTE["muted"], lw=1)
    left.plot([0, c1.real], [c1.imag, c1.imag], ls="--", color=PALETTE["muted"], lw=1)
    left.text(c1.real, -0.09 * limit, f"a = {c1.real:.2f}", ha="center", va="top")
    left.text(-0.03 * limit, c1.imag, f"b = {c1.imag:.2f}", ha="right", va="center")
    normal = np.array([-c1.imag, c1.real]) / max(r1, 1e-12)
    left.text(
        *(0.5 * np.array([c1.real, c1.imag]) + 0.08 * limit * normal),
        f"r = {r1:.2f}",
        color=PALETTE["c1"],
        ha="center",
        va="center",
        rotation=math.degrees(a),
    )
    _angle_arc(left, (0, 0), 0.3, 0, math.degrees(a), PALETTE["c1"], "α")
    left.set_title(f"c = a + bi = r (cos α + i sin α)\nr = {r1:.2f}, α = {math.degrees(a):.0f}°")

    middle = axes[1]
    _arrow(middle, (0, 0), (c1.real, c1.imag), PALETTE["c1"], f"c1 = {c1.real:.2f} {c1.imag:+.2f}i")
    _arrow(middle, (0, 0), (c2.real, c2.imag), PALETTE["c2"], f"c2 = {c2.real:.2f} {c2.imag:+.2f}i")
    _angle_arc(middle, (0, 0), 0.3, 0, math.degrees(a), PALETTE["c1"], "α")
    _angle_arc(middle, (0, 0), 0.5, 0, math.degrees(b), PALETTE["c2"], "β")
    middle.set_title(
        f"c1 = r1 (cos α + i sin α), c2 = r2 (cos β + i sin β)\nr2 = |c2| = {r2:.2f}, β = {math.degrees(b):.0f}°"
    )
    middle.legend(loc="lower left")

    right = axes[2]
    _arrow(right, (0, 0), (c1.real, c1.imag), PALETTE["c1"], "c1")
    _arrow(right, (0, 0), (c2.real, c2.imag), PALETTE["light"], "c2", width=1.5)
    _arrow(right, (0, 0), (product.real, product.imag), PALETTE["product"], "c1 c2", width=2.6)
    _angle_arc(right, (0, 0), 0.7 * min(r1, abs(product)), math.degrees(a), math.degrees(a + b), PALETTE["c2"], "β")
    _angle_arc(right, (0, 0), 0.25, 0, math.degrees(a), PALETTE["c1"], "α")
    right.set_title(
        f"c1 c2 = r1 r2 (cos(α + β) + i sin(α + β))\n|c1 c2| = {abs(product):.2f}, α + β = {math.degrees(a + b):.0f}°"
    )
    right.legend(loc="lower left")
    return fig


@register("rotation_2d", "Rotating a shape by multiplying with cos φ + i sin φ, checked against the 2x2 matrix")
def rotation_2d(phi=math.pi / 3, shape=None) -> Figure:
    """A polygon rotated by ``φ``: complex multiplication (filled) and the matrix (dashed).

    Parameters
    ----------
    phi : float
        Angle in radians, counter-clockwise.
    shape : array_like, shape (n, 2), optional
        Polygon corners; default an asymmetric flag.

    Returns
    -------
    matplotlib.figure.Figure
        One axes; the title reports the largest difference between the two methods.
    """
    phi = _finite_float(phi, "phi")
    points = _check_shape(shape)
    by_complex = complex2d.rotate(points, phi)
    by_matrix = points @ complex2d.rotation_matrix(phi).T
    difference = float(np.max(np.abs(by_complex - by_matrix)))
    fig, ax = _polygon_plane(points)
    ax.add_patch(
        Polygon(by_complex, closed=True, fc=PALETTE["c1"], ec=PALETTE["c1"], alpha=0.55, label="z · (cos φ + i sin φ)")
    )
    ax.add_patch(
        Polygon(by_matrix, closed=True, fill=False, ec=PALETTE["highlight"], ls="--", lw=1.8, label="R(φ) @ v")
    )
    tip = int(np.argmax(np.linalg.norm(points, axis=1)))
    _rays(ax, [points[tip], by_complex[tip]])
    radius = 0.35 * np.linalg.norm(points[tip])
    start = math.degrees(math.atan2(points[tip, 1], points[tip, 0]))
    _angle_arc(ax, (0, 0), radius, start, start + math.degrees(phi), PALETTE["highlight"], "φ")
    ax.legend(loc="lower left")
    ax.set_title(f"φ = {math.degrees(phi):.0f}°, max |complex − matrix| = {difference:.1e}")
    return fig


@register("composition_2d", "Composing rotations adds their angles: e^(iα) e^(iβ) = e^(i(α+β))")
def composition_2d(alpha=math.pi / 6, beta=math.pi / 3, shape=None) -> Figure:
    """A polygon rotated by ``α``, then by ``β``, compared with one rotation by ``α + β``.

    Parameters
    ----------
    alpha, beta : float
        Angles in radians.
    shape : array_like, shape (n, 2), optional
        Polygon corners; default an asymmetric flag.

    Returns
    -------
    matplotlib.figure.Figure
        One axes; the title reports the difference between the two results.
    """
    alpha = _finite_float(alpha, "alpha")
    beta = _finite_float(beta, "beta")
    points = _check_shape(shape)
    first = complex2d.rotate(points, alpha)
    both = complex2d.rotate(first, beta)
    direct = complex2d.rotate(points, alpha + beta)
    difference = float(np.max(np.abs(both - direct)))
    fig, ax = _polygon_plane(points)
    ax.add_patch(Polygon(first, closed=True, fc=PALETTE["c2"], ec=PALETTE["c2"], alpha=0.45, label="after α"))
    ax.add_patch(
        Polygon(both, closed=True, fc=PALETTE["product"], ec=PALETTE["product"], alpha=0.55, label="after α, then β")
    )
    ax.add_patch(
        Polygon(
            direct, closed=True, fill=False, ec=PALETTE["highlight"], ls="--", lw=1.8, label="one rotation by α + β"
        )
    )
    tip = int(np.argmax(np.linalg.norm(points, axis=1)))
    _rays(ax, [points[tip], first[tip], both[tip]])
    radius = np.linalg.norm(points[tip])
    start = math.degrees(math.atan2(points[tip, 1], points[tip, 0]))
    _angle_arc(ax, (0, 0), 0.3 * radius, start, start + math.degrees(alpha), PALETTE["c2"], "α")
    _angle_arc(
        ax,
        (0, 0),
        0.5 * radius,
        start + math.degrees(alpha),
        start + math.degrees(alpha + beta),
        PALETTE["product"],
        "β",
    )
    ax.legend(loc="lower left")
    ax.set_title(f"α = {math.degrees(alpha):.0f}°, β = {math.degrees(beta):.0f}°, difference {difference:.1e}")
    return fig


# ------------------------------------------------------------- 3D rotation figure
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


def _axes_3d(ax, limit: float, centre=(0.0, 0.0, 0.0)) -> None:
    for (set_lim, axis), c in zip(((ax.set_xlim, ax.xaxis), (ax.set_ylim, ax.yaxis), (ax.set_zlim, ax.zaxis)), centre):
        set_lim(c - limit, c + limit)
        axis.set_major_locator(MaxNLocator(5))
    ax.tick_params(labelsize=8)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x")
    ax.set_ylabel("y (up)")
    ax.set_zlabel("z")


@register(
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
    angle = _finite_float(angle, "angle")
    q = quat.from_axis_angle(axis, angle)
    unit_axis = quat.normalize(np.concatenate([[0.0], np.asarray(axis, dtype=np.float64)]))[1:]
    corners, faces = _bone_solid()
    rotated = quat.rotate(corners, q)
    side_colours = [PALETTE["c2"], PALETTE["c1"], PALETTE["c1"], PALETTE["c2"]] * 2
    fig, ax = new_figure(width=5.6, height=5.4, projection="3d")
    _axes_3d(ax, 1.1)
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


# -------------------------------------------------------- drift experiment (sec. 3.1)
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
    n_steps = _positive_int_arg(n_steps, "n_steps", 1, 10_000_000)
    n_trials = _positive_int_arg(n_trials, "n_trials", 1, 10_000)
    n_samples = _positive_int_arg(n_samples, "n_samples", 1, 100_000)
    step_angle = _finite_float(step_angle, "step_angle")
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


def _positive_int_arg(value, name: str, low: int, high: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name}: expected an int, got {type(value).__name__}")
    if not low <= value <= high:
        raise ValueError(f"{name}: must be in {low}..{high}, got {value}")
    return int(value)


_FLOOR = 1e-10


def _log_plot(ax, steps, values, label, color, ls="-") -> None:
    ax.loglog(steps, np.maximum(values, _FLOOR), label=label, color=color, ls=ls)


@register("quaternion_drift", "Rounding drift of N composed float32 rotations: renormalising a quaternion is enough")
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
    n_rotations = _positive_int_arg(n_rotations, "n_rotations", 1, 10_000_000)
    repeats = _positive_int_arg(repeats, "repeats", 1, 1000)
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


# ------------------------------------------------------------------- bone chains
def planar_chain(angles, lengths=None, names=None, root_position=(0.0, 0.0, 0.0)) -> Skeleton:
    """A chain of bones in the x-y plane whose relative rotations are angles about z.

    Bone 0 is the root; bone ``k`` is the child of bone ``k - 1``. At rest every bone points
    along ``(0, 1, 0)``; ``angles[k]`` turns bone ``k`` counter-clockwise relative to its
    parent (for the root: relative to ``(0, 1, 0)``).

    Parameters
    ----------
    angles : array_like, shape (n,)
        Relative angles in radians.
    lengths : array_like, shape (n,), optional
        Bone lengths; default all 1.
    names : sequence of str, optional
        Bone names; default ``"root", "k0", "k1", ...`` like the thesis's figures 5 and 6.
    root_position : array_like, shape (3,)
        Head of the root bone.

    Returns
    -------
    Skeleton
    """
    angles = np.asarray(angles, dtype=np.float64).reshape(-1)
    if angles.size == 0 or not np.all(np.isfinite(angles)):
        raise ValueError("angles: expected at least one finite angle")
    lengths = np.ones_like(angles) if lengths is None else np.asarray(lengths, dtype=np.float64).reshape(-1)
    if lengths.shape != angles.shape:
        raise ValueError(f"lengths: expected {angles.size} lengths (one per angle), got {lengths.size}")
    names = ["root"] + [f"k{i}" for i in range(angles.size - 1)] if names is None else list(names)
    if len(names) != angles.size:
        raise ValueError(f"names: expected {angles.size} names, got {len(names)}")
    skeleton = Skeleton(root_position)
    parent = None
    for name, angle, length in zip(names, angles, lengths):
        skeleton.add_bone(name, parent, float(length), quat.from_axis_angle((0.0, 0.0, 1.0), angle))
        parent = name
    return skeleton


def _bone_outline_2d(head: np.ndarray, tail: np.ndarray, width: float = 0.09) -> np.ndarray:
    direction = tail - head
    side = np.array([-direction[1], direction[0]]) * width
    waist = head + 0.2 * direction
    return np.array([head, waist + side, tail, waist - side])


def draw_chain_2d(
    ax, skeleton_or_pose, color=None, alpha: float = 1.0, labels: bool = True, angle_labels=None, highlight=()
) -> Pose:
    """Draw a planar chain (its x-y projection) into ``ax``: bones as kites, joints as dots.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    skeleton_or_pose : Skeleton or Pose
        Forward kinematics is run for a Skeleton.
    color : str, optional
        Bone colour; default ``PALETTE["bone"]``.
    alpha : float
        Opacity (use a low value for a "before" ghost).
    labels : bool
        Write bone names beside the bones.
    angle_labels : mapping of bone name -> str, optional
        Draw the relative angle of these bones (between the parent's direction, dashed, and the
        bone) with the given label, e.g. ``{"k0": "α"}``.
    highlight : collection of str
        Bone names drawn in ``PALETTE["highlight"]`` (with their angle labels).

    Returns
    -------
    Pose
        The drawn pose.
    """
    pose = skeleton_or_pose.forward_kinematics() if isinstance(skeleton_or_pose, Skeleton) else skeleton_or_pose
    if not isinstance(pose, Pose):
        raise TypeError(f"skeleton_or_pose: expected a Skeleton or Pose, got {type(skeleton_or_pose).__name__}")
    color = PALETTE["bone"] if color is None else color
    angle_labels = dict(angle_labels or {})
    heads, tails = pose.heads[:, :2], pose.tails[:, :2]
    scale = float(np.mean(pose.lengths))
    for i, name in enumerate(pose.names):
        c = PALETTE["highlight"] if name in highlight else color
        ax.add_patch(Polygon(_bone_outline_2d(heads[i], tails[i]), closed=True, fc=c, ec=c, alpha=0.75 * alpha, lw=1))
        ax.add_patch(Circle(heads[i], 0.045 * scale, color=PALETTE["joint"], alpha=alpha, zorder=3))
        if labels:
            d = tails[i] - heads[i]
            normal = np.array([d[1], -d[0]]) / max(np.linalg.norm(d), 1e-12)
            ax.text(*(heads[i] + 0.6 * d + 0.2 * scale * normal), name, ha="center", va="center", color=c, alpha=alpha)
        p = pose.parents[i]
        if name in angle_labels:
            if p < 0:
                parent_dir = np.array([0.0, 1.0])
            else:
                parent_dir = tails[p] - heads[p]
            own_dir = tails[i] - heads[i]
            start = math.degrees(math.atan2(parent_dir[1], parent_dir[0]))
            turn = math.degrees(
                math.atan2(parent_dir[0] * own_dir[1] - parent_dir[1] * own_dir[0], float(parent_dir @ own_dir))
            )
            ext = heads[i] + 0.45 * scale * parent_dir / np.linalg.norm(parent_dir)
            ax.plot(*np.stack([heads[i], ext]).T, ls="--", lw=1, color=PALETTE["muted"], alpha=alpha)
            _angle_arc(ax, heads[i], 0.3 * scale, start, start + turn, c, angle_labels[name], 0.42 * scale)
    ax.add_patch(Circle(tails[-1], 0.03 * scale, color=PALETTE["joint"], alpha=alpha, zorder=3))
    return pose


def _chain_limits(ax, poses, margin: float = 0.35) -> None:
    points = np.concatenate([np.concatenate([p.heads[:, :2], p.tails[:, :2]]) for p in poses])
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre, half = 0.5 * (lo + hi), 0.5 * float(np.max(hi - lo)) + margin
    ax.set_aspect("equal")
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_xlabel("x")
    ax.set_ylabel("y (up)")


@register("chain_2d", "A planar bone chain: each angle is relative to the parent bone")
def chain_2d(angles=(0.0, 0.5, -0.7, 0.6), lengths=None, title: str | None = None) -> Figure:
    """One planar chain from relative angles, with every relative angle drawn.

    Parameters
    ----------
    angles : array_like, shape (n,)
        Relative angles in radians (the root's relative to ``(0, 1, 0)``).
    lengths : array_like, shape (n,), optional
        Bone lengths; default all 1.
    title : str, optional
        Axes title; default lists the angles in degrees and the end point.

    Returns
    -------
    matplotlib.figure.Figure
    """
    skeleton = planar_chain(angles, lengths)
    greek = ["θ", "α", "β", "γ", "δ", "ε", "ζ", "η"]
    labels = {name: (greek[i] if i < len(greek) else f"a{i}") for i, name in enumerate(skeleton.names)}
    fig, ax = new_figure(width=5.2, height=5.2)
    pose = draw_chain_2d(ax, skeleton, angle_labels=labels)
    _chain_limits(ax, [pose])
    end = pose.tails[-1]
    degrees = ", ".join(f"{math.degrees(a):.0f}°" for a in np.asarray(angles, dtype=float).reshape(-1))
    ax.set_title(title if title is not None else f"angles ({degrees}); end at ({end[0]:.2f}, {end[1]:.2f})")
    return fig


@register(
    "relative_angles_2d", "Skeleton as relative angles in 2D: only α changes, β and γ stay the same", thesis_figure=5
)
def relative_angles_2d(alpha_before=0.35, alpha_after=1.1, beta=-0.7, gamma=0.55, root_angle=-0.25) -> Figure:
    """Thesis figure 5: the chain root, k0, k1, k2 before and after changing only ``α``.

    ``α`` is the rotation of k0 relative to the root, ``β`` of k1 relative to k0 and ``γ`` of k2
    relative to k1. Changing ``α`` swings the whole rest of the chain rigidly: ``β`` and ``γ``
    (stored relative to the parents) stay the same.

    Parameters
    ----------
    alpha_before, alpha_after : float
        ``α`` in the left and right panel, radians.
    beta, gamma : float
        The unchanged relative angles, radians.
    root_angle : float
        Rotation of the root relative to ``(0, 1, 0)``.

    Returns
    -------
    matplotlib.figure.Figure
        Two axes; the right one also shows the left pose as a faint ghost.
    """
    values = [
        _finite_float(v, n)
        for v, n in (
            (alpha_before, "alpha_before"),
            (alpha_after, "alpha_after"),
            (beta, "beta"),
            (gamma, "gamma"),
            (root_angle, "root_angle"),
        )
    ]
    alpha_before, alpha_after, beta, gamma, root_angle = values
    before = planar_chain([root_angle, alpha_before, beta, gamma]).forward_kinematics()
    after = planar_chain([root_angle, alpha_after, beta, gamma]).forward_kinematics()
    fig, axes = new_figure(1, 2, width=10.0, height=5.0)
    labels = {"k0": "α", "k1": "β", "k2": "γ"}
    draw_chain_2d(axes[0], before, angle_labels=labels, highlight=("k0",))
    draw_chain_2d(axes[1], before, alpha=0.18, labels=False)
    draw_chain_2d(axes[1], after, angle_labels=labels, highlight=("k0",))
    for ax in axes:
        _chain_limits(ax, [before, after])
    axes[0].set_title(
        f"before: α = {math.degrees(alpha_before):.0f}°, β = {math.degrees(beta):.0f}°, γ = {math.degrees(gamma):.0f}°"
    )
    axes[1].set_title(f"after: α = {math.degrees(alpha_after):.0f}°, β and γ unchanged")
    return fig


def draw_pose_3d(ax, pose: Pose, color=None, alpha: float = 1.0, labels: bool = True, highlight=()) -> None:
    """Draw a Pose into 3D axes: bones as thick segments, joints as dots, names at the middles.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.axes3d.Axes3D
    pose : Pose
    color : str, optional
        Bone colour; default ``PALETTE["bone"]``.
    alpha : float
        Opacity.
    labels : bool
        Write the bone names.
    highlight : collection of str
        Bone names drawn in ``PALETTE["highlight"]``.
    """
    if not isinstance(pose, Pose):
        raise TypeError(f"pose: expected a Pose, got {type(pose).__name__}")
    color = PALETTE["bone"] if color is None else color
    for i, name in enumerate(pose.names):
        c = PALETTE["highlight"] if name in highlight else color
        segment = np.stack([pose.heads[i], pose.tails[i]])
        ax.plot(*segment.T, color=c, lw=4, alpha=alpha, solid_capstyle="round")
        if labels:
            ax.text(*(0.5 * (pose.heads[i] + pose.tails[i]) + [0.1, 0.0, 0.0]), name, color=c, alpha=alpha)
    joints = np.concatenate([pose.heads, pose.tails])
    ax.scatter(*joints.T, color=PALETTE["joint"], s=14, alpha=alpha, depthshade=False)


def _limits_3d(ax, poses, margin: float = 0.3) -> None:
    points = np.concatenate([np.concatenate([p.heads, p.tails]) for p in poses])
    lo, hi = points.min(axis=0), points.max(axis=0)
    _axes_3d(ax, 0.5 * float(np.max(hi - lo)) + margin, 0.5 * (lo + hi))


def _demo_skeleton() -> Skeleton:
    skeleton = Skeleton()
    skeleton.add_bone("upper_arm", length=1.0, rotation=quat.from_axis_angle((0, 0, 1), -0.4))
    skeleton.add_bone("forearm", "upper_arm", 0.8, quat.from_axis_angle((1, 0, 0), 0.7))
    skeleton.add_bone("hand", "forearm", 0.35, quat.from_axis_angle((0, 0, 1), 0.3))
    skeleton.add_bone("thumb", "hand", 0.3, quat.from_axis_angle((0, 0, 1), 1.2))
    skeleton.add_bone("finger", "hand", 0.4, quat.from_axis_angle((1, 0, 0), -0.9))
    return skeleton


@register("skeleton_3d", "A skeleton is a tree of bones: forward kinematics gives every head and tail")
def skeleton_3d(skeleton: Skeleton | None = None, title: str | None = None, highlight=()) -> Figure:
    """A skeleton's pose in 3D (Y up), bone names beside the bones.

    Parameters
    ----------
    skeleton : Skeleton, optional
        Default: a small arm with a hand, a thumb and a finger.
    title : str, optional
        Axes title; default the number of bones.
    highlight : collection of str
        Bone names drawn in the highlight colour.

    Returns
    -------
    matplotlib.figure.Figure
        One 3D axes labelled x, y, z.
    """
    skeleton = _demo_skeleton() if skeleton is None else skeleton
    if not isinstance(skeleton, Skeleton):
        raise TypeError(f"skeleton: expected a Skeleton, got {type(skeleton).__name__}")
    pose = skeleton.forward_kinematics()
    fig, ax = new_figure(width=5.6, height=5.4, projection="3d")
    draw_pose_3d(ax, pose, highlight=highlight)
    _limits_3d(ax, [pose])
    root = ", ".join(f"{x:.2f}" for x in skeleton.root_position)
    ax.set_title(title if title is not None else f"{skeleton.n_bones} bones, root at ({root})")
    return fig


@register(
    "relative_angles_3d",
    "Skeleton as relative rotations in 3D: only the rotation between root and k0 changes",
    thesis_figure=6,
)
def relative_angles_3d(angle_before=0.4, angle_after=1.2, axis=(1.0, 0.0, 0.4)) -> Figure:
    """Thesis figure 6: a 3D chain before and after changing only k0's rotation relative to the root.

    The chain root, k0, k1, k2 has relative rotations about different axes (quaternions); only
    k0's rotation angle changes between the panels, so k1 and k2 follow rigidly.

    Parameters
    ----------
    angle_before, angle_after : float
        Angle of k0's relative rotation about ``axis`` in the two panels, radians.
    axis : array_like, shape (3,)
        Axis of k0's relative rotation.

    Returns
    -------
    matplotlib.figure.Figure
        Two 3D axes; the right one also shows the left pose as a faint ghost.
    """
    angle_before = _finite_float(angle_before, "angle_before")
    angle_after = _finite_float(angle_after, "angle_after")

    def chain(angle):
        skeleton = Skeleton()
        skeleton.add_bone("root", length=1.0, rotation=quat.from_axis_angle((0, 0, 1), -0.2))
        skeleton.add_bone("k0", "root", 0.9, quat.from_axis_angle(axis, angle))
        skeleton.add_bone("k1", "k0", 0.8, quat.from_axis_angle((0, 0, 1), 0.8))
        skeleton.add_bone("k2", "k1", 0.6, quat.from_axis_angle((0, 1, 1), -0.9))
        return skeleton.forward_kinematics()

    before, after = chain(angle_before), chain(angle_after)
    fig, axes = new_figure(1, 2, width=10.0, height=5.0, projection="3d")
    draw_pose_3d(axes[0], before, highlight=("k0",))
    draw_pose_3d(axes[1], before, alpha=0.2, labels=False)
    draw_pose_3d(axes[1], after, highlight=("k0",))
    for ax in axes:
        _limits_3d(ax, [before, after])
    axes[0].set_title(f"before: k0 turned {math.degrees(angle_before):.0f}° relative to root")
    axes[1].set_title(f"after: {math.degrees(angle_after):.0f}°; k1 and k2 keep their relative rotations")
    return fig
