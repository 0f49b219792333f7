"""The shipped sample rigs and clips (skinlab.models.samples), loaded by name."""

import pytest

import skinlab
from skinlab.models import samples


def test_the_samples_are_the_models_layers_and_the_flat_name_is_the_same_function():
    assert skinlab.models.sample is samples.sample
    assert skinlab.sample is samples.sample
    assert samples.DATA == skinlab.models.sample_path("fox").parent
    assert samples.DATA.parts[-2:] == ("models", "data")


def test_a_gltf_sample_is_a_rig_and_a_bvh_sample_a_skeleton_and_its_motion():
    rig = skinlab.models.sample("simple_skin")
    assert isinstance(rig, skinlab.Rig) and rig.skeleton.n_bones == 2
    skeleton, motion = skinlab.models.sample("bvh_example")
    assert isinstance(skeleton, skinlab.Skeleton) and isinstance(motion, skinlab.SkeletonAnimation)
    assert motion.names == skeleton.names


def test_an_unknown_sample_name_is_a_value_error_naming_the_argument():
    with pytest.raises(ValueError, match="name: expected one of"):
        skinlab.models.sample("dragon")
    with pytest.raises(ValueError, match="name: expected one of"):
        skinlab.models.sample_path("dragon")
