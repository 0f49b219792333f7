"""The course's figure framework: house style, palette, the figure decorator and the exporters.

Every figure function of the chapter modules returns a :class:`matplotlib.figure.Figure`
built without ``pyplot`` (no global figure list, nothing to close) in one house style:
:data:`STYLE` (fonts, grid, sizes) and :data:`PALETTE` (colour-blind safe colours, the same
meaning in every figure). A chapter module declares a figure with the :func:`figure`
decorator::

    from skinlab.course._style import figure, new_figure

    @figure("influence_zones", "Nearest bones and their influence zones", thesis_figure=7)
    def influence_zones(exponent=2.0):
        fig, ax = new_figure()
        ...
        return fig

The decorator only attaches a :class:`FigureSpec` to the function (``function.figure_spec``);
the list of figures is :data:`skinlab.course.registry.FIGURES`, written out by hand. A
decorated function must work when called without arguments; it runs inside :func:`style`
and its caption becomes the figure's title line. :func:`export` saves one figure in several
formats, :func:`export_many` a notebook's set of them.
"""

from __future__ import annotations

import functools
import math
import textwrap
from collections.abc import Callable
from contextlib import contextmanager
from pathlib import Path
from typing import NamedTuple

import matplotlib
import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Arc
from matplotlib.ticker import MaxNLocator

from skinlab.core.validation import check_instance, check_int
from skinlab.render.images import FIGURE_FORMATS
from skinlab.render.images import export_figure as export

__all__ = [
    "PALETTE",
    "STYLE",
    "FigureSpec",
    "style",
    "styled",
    "new_figure",
    "figure",
    "export",
    "export_many",
    "angle_arc",
    "axes_3d",
]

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


class FigureSpec(NamedTuple):
    """What the :func:`figure` decorator attaches to a figure function as ``figure_spec``.

    Attributes
    ----------
    name : str
        Unique name, also the file name stem of :func:`skinlab.course.registry.export_all`.
    function : callable
        The decorated function (it applies the style and the caption).
    caption : str
        One-line caption, the same text the notebooks use.
    thesis_figure : int or None
        Number of the thesis figure it reproduces; ``None`` for figures the thesis lacks.
    """

    name: str
    function: Callable[..., Figure]
    caption: str
    thesis_figure: int | None


def figure(name: str, caption: str, thesis_figure: int | None = None) -> Callable:
    """Decorator marking a function as a course figure: style, caption and a :class:`FigureSpec`.

    The decorated function runs inside :func:`style` and gets ``caption`` as its title line
    (``fig.suptitle``); it must return a Figure and work without arguments. The decorator
    registers nothing: list the function in :data:`skinlab.course.registry.FIGURE_FUNCTIONS`.

    Parameters
    ----------
    name : str
        Unique name (an identifier).
    caption : str
        One-line caption.
    thesis_figure : int, optional
        Number of the thesis figure this reproduces, 1 or more.

    Returns
    -------
    callable
        ``decorator(function) -> wrapper``, the wrapper carrying ``wrapper.figure_spec``.

    Raises
    ------
    TypeError
        ``name`` or ``caption`` is not a string, ``thesis_figure`` not an integer.
    ValueError
        ``name`` is not an identifier, ``caption`` is blank, ``thesis_figure`` < 1.
    """
    check_instance(name, "name", str)
    check_instance(caption, "caption", str)
    if not name.isidentifier():
        raise ValueError(f"name: a figure name must be an identifier-like string, got {name!r}")
    if not caption.strip():
        raise ValueError("caption: must be a non-empty string")
    if thesis_figure is not None:
        thesis_figure = check_int(thesis_figure, "thesis_figure", low=1)

    def decorator(function: Callable) -> Callable:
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

        wrapper.figure_spec = FigureSpec(name, wrapper, caption, thesis_figure)
        return wrapper

    return decorator


def export_many(figures, folder, formats=FIGURE_FORMATS, dpi: int = 150, verbose: bool = True) -> dict[str, list[Path]]:
    """Export several figures into one folder with :func:`export`, as every notebook ends.

    Parameters
    ----------
    figures : dict or iterable of (str, Figure) pairs
        File name stem -> figure, e.g. ``{"01_complex_plane": fig}``.
    folder : str or os.PathLike
        Output folder (created if missing); files are ``folder/<stem>.<format>``.
    formats, dpi
        As in :func:`export`.
    verbose : bool
        Print every written path, one a line.

    Returns
    -------
    dict
        stem -> list of written paths, in the order given.

    Raises
    ------
    TypeError
        A stem is not a string or a value not a Figure.
    ValueError
        A stem is empty or contains a path separator.
    """
    pairs = list(figures.items() if isinstance(figures, dict) else figures)
    folder = Path(folder)
    written = {}
    for stem, fig in pairs:
        check_instance(stem, "figures", str)
        if not stem or Path(stem).name != stem:
            raise ValueError(f"figures: a file name stem without folders, got {stem!r}")
        written[stem] = export(fig, folder / stem, formats, dpi)
        if verbose:
            print(*written[stem], sep="\n")
    return written


def angle_arc(ax, center, radius, start_deg, end_deg, color, label=None, label_radius=None) -> None:
    """Draw an angle as an arc from ``start_deg`` to ``end_deg`` about ``center``, with an optional label."""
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


def axes_3d(ax, limit: float, centre=(0.0, 0.0, 0.0)) -> None:
    """Set 3D axes to a cube of half-size ``limit`` about ``centre``, Y labelled up."""
    for (set_lim, axis), c in zip(((ax.set_xlim, ax.xaxis), (ax.set_ylim, ax.yaxis), (ax.set_zlim, ax.zaxis)), centre):
        set_lim(c - limit, c + limit)
        axis.set_major_locator(MaxNLocator(5))
    ax.tick_params(labelsize=8)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x")
    ax.set_ylabel("y (up)")
    ax.set_zlabel("z")
