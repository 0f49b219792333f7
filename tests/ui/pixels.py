"""The panels' images as numpy arrays, for the ui tests.

A module, not conftest.py: the tests call these as functions.
"""

from __future__ import annotations

import io

import numpy as np
from PIL import Image


def decode(data: bytes) -> np.ndarray:
    """PNG/JPEG bytes -> (h, w, c) uint8."""
    return np.array(Image.open(io.BytesIO(data)))


def coverage(image: np.ndarray) -> float:
    """Fraction of pixels that differ from the white background."""
    return float(np.mean(np.any(image[..., :3].astype(int) < 245, axis=-1)))


def changed_fraction(a: np.ndarray, b: np.ndarray) -> float:
    """Fraction of pixels whose red, green or blue differs by more than 24 between ``a`` and ``b``."""
    return float(np.mean(np.any(np.abs(a[..., :3].astype(int) - b[..., :3].astype(int)) > 24, axis=-1)))
