"""Leakage, joint quality and smoothness of bindings, on cases whose answer is known."""

import numpy as np
import pytest
from test_weights import two_bone_bar, two_separate_legs

import skinlab
from skinlab import models
from skinlab.core.weights import quality as wq


def test_weight_matrix_places_each_weight_at_its_bone():
    mesh, skeleton, _ = two_bone_bar()
    binding = skinlab.bind(mesh, skeleton, bones_per_vertex=2)
    matrix = wq.weight_matrix(binding)
    for bone in range(2):
        np.testing.assert_array_equal(matrix[:, bone], binding.bone_weights(bone))


def test_leakage_between_separate_legs():
    mesh, skeleton, _ = two_separate_legs()
    straight = skinlab.bind(mesh, skeleton, method="distance")
    heat = skinlab.bind(mesh, skeleton, method="heat")
    part, others = ("thigh_l", "shin_l"), ("thigh_r", "shin_r")
    assert wq.leakage(straight, part, others) > 0.05
    assert wq.leakage(heat, part, others) < 1e-12


def test_leakage_errors():
    mesh, skeleton, _ = two_bone_bar()
    skeleton.add_bone("antenna", parent="bone1", length=5.0, rotation=(0.0, 0.0, 0.0, 1.0))
    binding = skinlab.bind(mesh, skeleton)
    with pytest.raises(ValueError, match=r"part: no bones called \['knee'\]"):
        wq.leakage(binding, ["knee"], ["bone1"])
    with pytest.raises(ValueError, match=r"others: no bones called \['knee'\]"):
        wq.leakage(binding, ["bone1"], ["knee"])
    with pytest.raises(ValueError, match=r"part: no vertex has its nearest bone among \['antenna'\]"):
        wq.leakage(binding, ["antenna"], ["bone1"])
    with pytest.raises(TypeError, match="binding: expected Binding"):
        wq.leakage(mesh, ["bone0"], ["bone1"])


def test_largest_weight_jump_is_one_across_a_hard_border_and_less_for_heat():
    mesh, skeleton, _ = two_bone_bar()
    hard = skinlab.bind(mesh, skeleton, bones_per_vertex=1)
    assert wq.largest_weight_jump(hard) == 1.0
    heat = wq.largest_weight_jump(skinlab.bind(mesh, skeleton, method="heat"))
    # the bar's rings are 0.1 apart; heat changes by at most about a ring's share of the blend
    assert 0.0 < heat < 0.5


def test_largest_weight_jump_of_one_bone_is_zero():
    skeleton = skinlab.Skeleton()
    skeleton.add_bone("only")
    mesh = skinlab.Mesh([[1, 0, 0], [0, 1, 1], [0, 0, 1], [1, 1, 1]], [[0, 1, 2], [0, 3, 1]])
    assert wq.largest_weight_jump(skinlab.bind(mesh, skeleton)) == 0.0


def test_joint_quality_shows_the_candy_wrapper_for_lbs_only():
    mesh, skeleton = models.tube()
    binding = skinlab.bind(mesh, skeleton)
    lbs = wq.joint_quality(binding, skeleton, "bone1", bends=[0.0], twists=[90.0, 180.0], skinning="lbs")
    dqs = wq.joint_quality(binding, skeleton, "bone1", bends=[0.0], twists=[90.0, 180.0], skinning="dqs")
    assert lbs.twists == (90.0, 180.0)
    assert lbs.twist_radius[1] < 0.2 < lbs.twist_radius[0] and dqs.twist_radius[1] > 0.9
    assert lbs.bend_volume[0] == pytest.approx(1.0) and lbs.bend_radius[0] == pytest.approx(1.0)


@pytest.fixture(scope="module")
def small_report():
    mesh, skeleton = models.humanoid(3000)
    return wq.weight_report(mesh, skeleton, parts=models.HUMANOID_PARTS)


def test_report_heat_and_geodesic_stop_the_calf_leak(small_report):
    calf = small_report.leaks[("calf_l", ("leg_r",))]
    assert calf["distance"] > 0.005
    assert calf["heat"] < calf["distance"] / 10 and calf["geodesic"] < calf["distance"] / 10


def test_report_table_lists_every_leak_joint_and_method(small_report):
    table = small_report.table()
    for method in skinlab.BIND_METHODS:
        assert method in table.splitlines()[2]
    for part, others in models.HUMANOID_PARTS.leaks:
        assert f"| {part} -> {' + '.join(others)} |" in table
    for joint, _, _ in models.HUMANOID_PARTS.joints:
        assert f"| {joint}, DQS, twist min radius |" in table
    assert (
        small_report.joints[("knee", "dqs")]["heat"].twist_radius
        > small_report.joints[("knee", "lbs")]["heat"].twist_radius
    )


def test_body_parts_is_a_mapping_of_parts_to_bones_that_checks_its_leaks():
    parts = wq.BodyParts({"leg_l": ["thigh_l", "shin_l"], "leg_r": ("thigh_r",)}, leaks=[("leg_l", ["leg_r"])])
    assert dict(parts) == {"leg_l": ("thigh_l", "shin_l"), "leg_r": ("thigh_r",)}
    assert parts.leaks == (("leg_l", ("leg_r",)),) and parts.joints == ()
    with pytest.raises(ValueError, match=r"leaks: no parts called \['arm'\]"):
        wq.BodyParts({"leg_l": ("thigh_l",)}, leaks=[("leg_l", ("arm",))])


def test_humanoid_parts_name_only_bones_of_the_humanoid():
    _, skeleton = models.humanoid(500)
    parts = models.HUMANOID_PARTS
    assert {b for bones in parts.values() for b in bones} <= set(skeleton.names)
    assert {bone for _, bone, _ in parts.joints} <= set(skeleton.names)
    # every bone but the girdle's belongs to the torso, an arm or a leg
    limbs = {b for part in ("torso", "arm_l", "arm_r", "leg_l", "leg_r") for b in parts[part]}
    assert set(skeleton.names) - limbs == {"clavicle_l", "clavicle_r", "pelvis_l", "pelvis_r"}


def test_a_report_on_a_body_that_is_not_the_humanoid():
    mesh, skeleton, _ = two_separate_legs()
    legs = wq.BodyParts(
        {"leg_l": ("thigh_l", "shin_l"), "leg_r": ("thigh_r", "shin_r")},
        leaks=[("leg_l", ("leg_r",))],
        joints=[("knee", "shin_l", -1.0)],
        name="pair of legs",
    )
    report = wq.weight_report(mesh, skeleton, ("distance", "heat"), bends=(45.0,), twists=(90.0,), parts=legs)
    straight = skinlab.bind(mesh, skeleton)
    leak = report.leaks[("leg_l", ("leg_r",))]
    assert (
        leak["distance"] == pytest.approx(wq.leakage(straight, legs["leg_l"], legs["leg_r"])) and leak["heat"] < 1e-12
    )
    assert set(report.joints) == {("knee", "lbs"), ("knee", "dqs")}
    assert "vertex pair of legs" in report.table().splitlines()[0]
    with pytest.raises(TypeError, match="parts"):
        wq.weight_report(mesh, skeleton, ("distance",), parts=dict(legs))


def test_the_old_module_gives_the_humanoid_parts_from_models():
    import importlib
    import sys

    from skinlab.models import HUMANOID_PARTS

    sys.modules.pop("skinlab.core.weight_quality", None)
    with pytest.warns(DeprecationWarning, match="skinlab.core.weight_quality is deprecated"):
        old = importlib.import_module("skinlab.core.weight_quality")
    assert old.HUMANOID_PARTS is HUMANOID_PARTS
    assert old.LEAKS == HUMANOID_PARTS.leaks and old.JOINTS == HUMANOID_PARTS.joints
    with pytest.raises(AttributeError, match="FINGERS_X"):
        old.FINGERS_X  # noqa: B018


def test_a_report_without_parts_warns_and_measures_the_humanoids_parts():
    mesh, skeleton = models.humanoid(3000)
    with pytest.warns(DeprecationWarning, match="pass parts=skinlab.models.HUMANOID_PARTS"):
        old = wq.weight_report(mesh, skeleton, ("distance",), bends=(45.0,), twists=(90.0,))
    new = wq.weight_report(mesh, skeleton, ("distance",), bends=(45.0,), twists=(90.0,), parts=models.HUMANOID_PARTS)
    assert old.leaks.keys() == new.leaks.keys() and old.joints.keys() == new.joints.keys()
    assert all(old.leaks[key] == new.leaks[key] for key in new.leaks)
