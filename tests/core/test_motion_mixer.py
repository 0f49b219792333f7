"""The mixer (skinlab.core.motion): cross-fades, additive layers, masks, phase sync, root motion, baking."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import skinlab
from skinlab import models
from skinlab import quaternion as Q
from skinlab.core.animation import SkeletonAnimation
from skinlab.core.motion import curves, foot_skate, root_motion
from skinlab.core.motion.clip import Clip, gait_span, retimed
from skinlab.core.motion.mixer import Mixer, bone_mask, crossfade_weight
from skinlab.core.testing import assert_quaternions_equal, random_unit_quaternions
from skinlab.models import CMU_FEET


@pytest.fixture(scope="module")
def clips():
    """The humanoid's skeleton, its walk and a wave of another length."""
    skeleton = models.humanoid_skeleton()
    return skeleton, models.walk_cycle(skeleton), models.wave(skeleton, duration=0.8)


@pytest.fixture(scope="module")
def cmu():
    rig = models.sample("cmu_walk", scale=0.056444)
    t_pose = rig.skeleton.copy()
    rig.animation.apply(t_pose, rig.animation.times[0], loop=False)
    return t_pose, rig.animation


def test_crossfade_weight_is_a_smoothstep_from_start_to_end():
    t = np.array([-1.0, 0.5, 1.0, 1.5, 2.0, 9.0])
    np.testing.assert_allclose(crossfade_weight(t, 0.5, 1.5), [0.0, 0.0, 7 / 27, 20 / 27, 1.0, 1.0])
    slope = (crossfade_weight([0.5 + 1e-6, 2.0], 0.5, 1.5) - crossfade_weight([0.5, 2.0 - 1e-6], 0.5, 1.5)) / 1e-6
    np.testing.assert_allclose(slope, 0.0, atol=1e-5)


def test_crossfade_endpoints_are_the_two_clips(clips):
    skeleton, walk, wave = clips
    mixer = Mixer(skeleton, phase_sync=False)
    mixer.add("walk", Clip(walk, skeleton))
    mixer.add("wave", Clip(wave, skeleton), weight=0.0)
    mixer.crossfade("wave", duration=0.6, start=0.7)
    for t in (0.1, 0.45, 0.69):
        assert_quaternions_equal(mixer.sample(t)[0], walk.sample(t), atol=1e-4)
    for t in (1.3, 1.71, 2.9):
        assert_quaternions_equal(mixer.sample(t)[0], wave.sample(t), atol=1e-4)
    middle = mixer.sample(1.0)[0]
    assert np.max(np.abs(np.abs(np.sum(middle * walk.sample(1.0), axis=-1)) - 1)) > 1e-3


def test_a_clip_added_to_its_own_reference_is_the_clip(clips):
    skeleton, walk, _ = clips
    reference = walk.sample(0.3)
    still = SkeletonAnimation(skeleton.names, times=[0.0], rotations=reference[None])
    mixer = Mixer(skeleton, phase_sync=False)
    mixer.add("reference", Clip(still, skeleton))
    mixer.add_layer("walk", Clip(walk, skeleton), reference=reference)
    for t in (0.0, 0.37, 0.8, 1.55):
        assert_quaternions_equal(mixer.sample(t)[0], walk.sample(t), atol=1e-4)
    mixer.set_weight("walk", 0.0)
    assert_quaternions_equal(mixer.sample(0.37)[0], reference, atol=1e-12)


def test_an_additive_wave_over_a_walk_moves_only_the_masked_arm(clips):
    skeleton, walk, wave = clips
    arm = bone_mask(skeleton, "upper_arm_r")
    assert arm.sum() == len(skeleton.subtree("upper_arm_r")) and arm[skeleton.index("thigh_l")] == 0
    mixer = Mixer(skeleton, phase_sync=False)
    mixer.add("walk", Clip(walk, skeleton))
    mixer.add_layer("wave", Clip(wave, skeleton), reference=skeleton.rotations, mask=arm)
    t = 0.3
    mixed, walking = mixer.sample(t)[0], walk.sample(t)
    outside = arm == 0
    assert_quaternions_equal(mixed[outside], walking[outside], atol=1e-4)
    # inside: walk * (rest^-1 wave), the delta computed here from the wave's own sample
    delta = Q.multiply(Q.conjugate(skeleton.rotations), wave.sample(t))
    assert_quaternions_equal(mixed[~outside], Q.multiply(walking, delta)[~outside], atol=1e-4)


def test_a_masked_base_clip_drives_only_its_bones(clips):
    skeleton, walk, wave = clips
    upper = bone_mask(skeleton, "chest")
    mixer = Mixer(skeleton, phase_sync=False)
    mixer.add("walk", Clip(walk, skeleton), mask=1.0 - upper)
    mixer.add("wave", Clip(wave, skeleton), mask=upper)
    mixed = mixer.sample(0.5)[0]
    assert_quaternions_equal(mixed[upper == 1], wave.sample(0.5)[upper == 1], atol=1e-4)
    assert_quaternions_equal(mixed[upper == 0], walk.sample(0.5)[upper == 0], atol=1e-4)


def test_root_motion_round_trip_and_in_place_clip(cmu):
    _, walk = cmu
    in_place, trajectory = root_motion.extract(walk)
    heads = in_place.translations[:, 0]
    np.testing.assert_allclose(heads[:, [0, 2]], 0.0, atol=1e-12)
    np.testing.assert_allclose(root_motion.yaw(in_place.rotations[:, 0]), 0.0, atol=1e-9)
    assert np.linalg.norm(trajectory.positions[-1] - trajectory.positions[1]) > 3.0  # it walked about 3.8 m
    again = root_motion.restore(in_place, trajectory)
    assert_quaternions_equal(again.rotations, walk.rotations, atol=1e-12)
    np.testing.assert_allclose(again.translations, walk.translations, atol=1e-12)


def test_phase_sync_reads_clips_of_different_lengths_at_the_same_step(cmu):
    skeleton, walk = cmu
    span = gait_span(walk, skeleton, CMU_FEET[0])
    assert span[2] == 2 and 2.0 < span[1] - span[0] < 2.4  # two gait cycles of about 1.1 s
    fast = retimed(walk, 1.4)
    slow, quick = (
        Clip(walk, skeleton, CMU_FEET, span),
        Clip(fast, skeleton, CMU_FEET, (span[0] / 1.4, span[1] / 1.4, 2)),
    )
    mixer = Mixer(skeleton, phase_sync=True)
    mixer.add("walk", slow, 0.5)
    mixer.add("fast", quick, 0.5)
    for t in (0.2, 0.9, 1.7):
        phase = mixer.phase(t)
        np.testing.assert_allclose(
            slow.time_at_phase(phase) / slow.duration, quick.time_at_phase(phase) / quick.duration
        )
    # the blend's cadence is between the two: 2 cycles per 2.22 s and per 1.58 s, weighted equally
    np.testing.assert_allclose(mixer.phase(1.0), 0.5 * (2 / slow.duration + 2 / quick.duration), rtol=1e-6)


def _skate(skeleton, walk, sync):
    span = gait_span(walk, skeleton, CMU_FEET[0])
    fast = retimed(walk, 1.4)
    mixer = Mixer(skeleton, phase_sync=sync, root_motion=True)
    mixer.add("walk", Clip(walk, skeleton, CMU_FEET, span, root_motion=True))
    mixer.add("fast", Clip(fast, skeleton, CMU_FEET, (span[0] / 1.4, span[1] / 1.4, 2), root_motion=True), 0.0)
    mixer.crossfade("fast", duration=2.0, start=0.5)
    times = np.arange(0.5, 2.5, 1 / 60)
    points = foot_skate.foot_points(skeleton.copy(), CMU_FEET, mixer.apply, times)
    return foot_skate.foot_skate(points, foot_skate.body_height(skeleton), down=mixer.stance(times))


@pytest.mark.integration  # about 2 s: two mixes of the captured walk, each posed 120 times
def test_a_phase_synchronised_blend_skates_less_than_a_naive_one(cmu):
    skeleton, walk = cmu
    naive, synced = _skate(skeleton, walk, False), _skate(skeleton, walk, True)
    assert synced.steps > 0 and naive.steps > 0
    assert synced.per_step < 0.5 * naive.per_step


def test_foot_skate_measures_a_slide_of_known_length():
    t = np.arange(0.0, 2.0, 0.01)
    down = (t % 1.0) < 0.5
    y = np.where(down, 0.0, 0.3)
    x = np.where(down, 0.02 * (t % 1.0), 0.5)  # slides 1 cm per 0.5 s stance
    points = np.stack([x, y, np.zeros_like(t)], axis=1)[:, None]
    skate = foot_skate.foot_skate(points, height=2.0)
    assert skate.steps == 2
    np.testing.assert_allclose(skate.slide, 2 * 0.02 * 0.49, rtol=1e-9)
    np.testing.assert_allclose(skate.per_step, 0.02 * 0.49 / 2.0, rtol=1e-9)


def test_a_baked_mix_saves_as_gltf_and_bvh(humanoid, clips, tmp_path):
    skeleton, walk, wave = clips
    mixer = Mixer(skeleton, phase_sync=False)
    mixer.add("walk", Clip(walk, skeleton))
    mixer.add_layer("wave", Clip(wave, skeleton), reference=skeleton.rotations, mask=bone_mask(skeleton, "upper_arm_r"))
    baked = mixer.bake(1.0, rate=10)
    assert baked.n_keys == 11 and baked.frame_time == pytest.approx(0.1)
    assert_quaternions_equal(baked.sample(0.4, loop=False), mixer.sample(0.4)[0], atol=1e-9)
    mesh = humanoid[0]
    binding = skinlab.bind(mesh, skeleton)
    for suffix, parts in ((".glb", (mesh, skeleton, binding, baked)), (".bvh", (skeleton, baked))):
        again = skinlab.load(skinlab.save(tmp_path / f"mix{suffix}", parts)).animation
        assert again.n_keys == 11
        posed = skeleton.copy()
        again.apply(posed, 0.4, loop=False)
        expected = skeleton.copy()
        mixer.apply(expected, 0.4)
        np.testing.assert_allclose(posed.forward_kinematics().tails, expected.forward_kinematics().tails, atol=1e-4)
    # a Hermite walk goes to glTF as CUBICSPLINE samplers and comes back the same curve
    spline = curves.hermite(walk)
    path = skinlab.save_gltf(tmp_path / "hermite.glb", mesh, skeleton, binding, {"walk": spline})
    loaded = skinlab.load(path).animations["walk"]
    assert loaded.rotation_track("thigh_l").interpolation == "cubic"
    t = np.linspace(0.0, walk.times[-1], 9)
    assert_quaternions_equal(loaded.sample(t, loop=False), spline.sample(t, loop=False), atol=1e-6)


def test_mixer_arguments_are_checked(clips):
    skeleton, walk, _ = clips
    mixer = Mixer(skeleton)
    with pytest.raises(ValueError, match="add a clip"):
        mixer.sample(0.0)
    with pytest.raises(ValueError, match="root motion"):
        Mixer(skeleton, root_motion=True).add("walk", Clip(walk, skeleton))
    mixer.add("walk", Clip(walk, skeleton))
    with pytest.raises(ValueError, match="to"):
        mixer.crossfade("run", 1.0)
    with pytest.raises(ValueError, match="mask"):
        mixer.add("walk2", Clip(walk, skeleton), mask=np.ones(3))


def test_a_clip_samples_its_curve(clips):
    skeleton, walk, _ = clips
    times = walk.times
    squad = Clip(walk, skeleton, curve="squad")
    hermite = Clip(walk, skeleton, curve="hermite")
    keys = np.append(times, times[-1] + walk.loop_gap)
    closed = np.concatenate([walk.rotations, walk.rotations[:1]])
    for t in (0.07, 0.33, 0.52):
        assert_quaternions_equal(
            Q.normalize(squad.rotations_at(t)), curves.sample_squad(keys, closed, [t])[0], atol=1e-3
        )
        assert_quaternions_equal(Q.normalize(hermite.rotations_at(t)), curves.hermite(walk).sample(t), atol=1e-3)
    with pytest.raises(ValueError, match="curve"):
        Clip(walk, skeleton, curve="cubic")


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_split_root_takes_out_exactly_the_heading_and_ground_position(seed):
    rng = np.random.default_rng(seed)
    rotations, heads = random_unit_quaternions(rng, 12), rng.normal(size=(12, 3))
    in_place, ground, positions, headings = root_motion.split_root(rotations, heads)
    np.testing.assert_allclose(root_motion.yaw(in_place), 0.0, atol=1e-9)
    np.testing.assert_allclose(ground[:, [0, 2]], 0.0)
    np.testing.assert_allclose(positions[:, 1], 0.0)
    # the in-place rotation has no twist about +y: it turns +y's plane only by a swing
    swing_axis = Q.to_axis_angle(in_place)[0]
    np.testing.assert_allclose(swing_axis[:, 1], 0.0, atol=1e-9)
    back_rotations, back_heads = root_motion.join_root(in_place, ground, positions, headings)
    assert_quaternions_equal(back_rotations, rotations, atol=1e-12)
    np.testing.assert_allclose(back_heads, heads, atol=1e-12)
