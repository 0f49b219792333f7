"""Loose bone-name matching (skinlab.core.retarget.bone_key, match_bone_names, resolve_names)."""

import pytest

from skinlab.core.retarget import bone_key, match_bone_names, resolve_names


@pytest.mark.parametrize(
    "spellings",
    [
        ["mixamorig:LeftForeArm", "forearm_l", "ForeArm.L", "Armature|L_ForeArm", "left_fore_arm", "FOREARM_LEFT"],
        ["RightUpLeg", "mixamorig1:RightUpLeg", "up_leg.R", "R_UpLeg", "Bip01 R UpLeg"],
        ["Spine1", "spine_01", "mixamorig:Spine1", "DEF-spine.001"],
        ["Hips", "hips", "mixamorig:Hips"],
    ],
)
def test_spellings_of_one_bone_share_a_key(spellings):
    assert len({bone_key(name) for name in spellings}) == 1


@pytest.mark.parametrize(
    "a, b",
    [
        ("LeftHand", "RightHand"),
        ("hand_l", "hand_r"),
        ("Spine1", "Spine2"),
        ("LeftArm", "Arm"),
        ("Left", "Right"),
        ("Deform", "orm"),  # a word that starts like a rig prefix keeps it
        ("organ", "an"),
    ],
)
def test_different_bones_keep_different_keys(a, b):
    assert bone_key(a) != bone_key(b)


def test_names_pair_exactly_first_then_loosely_one_to_one():
    source = ["mixamorig:Hips", "mixamorig:LeftArm", "Head", "head", "Tail"]
    target = ["hips", "arm_l", "head", "arm_r"]
    # "Head" and "head" share a key in the source: only the exact "head" pairs, "Head" stays unmatched
    assert match_bone_names(source, target) == {"mixamorig:Hips": "hips", "mixamorig:LeftArm": "arm_l", "head": "head"}
    assert match_bone_names(["a", "b"], ["c"]) == {}


def test_a_map_is_applied_in_the_skeletons_own_spelling():
    names = {"LeftArm": "upper_arm_l", "RightArm": "upper_arm_r", "Tail": "tail"}
    found = resolve_names(names, ["mixamorig:LeftArm", "mixamorig:RightArm"], ["upper_arm_l", "UPPER_ARM_R"])
    assert found == {"mixamorig:LeftArm": "upper_arm_l", "mixamorig:RightArm": "UPPER_ARM_R"}
    # two map entries onto one bone: the first wins, the map stays one to one
    assert resolve_names({"a": "x", "b": "x"}, ["a", "b"], ["x"]) == {"a": "x"}
