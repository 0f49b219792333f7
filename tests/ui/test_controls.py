"""Pose and binding controls without a browser: the quaternion readout, slider moves, the binding cache."""

from __future__ import annotations

import numpy as np
import pytest

from skinlab import joint_rotation
from skinlab import quaternion as quat
from skinlab.ui import BindingCache, BindingControls, PoseControls, format_quaternion


def test_format_quaternion_is_w_first_without_negative_zero():
    assert format_quaternion([1.0, -0.0, 0.0004, -0.25]) == "(1.000, 0.000, 0.000, -0.250)"


def test_readout_shows_the_composed_quaternion(tube):
    _, skeleton = tube
    controls = PoseControls(skeleton, bones=["bone1"])
    controls.set_angles("bone1", bend_x=20.0, bend_z=10.0, twist=-35.0)
    expected = joint_rotation(skeleton.rotation("bone1"), 20.0, 10.0, -35.0)
    np.testing.assert_allclose(controls.rotation("bone1"), expected)
    html = controls.readouts["bone1"].value
    assert format_quaternion(expected) in html
    assert format_quaternion(skeleton.rotation("bone1")) in html
    rotations = controls.rotations()
    np.testing.assert_allclose(rotations[skeleton.index("bone1")], expected)
    np.testing.assert_allclose(rotations[skeleton.index("bone0")], skeleton.rotation("bone0"))
    posed = skeleton.copy()
    posed.set_rotation("bone1", expected)
    np.testing.assert_allclose(controls.pose().tails, posed.forward_kinematics().tails, atol=1e-12)


def test_rotations_follow_every_slider_move_of_every_bone(tube):
    _, skeleton = tube
    bones = ["bone1", "bone2"]
    controls = PoseControls(skeleton, bones=bones)
    rng = np.random.default_rng(4)
    for step in range(16):
        bone = bones[step % 2]
        if step % 4 == 3:  # a single slider, moved back to where it was two steps ago
            slider = controls.sliders[bone]["twist"]
            slider.value = slider.value + 5.0
            slider.value = slider.value - 5.0
        else:
            controls.set_angles(bone, *rng.uniform(-170.0, 170.0, 3).round())
        rotations = controls.rotations()
        for name in bones:
            expected = joint_rotation(skeleton.rotation(name), *controls.angles(name))
            np.testing.assert_allclose(rotations[skeleton.index(name)], expected, atol=1e-12)
            np.testing.assert_allclose(controls.rotation(name), expected, atol=1e-12)
        rotations[:] = 0.0  # the caller's array is a copy
        np.testing.assert_allclose(quat.norm(controls.rotations()), 1.0)


def test_pose_controls_reject_unknown_bones(tube):
    _, skeleton = tube
    with pytest.raises(KeyError, match="nose"):
        PoseControls(skeleton, bones=["nose"])


def test_observers_run_once_per_set_angles_and_reset(tube):
    _, skeleton = tube
    controls = PoseControls(skeleton)
    calls = []
    controls.observe(lambda: calls.append(1))
    controls.set_angles("bone1", 10.0, 20.0, 30.0)
    controls.reset()
    assert len(calls) == 2
    assert controls.angles("bone1") == (0.0, 0.0, 0.0)


def test_binding_controls_ranges_and_colour_spec():
    controls = BindingControls(["a", "b"], exponent=2.0)
    assert controls.exponent.min == -2 and controls.exponent.max == 3 and controls.exponent.base == 2
    assert 2.0**controls.exponent.min == 0.25 and 2.0**controls.exponent.max == 8.0
    stops = 2.0 ** np.arange(controls.exponent.min, controls.exponent.max + 1e-9, controls.exponent.step)
    for thesis_exponent in (0.5, 1.0, 2.0):
        assert thesis_exponent in stops
    assert controls.weight_bone.disabled
    controls.color.value = "weight"
    controls.weight_bone.value = "b"
    assert not controls.weight_bone.disabled
    assert controls.color_spec() == ("weight", "b")
    assert controls.options()["bones_per_vertex"] == 4


def test_binding_cache_memoises_by_k_and_exponent(tube):
    mesh, skeleton = tube
    cache = BindingCache(mesh, skeleton, maxsize=2)
    a = cache.get(2, 1.0)
    assert cache.get(2, 1.0000000000001) is a
    b = cache.get(4, 2.0)
    assert (a.bones_per_vertex, a.exponent, b.bones_per_vertex) == (2, 1.0, 3)
    cache.get(1, 0.5)
    assert len(cache) == 2
    assert cache.get(2, 1.0) is not a
    assert (cache.hits, cache.misses) == (1, 4)


def test_binding_cache_keys_on_the_method(tube):
    mesh, skeleton = tube
    cache = BindingCache(mesh, skeleton)
    distance, heat = cache.get(4, 2.0), cache.get(4, 2.0, "heat")
    assert (distance.method, heat.method) == ("distance", "heat")
    assert not np.array_equal(distance.weights, heat.weights)
    assert cache.get(4, 0.5, "heat") is heat  # bone heat has no exponent
    assert cache.get(4, 2.0, "geodesic").method == "geodesic"
    with pytest.raises(ValueError, match="method: expected one of 'distance', 'geodesic', 'heat', got 'bbw'"):
        cache.get(4, 2.0, "bbw")


def test_binding_controls_method_dropdown_disables_the_exponent_for_heat():
    controls = BindingControls(["a", "b"], method="geodesic")
    assert controls.options()["method"] == "geodesic" and not controls.exponent.disabled
    seen = []
    controls.observe(lambda: seen.append(controls.options()["method"]))
    controls.method.value = "heat"
    assert controls.exponent.disabled and seen == ["heat"]
    with pytest.raises(ValueError, match="method: expected one of"):
        BindingControls(["a"], method="nearest")
