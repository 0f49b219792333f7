"""The orbit camera: where it looks, framing a box, orbiting."""

from __future__ import annotations

import numpy as np
import pytest

from skinlab.render.camera import Camera


def test_camera_looks_at_its_target():
    camera = Camera(azimuth=35.0, elevation=20.0, distance=3.0, target=(1.0, 2.0, 3.0))
    right, up, back = camera.basis
    assert np.allclose(np.cross(right, up), back)
    assert np.allclose(camera.eye, camera.target + 3.0 * back)
    assert np.allclose(camera.project([[1.0, 2.0, 3.0]], 200, 100), [[100.0, 50.0]])
    above = camera.project([[1.0, 2.0, 3.0] + 0.1 * up], 200, 100)[0]
    assert above[1] < 50.0
    assert np.allclose(Camera(azimuth=0, elevation=0, distance=2).eye, [0.0, 0.0, 2.0])
    assert np.allclose(Camera(azimuth=90, elevation=0, distance=2).eye, [2.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="distance"):
        Camera(distance=0)
    with pytest.raises(ValueError, match="fov"):
        Camera(fov=180)


@pytest.mark.parametrize("fit", ["box", "sphere"])
def test_camera_frame_fits_the_box(fit):
    lower, upper = np.array([-1.0, 0.0, -0.2]), np.array([1.0, 1.8, 0.2])
    camera = Camera.frame(lower, upper, azimuth=30.0, elevation=15.0, aspect=1.5, fit=fit)
    corners = np.array([[x, y, z] for x in (-1.0, 1.0) for y in (0.0, 1.8) for z in (-0.2, 0.2)])
    pixels = camera.project(corners, 300, 200)
    assert np.all(pixels >= 0) and np.all(pixels <= [300, 200])
    near, far = camera.clip_range
    depth = (corners - camera.eye) @ -camera.basis[2]
    assert near < depth.min() and depth.max() < far
    if fit == "box":  # tight: some corner lies on the margin's edge
        inset = (1 - 1 / 1.1) / 2 * np.array([300.0, 200.0])
        edges = np.concatenate([pixels.min(axis=0) - inset, [300.0, 200.0] - inset - pixels.max(axis=0)])
        assert np.isclose(edges.min(), 0.0, atol=1e-6)


def test_camera_orbit():
    camera = Camera(azimuth=170.0, elevation=80.0).orbit(20.0, 30.0)
    assert np.isclose(camera.azimuth, -170.0) and camera.elevation == 89.0
