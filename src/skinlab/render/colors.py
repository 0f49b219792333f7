"""The colours of skinlab's images: the influence palette and the weight heat map.

The shader gets :func:`bone_colors` and :data:`WEIGHT_RAMP` as uniforms; the functions here
compute the same colours in numpy, for legends, colour bars and tests.
"""

from __future__ import annotations

import functools

import numpy as np

from skinlab.core.validation import as_float_array, check_int

__all__ = ["WEIGHT_RAMP", "bone_colors", "weight_colors"]

WEIGHT_RAMP = np.array(
    [
        [0.16, 0.23, 0.62],
        [0.16, 0.62, 0.82],
        [0.33, 0.76, 0.38],
        [0.98, 0.81, 0.26],
        [0.86, 0.22, 0.17],
    ]
)
"""Heat-map colours (sRGB in 0..1, shape (5, 3)) at weights 0, 1/4, 1/2, 3/4 and 1,
interpolated linearly in between: blue (no influence) to red (full influence)."""

_BASE_PALETTE = (
    np.array(
        [
            [0x4E, 0x79, 0xA7],
            [0xF2, 0x8E, 0x2B],
            [0x59, 0xA1, 0x4F],
            [0xE1, 0x57, 0x59],
            [0xB0, 0x7A, 0xA1],
            [0xED, 0xC9, 0x48],
            [0x49, 0x98, 0x94],
            [0xFF, 0x9D, 0x9A],
            [0x9D, 0x76, 0x60],
            [0xA0, 0xCB, 0xE8],
            [0xFF, 0xBE, 0x7D],
            [0x8C, 0xD1, 0x7D],
            [0xD3, 0x72, 0x95],
            [0xB6, 0x99, 0x2D],
            [0x86, 0xBC, 0xB6],
            [0xD4, 0xA6, 0xC8],
            [0xF1, 0xCE, 0x63],
            [0xD7, 0xB5, 0xA6],
        ]
    )
    / 255.0
)


def bone_colors(n: int) -> np.ndarray:
    """The palette of the influence view: one distinct colour per bone.

    Parameters
    ----------
    n : int
        Number of bones, >= 0.

    Returns
    -------
    numpy.ndarray, shape (n, 3)
        sRGB in 0..1; bone ``i`` gets row ``i``. The first 18 are hand-picked (Tableau 20
        without the greys), further ones step the hue by the golden angle.
    """
    return _palette(check_int(n, "n", low=0)).copy()


@functools.lru_cache(maxsize=16)
def _palette(n: int) -> np.ndarray:
    """:func:`bone_colors`, computed once per ``n`` (every frame with bones shown needs it), read-only."""
    colors = [_BASE_PALETTE[i] for i in range(min(n, len(_BASE_PALETTE)))]
    for i in range(len(_BASE_PALETTE), n):
        hue = (i * 0.618033988749895) % 1.0
        saturation = 0.55 if i % 2 else 0.40
        value = 0.80 if i % 3 else 0.92
        colors.append(_hsv_to_rgb(hue, saturation, value))
    palette = np.array(colors, dtype=np.float64).reshape(n, 3)
    palette.flags.writeable = False
    return palette


def _hsv_to_rgb(h: float, s: float, v: float) -> np.ndarray:
    k = (np.array([5.0, 3.0, 1.0]) + h * 6.0) % 6.0
    return v - v * s * np.clip(np.minimum(k, 4.0 - k), 0.0, 1.0)


def weight_colors(weights) -> np.ndarray:
    """The heat-map colours of the ``("weight", bone)`` view, computed as the shader does.

    Parameters
    ----------
    weights : array_like, shape (...)
        Weights, clipped to 0..1.

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        sRGB in 0..1, interpolated in :data:`WEIGHT_RAMP` (for colour bars and legends).
    """
    x = np.clip(as_float_array(weights, "weights"), 0.0, 1.0) * 4.0
    i = np.minimum(x.astype(np.int64), 3)
    t = (x - i)[..., None]
    return WEIGHT_RAMP[i] * (1.0 - t) + WEIGHT_RAMP[i + 1] * t
