"""Inverse kinematics: the solvers against the law of cosines and each other, limits, errors."""

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

import skinlab
from skinlab.core import _scalar, ik
from skinlab.core import quaternion as quat
from skinlab.core.ik.chain import read_chain
from skinlab.core.ik.turns import hinge_to_reach
from strategies import random_skeleton, random_unit_quaternions, unit_quaternions, vectors


@pytest.fixture(scope="module")
def humanoid():
    _, skeleton = skinlab.models.humanoid(2000)
    return skeleton, skinlab.models.humanoid_limits(skeleton)


def two_bones(a, b, rotation=None):
    skeleton = skinlab.Skeleton((0.3, -0.2, 0.1))
    skeleton.add_bone("upper", length=a, rotation=rotation)
    skeleton.add_bone("lower", parent="upper", length=b, rotation=quat.from_axis_angle([0, 0, 1], 0.3))
    return skeleton


def tail(skeleton, name):
    return skeleton.forward_kinematics().tails[skeleton.index(name)]


def interior_angle(skeleton):
    """The angle at the middle joint between the two bones, from forward kinematics."""
    pose = skeleton.forward_kinematics()
    back = pose.heads[0] - pose.tails[0]
    forth = pose.tails[1] - pose.heads[1]
    return math.acos(np.clip(back @ forth / np.linalg.norm(back) / np.linalg.norm(forth), -1, 1))


# ---------------------------------------------------------------- scalar helpers
@given(unit_quaternions, unit_quaternions, vectors)
def test_scalar_helpers_agree_with_the_quaternion_module(p, q, v):
    np.testing.assert_allclose(_scalar.qmul(tuple(p), tuple(q)), quat.multiply(p, q), atol=1e-12)
    np.testing.assert_allclose(_scalar.qrotate(tuple(v), tuple(q)), quat.rotate(v, q), atol=1e-9)


@given(vectors, vectors)
def test_between_turns_a_onto_b(a, b):
    turn = _scalar.qbetween(tuple(a), tuple(b))
    if turn is None:
        assert (
            np.linalg.norm(a) < 1e-9
            or np.linalg.norm(b) < 1e-9
            or a @ b < -0.999 * np.linalg.norm(a) * np.linalg.norm(b)
        )
    else:
        np.testing.assert_allclose(quat.rotate(a, turn) * np.linalg.norm(b), b * np.linalg.norm(a), atol=1e-6)


# ------------------------------------------------------------- two-bone closed form
@pytest.mark.parametrize("a, b", [(1.0, 1.0), (1.0, 0.6), (0.4, 0.9)])
@pytest.mark.parametrize("fraction", [0.2, 0.5, 0.9, 0.999])
def test_two_bone_matches_the_law_of_cosines(a, b, fraction):
    skeleton = two_bones(a, b)
    base = skeleton.root_position
    d = abs(a - b) + fraction * (a + b - abs(a - b))
    target = base + d * np.array([0.6, 0.0, 0.8])
    pole = np.array([0.0, 1.0, 0.0])
    result = ik.solve(skeleton, "lower", target, method="two_bone", pole=pole)
    assert result.reached and result.iterations == 1
    np.testing.assert_allclose(tail(skeleton, "lower"), target, atol=1e-9)
    # closed form: the root's angle from cos A = (a^2 + d^2 - b^2) / (2 a d), in the pole's plane
    angle_a = math.acos((a * a + d * d - b * b) / (2 * a * d))
    middle = base + a * (math.cos(angle_a) * np.array([0.6, 0.0, 0.8]) + math.sin(angle_a) * pole)
    np.testing.assert_allclose(skeleton.forward_kinematics().heads[1], middle, atol=1e-9)
    assert interior_angle(skeleton) == pytest.approx(math.acos((a * a + b * b - d * d) / (2 * a * b)), abs=1e-9)


# ----------------------------------------------------- iterative solvers against it
@pytest.mark.parametrize("method", ["ccd", "fabrik"])
def test_iterative_solvers_bend_two_bones_as_the_law_of_cosines_does(method):
    rng = np.random.default_rng(14)
    for _ in range(20):
        a, b = rng.uniform(0.3, 1.0, size=2)
        skeleton = two_bones(a, b, rotation=random_unit_quaternions(rng, 1)[0])
        direction = rng.normal(size=3)
        d = abs(a - b) + rng.uniform(0.05, 0.95) * (a + b - abs(a - b))
        target = skeleton.root_position + d * direction / np.linalg.norm(direction)
        result = ik.solve(skeleton, "lower", target, method=method)
        assert result.reached
        assert np.linalg.norm(tail(skeleton, "lower") - target) <= 1e-6 * (a + b)
        expected = math.acos((a * a + b * b - d * d) / (2 * a * b))
        assert interior_angle(skeleton) == pytest.approx(expected, abs=1e-4)


def test_ccd_and_fabrik_reach_the_same_targets_on_random_chains():
    rng = np.random.default_rng(3)
    for _ in range(12):
        skeleton = random_skeleton(rng, n_bones=10)
        end = skeleton.names[-1]
        names = ik.chain_bones(skeleton, end)
        if len(names) < 3:
            continue
        reach = skeleton.lengths[[skeleton.index(n) for n in names]].sum()
        base = skeleton.forward_kinematics().heads[skeleton.index(names[0])]
        direction = rng.normal(size=3)
        target = base + rng.uniform(0.2, 0.8) * reach * direction / np.linalg.norm(direction)
        for method in ("ccd", "fabrik"):
            solved = skeleton.copy()
            result = ik.solve(solved, end, target, method=method)
            assert result.reached
            assert result.iterations <= ik.DEFAULT_ITERATIONS[method]
            assert np.linalg.norm(tail(solved, end) - target) <= 1e-6 * reach
            assert result.error == pytest.approx(np.linalg.norm(tail(solved, end) - target), abs=1e-12)
            others = [i for i, n in enumerate(skeleton.names) if n not in names]
            np.testing.assert_array_equal(solved.rotations[others], skeleton.rotations[others])


def offset_rig(frame_rotations):
    """Four bones whose heads sit off their parents' tails (offsets in the parents' joint frames)."""
    rng = np.random.default_rng(11)
    skeleton = skinlab.Skeleton((0.1, 0.2, -0.3))
    frames = random_unit_quaternions(rng, 4) if frame_rotations else [None] * 4
    skeleton.add_bone("b0", length=0.5, frame_rotation=frames[0])
    for i in range(1, 4):
        skeleton.add_bone(f"b{i}", f"b{i - 1}", 0.4, random_unit_quaternions(rng, 1)[0],
                          offset=rng.uniform(-0.3, 0.3, size=3), frame_rotation=frames[i])  # fmt: skip
    return skeleton


@pytest.mark.parametrize("frame_rotations", [False, True])
@pytest.mark.parametrize("method, n", [("ccd", 3), ("fabrik", 3), ("two_bone", 2), ("ccd", 2), ("fabrik", 2)])
def test_the_solvers_work_on_a_rig_with_joint_offsets(method, n, frame_rotations):
    """Targets from forward kinematics of random rotations of the chain, on a rig with offsets."""
    rng = np.random.default_rng(n)
    skeleton = offset_rig(frame_rotations)
    names = ik.chain_bones(skeleton, "b3", n)
    for _ in range(5):
        posed = skeleton.copy()
        for name in names:
            posed.set_rotation(name, random_unit_quaternions(rng, 1)[0])
        target = tail(posed, "b3")
        solved = skeleton.copy()
        result = ik.solve(solved, "b3", target, chain_length=n, method=method)
        pose = skeleton.forward_kinematics()
        first = skeleton.index(names[0])
        reach = sum(np.linalg.norm(np.r_[pose.heads[first + 1 :], pose.tails[-1:]] - pose.heads[first:], axis=1))
        assert result.reached
        assert np.linalg.norm(tail(solved, "b3") - target) <= 1e-6 * reach
        others = [i for i, name in enumerate(skeleton.names) if name not in names]
        np.testing.assert_array_equal(solved.rotations[others], skeleton.rotations[others])


@pytest.mark.parametrize("method", ik.METHODS)
def test_a_target_out_of_reach_leaves_the_chain_straight_towards_it(method):
    skeleton = two_bones(0.7, 0.5, rotation=quat.from_axis_angle([1, 0, 0], 1.0))
    target = skeleton.root_position + np.array([2.0, 1.0, -0.5])
    result = ik.solve(skeleton, "lower", target, method=method)
    pose = skeleton.forward_kinematics()
    towards = (target - pose.heads[0]) / np.linalg.norm(target - pose.heads[0])
    for k in range(2):
        np.testing.assert_allclose((pose.tails[k] - pose.heads[k]) / pose.lengths[k], towards, atol=1e-12)
    assert not result.reached
    assert result.error == pytest.approx(np.linalg.norm(target - pose.heads[0]) - 1.2)


# ------------------------------------------------------------------------ limits
@given(unit_quaternions, st.floats(-math.pi, 0.0), st.floats(0.0, math.pi))
def test_hinge_projection_is_a_turn_about_its_axis_within_range(q, low, high):
    rest = quat.from_axis_angle([0, 0, 1], 0.4)
    hinge = ik.Hinge((1.0, 0.0, 0.0), low, high, rest)
    projected = hinge.project(q)
    angle = hinge.angle(projected)
    assert low - 1e-9 <= angle <= high + 1e-9
    expected = quat.multiply(rest, quat.from_axis_angle([1, 0, 0], angle))
    assert abs(projected @ expected) == pytest.approx(1.0, abs=1e-9)
    np.testing.assert_allclose(
        hinge.project(projected) * np.sign(projected @ hinge.project(projected)), projected, atol=1e-9
    )


@given(unit_quaternions, st.floats(0.0, math.pi), st.floats(-math.pi, 0.0), st.floats(0.0, math.pi))
def test_cone_projection_stays_in_the_cone_and_twist_range(q, angle, twist_low, twist_high):
    cone = ik.Cone(angle, twist_low, twist_high, quat.from_axis_angle([0, 1, 1], 0.7))
    swing, twist = cone.swing_twist(cone.project(q))
    assert swing <= angle + 1e-7
    # on the circle: a twist of -pi comes back as +pi, the same rotation
    inside = twist_low <= twist <= twist_high or twist_low <= twist - 2 * math.pi <= twist_high
    assert inside or min(abs(twist - twist_low), abs(twist - twist_high), abs(twist - 2 * math.pi - twist_low)) < 1e-7
    swing_q, twist_q = quat.from_axis_angle([1, 0, 0], 0.5 * angle), quat.from_axis_angle([0, 1, 0], twist_high)
    allowed = quat.multiply(cone.rest, quat.multiply(swing_q, twist_q))
    assert cone.violation(allowed) < 1e-7


@given(unit_quaternions, st.floats(0.0, math.pi), st.floats(-math.pi, 0.0), st.floats(0.0, math.pi))
def test_hinge_and_cone_measure_a_violation_as_the_angle_to_their_projection(q, angle, low, high):
    cone_rest = quat.from_axis_angle([1, 0, 0], 0.3)
    for limit in (ik.Hinge((0.0, 0.6, 0.8), low, high), ik.Cone(angle, low, high, cone_rest)):
        assert isinstance(limit, ik.JointLimit)
        projected = limit.project(q)
        unit = np.asarray(q) / np.linalg.norm(q)
        expected = 2.0 * math.acos(min(1.0, abs(float(unit @ projected))))
        assert limit.violation(q) == pytest.approx(expected, abs=1e-12)
        assert limit.violation(projected) < 1e-6
        # tuples in, tuples out: nearest() is project() without the checks
        np.testing.assert_allclose(limit.nearest(tuple(unit)), projected, atol=1e-15)


def at_or_inside(rng, low, high):
    """An angle of ``[low, high]``: a third exactly at a stop, a third within 2 degrees of one, a third anywhere."""
    kind = rng.integers(3)
    if kind == 2:
        return rng.uniform(low, high)
    inside = 0.0 if kind == 0 else rng.uniform(0.0, min(math.radians(2.0), high - low))
    return low + inside if rng.random() < 0.5 else high - inside


def random_allowed(rng, limit):
    """A random rotation within ``limit``, often at one of its stops or next to it (no clearance)."""
    if isinstance(limit, ik.Hinge):
        return quat.multiply(limit.rest, quat.from_axis_angle(limit.axis, at_or_inside(rng, limit.low, limit.high)))
    heading = rng.uniform(0.0, 2.0 * math.pi)
    swing = quat.from_axis_angle([math.cos(heading), 0.0, math.sin(heading)], at_or_inside(rng, 0.0, limit.angle))
    twist = quat.from_axis_angle([0.0, 1.0, 0.0], at_or_inside(rng, limit.twist_low, limit.twist_high))
    return quat.multiply(limit.rest, quat.multiply(swing, twist))


LIMBS = [("hand_l", 3), ("forearm_r", 2), ("shin_l", 2), ("foot_l", 3), ("foot_r", 3), ("hand_r", 3)]


# The examples are corners that a sweep over seeds 0-600 found while the solver was mended.
# Seeds 52 and 485, both hands: the shoulder on the rim of its cone with its twist at or near a
# stop and the elbow less than 2 degrees from straight, the target within 0.01 % of full reach
# (FABRIK straightened the elbow against its stop and stopped at 2e-5 of the reach). Seed 145:
# the shoulder on its rim and twist stop, the elbow at 102 degrees (CCD stopped at 1e-2). Seed
# 244: a leg with the knee, hip and ankle at or next to their stops (FABRIK, with 200
# iterations then, stopped at 4e-4). Seed 1722, both hands, from another pose: the shoulder on
# its rim with its twist at a stop, the elbow 1 degree from straight (770 iterations; the
# budget of 400 then stopped it at 4e-5 of the reach).
@settings(max_examples=120, deadline=None)
@given(st.sampled_from(LIMBS), st.sampled_from(ik.METHODS), st.integers(0, 2**32 - 1), st.booleans())
@example(("hand_l", 3), "fabrik", 52, False)
@example(("hand_r", 3), "fabrik", 52, False)
@example(("hand_l", 3), "fabrik", 485, True)
@example(("forearm_r", 2), "ccd", 145, True)
@example(("foot_r", 3), "fabrik", 244, True)
@example(("hand_l", 3), "ccd", 1722, False)
def test_targets_reachable_within_the_limits_are_met_and_the_limits_kept(humanoid, limb, method, seed, from_bind_pose):
    """Targets made by forward kinematics from random limited poses, at and next to the stops too,
    solved from the bind pose or another one."""
    skeleton, limits = humanoid
    end, n = limb
    if method == "two_bone":
        end, n = {"hand_l": ("forearm_l", 2), "foot_l": ("shin_l", 2), "foot_r": ("shin_r", 2),
                  "hand_r": ("forearm_r", 2)}.get(end, (end, n))  # fmt: skip
    rng = np.random.default_rng(seed)
    names = ik.chain_bones(skeleton, end, n)
    posed, start = skeleton.copy(), skeleton.copy()
    for name in names:
        posed.set_rotation(name, random_allowed(rng, limits[name]))
        if not from_bind_pose:
            start.set_rotation(name, random_allowed(rng, limits[name]))
    target = tail(posed, end)
    reach = skeleton.lengths[[skeleton.index(b) for b in names]].sum()
    result = ik.solve(start, end, target, chain_length=n, method=method, limits=limits)
    assert result.reached
    assert result.iterations <= ik.DEFAULT_ITERATIONS[method]
    assert np.linalg.norm(tail(start, end) - target) <= 1e-6 * reach
    for name in names:
        assert limits[name].violation(start.rotation(name)) < 1e-7


def cone_pose(limit, swing_degrees, heading_degrees, twist_degrees):
    heading = math.radians(heading_degrees)
    swing = quat.from_axis_angle([math.cos(heading), 0.0, math.sin(heading)], math.radians(swing_degrees))
    twist = quat.from_axis_angle([0.0, 1.0, 0.0], math.radians(twist_degrees))
    return quat.multiply(limit.rest, quat.multiply(swing, twist))


@pytest.mark.parametrize("method", ["ccd", "fabrik"])
@pytest.mark.parametrize(
    "elbow, shoulder, wrist",
    [
        (0.0, (110.0, 30.0, 90.0), (0.0, 0.0, 60.0)),  # all straight, the shoulder on its rim: full reach
        (0.0, (40.0, 200.0, -90.0), (70.0, 120.0, -60.0)),  # every joint at a stop
        (0.3, (110.0, 75.0, 0.0), (5.0, 10.0, 60.0)),
        (1.5, (20.0, 300.0, 45.0), (1.0, 90.0, 0.0)),
        (149.0, (110.0, 160.0, -90.0), (70.0, 0.0, 60.0)),
    ],
)
def test_targets_at_the_stops_are_met(humanoid, method, elbow, shoulder, wrist):
    """Poses with the elbow at or within two degrees of a stop: CCD and FABRIK crawl there alone."""
    skeleton, limits = humanoid
    posed, solved = skeleton.copy(), skeleton.copy()
    posed.set_rotation("upper_arm_l", cone_pose(limits["upper_arm_l"], *shoulder))
    hinge = limits["forearm_l"]
    posed.set_rotation("forearm_l", quat.multiply(hinge.rest, quat.from_axis_angle(hinge.axis, math.radians(elbow))))
    posed.set_rotation("hand_l", cone_pose(limits["hand_l"], *wrist))
    target = tail(posed, "hand_l")
    reach = skeleton.lengths[[skeleton.index(b) for b in ("upper_arm_l", "forearm_l", "hand_l")]].sum()
    result = ik.solve(solved, "hand_l", target, chain_length=3, method=method, limits=limits)
    assert result.reached
    assert result.iterations <= ik.DEFAULT_ITERATIONS[method]
    assert np.linalg.norm(tail(solved, "hand_l") - target) <= 1e-6 * reach
    for name in result.bones:
        assert limits[name].violation(solved.rotation(name)) < 1e-7


@settings(max_examples=30, deadline=None)
@given(
    st.sampled_from([("hand_l", 3), ("forearm_r", 2), ("shin_l", 2), ("foot_r", 3)]),
    st.sampled_from(ik.METHODS),
    st.tuples(st.floats(-1.0, 1.0), st.floats(-1.0, 1.0), st.floats(-1.0, 1.0)).filter(
        lambda v: np.linalg.norm(v) > 0.05
    ),
)
def test_every_solve_respects_the_humanoids_limits(humanoid, chain, method, offset):
    """Any target, reachable or not."""
    skeleton, limits = humanoid
    end, n = chain
    if method == "two_bone" and n != 2:
        n = 2
    solved = skeleton.copy()
    base = solved.forward_kinematics().heads[solved.index(ik.chain_bones(solved, end, n)[0])]
    result = ik.solve(solved, end, base + 0.9 * np.array(offset), chain_length=n, method=method, limits=limits)
    for name in result.bones:
        assert limits[name].violation(solved.rotation(name)) < 1e-7


def test_the_ccd_hinge_step_sets_the_distance_to_the_joint_above_by_the_law_of_cosines(humanoid):
    """After the knee's step the ankle is as far from the hip as the target is (when the range allows)."""
    skeleton, limits = humanoid
    names = ik.chain_bones(skeleton, "shin_l", 2)
    for distance in (0.3, 0.5, 0.7, 0.81):
        chain = read_chain(skeleton, names, limits)
        end = _scalar.sub(chain.points[2], chain.points[1])
        hinge_to_reach(chain, 1, end, distance)
        pose_end = np.array(chain.points[1]) + _scalar.qrotate(chain.seg[1], chain.world[1])
        assert np.linalg.norm(pose_end - np.array(chain.points[0])) == pytest.approx(distance, abs=1e-12)
        assert limits["shin_l"].violation(chain.rel[1]) < 1e-9
        # the closed form of the knee's bend for this distance, and the knee folds backwards
        bend = math.pi - math.acos((0.42**2 + 0.4**2 - distance**2) / (2 * 0.42 * 0.4))
        assert limits["shin_l"].angle(chain.rel[1]) == pytest.approx(-bend, abs=1e-6)


@pytest.mark.parametrize("method", ["two_bone", "ccd"])
def test_the_knee_bends_only_the_natural_way_with_limits(humanoid, method):
    skeleton, limits = humanoid
    target = np.array([0.15, 0.3, 0.3])
    solved = skeleton.copy()
    result = ik.solve(solved, "shin_l", target, chain_length=2, method=method, limits=limits)
    assert result.reached
    pose = solved.forward_kinematics()
    hip, knee, ankle = pose.heads[solved.index("thigh_l")], pose.tails[solved.index("thigh_l")], target
    # the knee lies in front of (+Z) the hip-to-ankle line: the shin folds backwards
    line = (ankle - hip) / np.linalg.norm(ankle - hip)
    off_line = (knee - hip) - ((knee - hip) @ line) * line
    assert off_line[2] > 0.05
    assert limits["shin_l"].angle(solved.rotation("shin_l")) < 0


def test_without_limits_a_backward_pole_bends_the_knee_backwards(humanoid):
    skeleton, _ = humanoid
    solved = skeleton.copy()
    ik.solve(solved, "shin_l", (0.15, 0.3, 0.3), method="two_bone", pole=(0.0, 0.0, -1.0))
    knee = solved.forward_kinematics().tails[solved.index("thigh_l")]
    hip = solved.forward_kinematics().heads[solved.index("thigh_l")]
    line = (np.array([0.15, 0.3, 0.3]) - hip) / np.linalg.norm(np.array([0.15, 0.3, 0.3]) - hip)
    assert ((knee - hip) - ((knee - hip) @ line) * line)[2] < -0.05
    assert ik.Hinge((1, 0, 0), -math.pi, 0.0, skeleton.rotation("shin_l")).angle(solved.rotation("shin_l")) > 0


# ------------------------------------------------------------------------ errors
def test_clear_errors(humanoid):
    skeleton, _ = humanoid
    sk = skeleton.copy()
    base = sk.forward_kinematics().heads[sk.index("upper_arm_l")]
    with pytest.raises(ValueError, match="target: .* first joint"):
        ik.solve(sk, "hand_l", base, chain_length=3)
    with pytest.raises(ValueError, match="target: contains NaN"):
        ik.solve(sk, "hand_l", (np.nan, 0.0, 0.0), chain_length=3)
    with pytest.raises(ValueError, match="root: 'thigh_l' is not above 'hand_l'"):
        ik.solve(sk, "hand_l", (0.5, 1.0, 0.3), root="thigh_l")
    with pytest.raises(ValueError, match="chain_length: 'hand_l' has only 7 bones"):
        ik.solve(sk, "hand_l", (0.5, 1.0, 0.3), chain_length=8)
    with pytest.raises(ValueError, match="method: 'two_bone' needs a chain of exactly 2 bones"):
        ik.solve(sk, "hand_l", (0.5, 1.0, 0.3), chain_length=3, method="two_bone")
    with pytest.raises(ValueError, match="pole: only the 'two_bone' solver"):
        ik.solve(sk, "hand_l", (0.5, 1.0, 0.3), chain_length=3, pole=(0, 0, 1))
    with pytest.raises(ValueError, match="method: expected one of"):
        ik.solve(sk, "hand_l", (0.5, 1.0, 0.3), method="jacobian")
    with pytest.raises(TypeError, match="limits: the limit of 'forearm_l'"):
        ik.solve(sk, "hand_l", (0.5, 1.0, 0.3), limits={"forearm_l": (0.0, 1.0)})
    with pytest.raises(TypeError, match="skeleton: expected Skeleton"):
        ik.solve("arm", "hand_l", (0.5, 1.0, 0.3))
    with pytest.raises(ValueError, match="low: must not exceed high"):
        ik.Hinge((1, 0, 0), 1.0, 0.5)
    with pytest.raises(ValueError, match="axis: the hinge axis must not be zero"):
        ik.Hinge((0, 0, 0), 0.0, 0.5)
    np.testing.assert_array_equal(sk.rotations, skeleton.rotations)


@pytest.mark.parametrize("method", ["ccd", "fabrik", "two_bone"])
def test_a_skeleton_with_linear_maps_is_refused(method):
    skeleton = skinlab.Skeleton()
    skeleton.add_bone("upper", length=1.0, linear=np.diag([1.0, 2.0, 1.0]))
    skeleton.add_bone("lower", parent="upper", length=1.0)
    before = skeleton.rotations
    with pytest.raises(ValueError, match="skeleton: has linear maps .* inverse kinematics solves rigid chains only"):
        ik.solve(skeleton, "lower", (1.0, 1.0, 0.0), method=method)
    np.testing.assert_array_equal(skeleton.rotations, before)
