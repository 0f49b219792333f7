"""Image files: rendered frames as PNG/JPEG bytes or files, and matplotlib figures exported.

Images are numpy ``(height, width, 4)`` uint8 arrays (or ``(h, w)``, ``(h, w, 3)``), top row
first, straight alpha, as :meth:`skinlab.render.renderer.Renderer.render` returns them. Every
file is written atomically (a temporary file in the same folder, renamed over the target).
Pillow and matplotlib are imported when a function needs them, not with this module.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from skinlab.core._io import atomic_write_bytes
from skinlab.core.validation import check_choice, check_instance, check_int, check_real

__all__ = ["FIGURE_FORMATS", "encode_image", "export_figure", "save_figure_image", "save_png"]

FIGURE_FORMATS = ("png", "svg", "pdf")
"""The formats :func:`export_figure` writes."""

# Metadata that would make files differ from run to run (tool version, date) is left out.
_FIGURE_METADATA = {"png": {"Software": None}, "svg": {"Date": None}, "pdf": {"CreationDate": None}}


def _check_image(image) -> np.ndarray:
    image = np.asarray(image)
    if image.dtype != np.uint8:
        raise TypeError(f"image: expected a uint8 array, got dtype {image.dtype}")
    if image.ndim not in (2, 3) or (image.ndim == 3 and image.shape[2] not in (1, 3, 4)) or 0 in image.shape:
        raise ValueError(f"image: expected shape (h, w), (h, w, 3) or (h, w, 4), got {image.shape}")
    return image[..., 0] if image.ndim == 3 and image.shape[2] == 1 else image


def encode_image(image, format: str = "png", quality: int = 90, dpi: float | None = None) -> bytes:
    """Encode an image as PNG or JPEG bytes (e.g. for an ``ipywidgets.Image``).

    Parameters
    ----------
    image : numpy.ndarray, shape (h, w), (h, w, 3) or (h, w, 4), uint8
        Top row first.
    format : {"png", "jpeg", "jpg"}
        JPEG has no alpha: a transparent image is composited over white.
    quality : int
        JPEG quality 1..95.
    dpi : float, optional
        Resolution stored in the file's metadata, > 0.

    Returns
    -------
    bytes
    """
    from PIL import Image

    image = _check_image(image)
    format = check_choice(format.lower() if isinstance(format, str) else format, "format", ("png", "jpeg", "jpg"))
    format = "jpeg" if format == "jpg" else format
    quality = check_int(quality, "quality", low=1, high=95)
    if format == "jpeg" and image.ndim == 3 and image.shape[2] == 4:
        alpha = image[..., 3:4].astype(np.float32) / 255.0
        image = np.rint(image[..., :3] * alpha + 255.0 * (1.0 - alpha)).astype(np.uint8)
    options = {}
    if dpi is not None:
        dpi = check_real(dpi, "dpi", positive=True)
        options["dpi"] = (dpi, dpi)
    if format == "jpeg":
        options["quality"] = quality
    buffer = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(image)).save(buffer, format=format.upper(), **options)
    return buffer.getvalue()


def save_png(image, path) -> Path:
    """Write an image to a PNG file atomically (temporary file, then rename).

    Parameters
    ----------
    image : numpy.ndarray, shape (h, w), (h, w, 3) or (h, w, 4), uint8
    path : str or os.PathLike

    Returns
    -------
    pathlib.Path
    """
    return atomic_write_bytes(path, encode_image(image, "png"))


def save_figure_image(image, path, dpi: float = 300) -> Path:
    """Save a rendered image for a document, atomically, with its print resolution.

    Parameters
    ----------
    image : numpy.ndarray, shape (h, w, 3) or (h, w, 4), uint8
    path : str or os.PathLike
        ``.png`` (keeps alpha), ``.jpg``/``.jpeg`` (over white), or ``.pdf``/``.svg``/``.eps``
        (the pixels embedded by matplotlib, at ``dpi``: the page is ``w / dpi`` inches wide).
    dpi : float
        Dots per inch, > 0.

    Returns
    -------
    pathlib.Path
    """
    image = _check_image(image)
    path = Path(path)
    dpi = check_real(dpi, "dpi", positive=True)
    suffix = path.suffix.lower()
    if suffix == ".png":
        return atomic_write_bytes(path, encode_image(image, "png", dpi=dpi))
    if suffix in (".jpg", ".jpeg"):
        return atomic_write_bytes(path, encode_image(image, "jpeg", quality=95, dpi=dpi))
    if suffix in (".pdf", ".svg", ".eps"):
        from matplotlib.figure import Figure

        height, width = image.shape[:2]
        figure = Figure(figsize=(width / dpi, height / dpi), dpi=dpi)
        figure.figimage(image, resize=False)
        buffer = io.BytesIO()
        figure.savefig(buffer, format=suffix[1:], dpi=dpi, transparent=True)
        return atomic_write_bytes(path, buffer.getvalue())
    raise ValueError(f"path: unsupported file type {suffix!r}; use .png, .jpg, .jpeg, .pdf, .svg or .eps")


def export_figure(fig, path_stem, formats=FIGURE_FORMATS, dpi: int = 150) -> list[Path]:
    """Save a matplotlib figure in several formats, each file written atomically.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path_stem : str or os.PathLike
        Path without extension, e.g. ``"figures/01_complex_plane"``; ``.png``, ``.svg`` and
        ``.pdf`` are appended. Missing folders are created.
    formats : str or sequence of str
        Any of :data:`FIGURE_FORMATS`, at least one.
    dpi : int
        Resolution of raster output (PNG), 10..1200.

    Returns
    -------
    list of pathlib.Path
        The written files, in the order of ``formats``. The files carry no date or tool
        version, so exporting the same figure twice gives the same bytes.
    """
    import matplotlib
    from matplotlib.figure import Figure

    check_instance(fig, "fig", Figure)
    formats = (formats,) if isinstance(formats, str) else tuple(formats)
    if not formats:
        raise ValueError(f"formats: choose at least one of {list(FIGURE_FORMATS)}")
    for fmt in formats:
        check_choice(fmt, "formats", FIGURE_FORMATS)
    dpi = check_int(dpi, "dpi", low=10, high=1200)
    stem = Path(path_stem)
    if not stem.name:
        raise ValueError(f"path_stem: needs a file name, got {str(path_stem)!r}")
    stem.parent.mkdir(parents=True, exist_ok=True)
    written = []
    for fmt in formats:
        buffer = io.BytesIO()
        with matplotlib.rc_context({"svg.hashsalt": "skinlab"}):
            fig.savefig(buffer, format=fmt, dpi=dpi, metadata=_FIGURE_METADATA[fmt])
        written.append(atomic_write_bytes(stem.parent / f"{stem.name}.{fmt}", buffer.getvalue()))
    return written
