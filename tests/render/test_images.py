"""Saving and encoding rendered images: PNG round trip, figure formats with their dpi, in-memory PNG and JPEG."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from skinlab.render.images import encode_image, save_figure_image, save_png


def test_save_png_round_trips(tmp_path, renderer, tube):
    image = renderer.render(tube[0], background=(1, 1, 1, 0))
    path = save_png(image, tmp_path / "frame.png")
    assert np.array_equal(np.asarray(Image.open(path)), image)
    assert [p.name for p in tmp_path.iterdir()] == ["frame.png"]
    with pytest.raises(TypeError, match="uint8"):
        save_png(image.astype(float), tmp_path / "bad.png")
    with pytest.raises(FileNotFoundError):
        save_png(image, tmp_path / "missing" / "frame.png")


@pytest.mark.parametrize("suffix", [".png", ".jpg", ".pdf", ".svg"])
def test_save_figure_image(tmp_path, renderer, tube, suffix):
    image = renderer.render(tube[0], background=(1, 1, 1, 0))
    path = save_figure_image(image, tmp_path / f"figure{suffix}", dpi=300)
    assert path.stat().st_size > 1000
    if suffix in (".png", ".jpg"):
        with Image.open(path) as saved:
            assert saved.size == (256, 256)
            assert round(saved.info["dpi"][0]) == 300
    if suffix == ".jpg":
        assert np.asarray(Image.open(path))[0, 0].tolist() == [255, 255, 255]
    with pytest.raises(ValueError, match="unsupported"):
        save_figure_image(image, tmp_path / "figure.bmp")


def test_encode_image():
    image = np.zeros((4, 6, 4), np.uint8)
    assert encode_image(image).startswith(b"\x89PNG")
    assert encode_image(image, "jpeg").startswith(b"\xff\xd8")
    with pytest.raises(ValueError, match="format"):
        encode_image(image, "gif")
