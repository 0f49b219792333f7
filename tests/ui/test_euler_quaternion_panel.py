"""EulerQuaternionPanel: Euler and quaternion sliders on one bone, kept in step; gimbal lock."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.figure import Figure

from skinlab import quaternion as quat
from skinlab.core.testing import assert_quaternions_equal
from skinlab.ui import EulerQuaternionPanel


def tip_figure(rotation, euler):
    """A small figure of the rotated bone tip (the panel's test needs no course layer)."""
    figure = Figure(figsize=(2, 2))
    figure.add_subplot().plot(*quat.rotate([0.0, 1.0, 0.0], rotation)[:2], "o")
    return figure


@pytest.fixture
def panel(tmp_path):
    panel = EulerQuaternionPanel(tip_figure, yaw=30.0, pitch=20.0, roll=-15.0, export_dir=tmp_path, idle_delay=0.05)
    yield panel
    panel.close()


def test_quaternion_sliders_follow_the_euler_sliders(panel):
    expected = quat.from_euler(*np.radians([30.0, 20.0, -15.0]))
    assert_quaternions_equal(panel.quaternion_rotation(), expected, atol=1e-9)
    panel.euler_sliders["roll"].value = 70.0
    assert_quaternions_equal(panel.quaternion_rotation(), quat.from_euler(*np.radians([30.0, 20.0, 70.0])), atol=1e-9)
    assert panel.wait(20)
    assert bytes(panel.image.value).startswith(b"\x89PNG")


def test_euler_sliders_follow_the_quaternion_sliders(panel):
    panel.quaternion_sliders["azimuth"].value = 90.0  # axis +x
    panel.quaternion_sliders["elevation"].value = 0.0
    panel.quaternion_sliders["angle"].value = 50.0
    assert_quaternions_equal(panel.euler_rotation(), quat.from_axis_angle([1.0, 0.0, 0.0], np.radians(50.0)), atol=1e-9)
    yaw, pitch, roll = (panel.euler_sliders[k].value for k in ("yaw", "pitch", "roll"))
    np.testing.assert_allclose([yaw, pitch, roll], [0.0, 50.0, 0.0], atol=1e-9)


def test_at_pitch_90_yaw_and_roll_give_one_family_of_rotations(panel):
    panel.euler_sliders["pitch"].value = 90.0
    panel.euler_sliders["yaw"].value = 40.0
    panel.euler_sliders["roll"].value = 10.0
    locked = panel.euler_rotation()
    panel.euler_sliders["yaw"].value = 70.0
    panel.euler_sliders["roll"].value = 40.0  # yaw and roll both +30°: they cancel at pitch +90°
    assert_quaternions_equal(panel.euler_rotation(), locked, atol=1e-9)
    assert_quaternions_equal(panel.quaternion_rotation(), locked, atol=1e-9)
    panel.euler_sliders["pitch"].value = 60.0
    moved = panel.euler_rotation()
    panel.euler_sliders["yaw"].value = 40.0
    panel.euler_sliders["roll"].value = 10.0
    assert not np.allclose(np.abs(moved @ panel.euler_rotation()), 1.0, atol=1e-6)


def test_panel_exports_what_it_shows(panel, tmp_path):
    assert panel.wait(20)
    (path,) = panel.export()
    assert path.parent == tmp_path.resolve()
    assert path.read_bytes().startswith(b"\x89PNG")


def test_draw_must_be_callable():
    with pytest.raises(TypeError, match="draw"):
        EulerQuaternionPanel("gimbal_view")
