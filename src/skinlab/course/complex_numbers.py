"""Notebook 01, complex numbers: the complex plane (thesis figure 1), rotation and composition in 2D.

Figures ``complex_plane``, ``rotation_2d`` and ``composition_2d``; exercises
``complex_product``, ``rotate_polygon`` and the prediction ``product_angle``.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Polygon

from skinlab.core import complex2d
from skinlab.core.validation import check_real
from skinlab.course._checking import agree, exercise, make_cases, run
from skinlab.course._predictions import check_predicted, same_angle
from skinlab.course._style import PALETTE, angle_arc, figure, new_figure


def _complex_scalar(value, name: str) -> complex:
    try:
        c = complex(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name}: expected a complex number, got {type(value).__name__}") from None
    if not (math.isfinite(c.real) and math.isfinite(c.imag)):
        raise ValueError(f"{name}: must be finite, got {c}")
    return c


def _arrow(ax, start, end, color, label=None, width=2.0) -> None:
    ax.annotate(
        "",
        xy=end,
        xytext=start,
        arrowprops={"arrowstyle": "-|>", "color": color, "lw": width, "shrinkA": 0, "shrinkB": 0, "mutation_scale": 14},
    )
    if label:
        ax.plot([], [], color=color, label=label)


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


@figure(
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
    angle_arc(left, (0, 0), 0.3, 0, math.degrees(a), PALETTE["c1"], "α")
    left.set_title(f"c = a + bi = r (cos α + i sin α)\nr = {r1:.2f}, α = {math.degrees(a):.0f}°")

    middle = axes[1]
    _arrow(middle, (0, 0), (c1.real, c1.imag), PALETTE["c1"], f"c1 = {c1.real:.2f} {c1.imag:+.2f}i")
    _arrow(middle, (0, 0), (c2.real, c2.imag), PALETTE["c2"], f"c2 = {c2.real:.2f} {c2.imag:+.2f}i")
    angle_arc(middle, (0, 0), 0.3, 0, math.degrees(a), PALETTE["c1"], "α")
    angle_arc(middle, (0, 0), 0.5, 0, math.degrees(b), PALETTE["c2"], "β")
    middle.set_title(
        f"c1 = r1 (cos α + i sin α), c2 = r2 (cos β + i sin β)\nr2 = |c2| = {r2:.2f}, β = {math.degrees(b):.0f}°"
    )
    middle.legend(loc="lower left")

    right = axes[2]
    _arrow(right, (0, 0), (c1.real, c1.imag), PALETTE["c1"], "c1")
    _arrow(right, (0, 0), (c2.real, c2.imag), PALETTE["light"], "c2", width=1.5)
    _arrow(right, (0, 0), (product.real, product.imag), PALETTE["product"], "c1 c2", width=2.6)
    angle_arc(right, (0, 0), 0.7 * min(r1, abs(product)), math.degrees(a), math.degrees(a + b), PALETTE["c2"], "β")
    angle_arc(right, (0, 0), 0.25, 0, math.degrees(a), PALETTE["c1"], "α")
    right.set_title(
        f"c1 c2 = r1 r2 (cos(α + β) + i sin(α + β))\n|c1 c2| = {abs(product):.2f}, α + β = {math.degrees(a + b):.0f}°"
    )
    right.legend(loc="lower left")
    return fig


@figure("rotation_2d", "Rotating a shape by multiplying with cos φ + i sin φ, checked against the 2x2 matrix")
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
    phi = check_real(phi, "phi")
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
    angle_arc(ax, (0, 0), radius, start, start + math.degrees(phi), PALETTE["highlight"], "φ")
    ax.legend(loc="lower left")
    ax.set_title(f"φ = {math.degrees(phi):.0f}°, max |complex − matrix| = {difference:.1e}")
    return fig


@figure("composition_2d", "Composing rotations adds their angles: e^(iα) e^(iβ) = e^(i(α+β))")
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
    alpha = check_real(alpha, "alpha")
    beta = check_real(beta, "beta")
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
    angle_arc(ax, (0, 0), 0.3 * radius, start, start + math.degrees(alpha), PALETTE["c2"], "α")
    angle_arc(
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


def _complex_product_reference(a, b, c, d):
    """``(a + bi)(c + di) = (ac - bd) + i(ad + bc)`` as ``(real, imag)``."""
    return (a * c - b * d, a * d + b * c)


def _rotate_polygon_reference(points, phi):
    """Rotate ``points`` (n, 2) by ``phi`` about the origin: multiply by ``cos φ + i sin φ``."""
    z = points[:, 0] + 1j * points[:, 1]
    w = z * (np.cos(phi) + 1j * np.sin(phi))
    return np.stack([w.real, w.imag], axis=1)


@exercise(
    "complex_product",
    "01",
    "(a + bi)(c + di) as (real, imag), from the formula",
    _complex_product_reference,
    forbidden=(complex, np.complex64, np.complex128, np.clongdouble, complex2d.multiply),
    forbidden_modules=("cmath", "numpy.lib.scimath"),
)
def check_complex_product(complex_product, n_cases: int = 25, seed: int = 1, verbose: bool = True) -> bool:
    """Check ``complex_product(a, b, c, d) -> (real, imag)`` of ``(a + bi)(c + di)``.

    Parameters
    ----------
    complex_product : callable
        Your function: four floats in, a pair of floats out.
    n_cases : int
        Number of test cases (the first few are fixed: 1·1, i·i, ...).
    seed : int
        Seed of the random cases.
    verbose : bool
        Print the verdict.

    Returns
    -------
    bool
        True if every case agrees with the reference.
    """
    fixed = [(1.0, 0.0, 1.0, 0.0), (0.0, 1.0, 0.0, 1.0), (2.0, 3.0, 4.0, -5.0)]
    cases = make_cases(n_cases, seed, fixed, lambda rng: tuple(float(x) for x in rng.uniform(-3, 3, 4)))

    def sign_of_bd(args, expected, got):
        a, b, c, d = args
        if agree(got, (a * c + b * d, a * d + b * c)):
            return "the real part is ac − bd, because i·i = i² = −1"
        return None

    def swapped(args, expected, got):
        return "you returned (imag, real); return (real, imag)" if agree(got[::-1], expected) else None

    def imaginary_sign(args, expected, got):
        a, b, c, d = args
        if agree(got, (a * c - b * d, a * d - b * c)):
            return "the imaginary part is ad + bc (both terms positive)"
        return None

    return run(
        "complex_product",
        complex_product,
        cases,
        _complex_product_reference,
        ("a", "b", "c", "d"),
        (sign_of_bd, swapped, imaginary_sign),
        verbose,
    )


@exercise(
    "rotate_polygon",
    "01",
    "rotate (n, 2) points by φ with complex multiplication",
    _rotate_polygon_reference,
    forbidden=(complex2d.rotate, complex2d.rotation_matrix, complex2d.multiply),
)
def check_rotate_polygon(rotate_polygon, n_cases: int = 20, seed: int = 2, verbose: bool = True) -> bool:
    """Check ``rotate_polygon(points, phi) -> rotated``: points (n, 2) rotated by ``phi`` about 0.

    Parameters
    ----------
    rotate_polygon : callable
        Your function: ``points`` of shape (n, 2) and an angle in radians in, shape (n, 2) out.
    n_cases, seed, verbose
        As in :func:`check_complex_product`.

    Returns
    -------
    bool
    """
    square = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])
    fixed = [(square, np.pi / 2), (np.array([[2.0, 1.0], [0.5, -1.0], [0.0, 0.0]]), np.pi / 6)]
    cases = make_cases(
        n_cases,
        seed,
        fixed,
        lambda rng: (rng.uniform(-2, 2, (int(rng.integers(3, 8)), 2)), float(rng.uniform(-np.pi, np.pi))),
    )

    def clockwise(args, expected, got):
        points, phi = args
        if agree(got, _rotate_polygon_reference(points, -phi)):
            return "you rotated by −φ (clockwise); multiply by cos φ + i sin φ, not by its conjugate"
        return None

    def degrees(args, expected, got):
        points, phi = args
        if agree(got, _rotate_polygon_reference(points, np.radians(phi))):
            return "φ is already in radians; don't convert it"
        return None

    def unchanged(args, expected, got):
        return "the points came back unchanged" if agree(got, args[0]) else None

    return run(
        "rotate_polygon",
        rotate_polygon,
        cases,
        _rotate_polygon_reference,
        ("points", "phi"),
        (clockwise, degrees, unchanged),
        verbose,
    )


PRODUCT_FACTORS = ((2.0, 150.0), (0.5, 120.0))
"""The prediction ``product_angle``: ``z1`` and ``z2`` as (length, angle in degrees)."""


def _product_angle_reference():
    """The angle in degrees, in ``[0, 360)``, of ``z1 z2`` for :data:`PRODUCT_FACTORS`."""
    (r1, a1), (r2, a2) = PRODUCT_FACTORS
    real, imag = _complex_product_reference(
        r1 * math.cos(math.radians(a1)),
        r1 * math.sin(math.radians(a1)),
        r2 * math.cos(math.radians(a2)),
        r2 * math.sin(math.radians(a2)),
    )
    return math.degrees(math.atan2(imag, real)) % 360.0


@exercise(
    "product_angle",
    "01",
    "predict the angle of z1 z2 before multiplying",
    _product_angle_reference,
    kind="predict",
)
def check_product_angle(product_angle, verbose: bool = True) -> bool:
    """Check the prediction ``product_angle``: the angle of ``z1 z2`` in degrees.

    ``z1 = 2 (cos 150° + i sin 150°)`` and ``z2 = 0.5 (cos 120° + i sin 120°)``
    (:data:`PRODUCT_FACTORS`). Any angle equal modulo 360° (270 or -90) within half a degree is
    right.

    Parameters
    ----------
    product_angle : float
        Your prediction in degrees, or ``...`` while you think.
    verbose : bool
        Print the verdict.

    Returns
    -------
    bool

    Raises
    ------
    TypeError
        ``product_angle`` is not a number.
    """
    (r1, a1), (r2, a2) = PRODUCT_FACTORS

    def verdict(degrees):
        hints = (
            "multiplying complex numbers adds their angles (and multiplies their lengths)"
            if same_angle(degrees, a1 - a2) or same_angle(degrees, a1 * a2)
            else None,
            "that is the length |z1 z2| = |z1| |z2|; the question asks for the angle" if degrees == r1 * r2 else None,
            "the angles add up to more than 360° here; an angle and that angle ± 360° are the same direction",
        )
        return same_angle(degrees, _product_angle_reference()), hints

    return check_predicted("product_angle", product_angle, verdict, verbose)
