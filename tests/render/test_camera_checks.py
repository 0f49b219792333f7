"""A Camera checks its fields whenever they are set, not only on construction."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from skinlab.render.camera import Camera


@pytest.mark.parametrize(
    ("field", "value", "error", "message"),
    [
        ("distance", float("nan"), ValueError, "distance: must be finite"),
        ("distance", -5.0, ValueError, "distance: must be > 0"),
        ("fov", 500.0, ValueError, "fov: must be between 0 and 180"),
        ("azimuth", float("inf"), ValueError, "azimuth: must be finite"),
        ("elevation", "up", TypeError, "elevation: expected a number"),
        ("target", [0.0, np.nan, 0.0], ValueError, "target: contains NaN"),
        ("target", [0.0, 1.0], ValueError, "target: expected shape"),
        ("near", 0.0, ValueError, "near: must be > 0"),
        ("far", 0.5, ValueError, "far: far must be larger than near, got near 1.0 and far 0.5"),
        ("near", 20.0, ValueError, "near: far must be larger than near, got near 20.0 and far 10.0"),
    ],
)
def test_assigning_a_bad_value_raises_and_keeps_the_camera(field, value, error, message):
    camera = Camera(distance=3.0, near=1.0, far=10.0)
    before = camera.view_matrix(), camera.projection_matrix()
    with pytest.raises(error, match=message):
        setattr(camera, field, value)
    np.testing.assert_array_equal(camera.view_matrix(), before[0])
    np.testing.assert_array_equal(camera.projection_matrix(), before[1])


def test_a_valid_assignment_moves_the_camera_as_a_new_one_would():
    camera = Camera(azimuth=10.0, distance=3.0)
    camera.azimuth, camera.distance, camera.target = 90, 5, (1, 2, 3)
    np.testing.assert_allclose(camera.eye, Camera(azimuth=90.0, distance=5.0, target=[1, 2, 3]).eye)
    assert isinstance(camera.distance, float)


def test_the_target_is_a_read_only_copy_and_replace_checks_too():
    given = np.array([1.0, 2.0, 3.0])
    camera = Camera(target=given)
    given[0] = np.nan
    assert np.isfinite(camera.eye).all()
    with pytest.raises(ValueError, match="read-only"):
        camera.target[0] = np.nan
    with pytest.raises(ValueError, match="fov: must be between"):
        dataclasses.replace(camera, fov=-1.0)
