"""Binding methods that follow the body ("geodesic", "heat") against small cases whose answer is known."""

import importlib
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import skinlab
from skinlab.core import weights as body_weights
from strategies import random_mesh_around, random_skeleton

METHODS = ("distance", "geodesic", "heat")


def bar(length=2.0, radius=0.2, rings=21, sides=12, centre=(0.0, 0.0, 0.0), caps=True):
    """A cylinder along +Y from ``centre``, triangulated mirror-symmetrically about its middle.

    Returns the positions (n, 3), the triangles (m, 3) and the ring index of each vertex
    (-1 for the two cap centres; without ``caps`` they are in no triangle and dropped).
    """
    angle = 2 * np.pi * np.arange(sides) / sides
    ys = np.linspace(0.0, length, rings)
    ring = np.stack([radius * np.cos(angle), np.zeros(sides), radius * np.sin(angle)], axis=1)
    positions = [ring + [0.0, y, 0.0] for y in ys] + [[[0.0, 0.0, 0.0]], [[0.0, length, 0.0]]]
    positions = np.concatenate(positions) + centre
    bottom, top = rings * sides, rings * sides + 1
    triangles = []
    for r in range(rings - 1):
        for s in range(sides):
            a, b = r * sides + s, r * sides + (s + 1) % sides
            c, d = a + sides, b + sides
            # the diagonal runs the other way in the upper half, so the mesh is its own mirror image
            triangles += [[a, c, b], [b, c, d]] if r < (rings - 1) // 2 else [[a, c, d], [a, d, b]]
    ring_of = np.repeat(np.arange(rings), sides)
    if not caps:
        return positions[:bottom], np.array(triangles), ring_of
    for s in range(sides):
        triangles.append([bottom, s, (s + 1) % sides])
        top_ring = (rings - 1) * sides
        triangles.append([top, top_ring + (s + 1) % sides, top_ring + s])
    return positions, np.array(triangles), np.concatenate([ring_of, [-1, -1]])


def two_bone_bar(caps=True):
    positions, triangles, ring_of = bar(caps=caps)
    skeleton = skinlab.Skeleton()
    skeleton.add_bone("bone0", length=1.0)
    skeleton.add_bone("bone1", parent="bone0", length=1.0)
    return skinlab.Mesh(positions, triangles), skeleton, ring_of


def all_weights(binding):
    """Weights of every bone at every vertex, shape (n, b)."""
    return np.stack([binding.bone_weights(b) for b in range(binding.n_bones)], axis=1)


def mirror_index(positions, length=2.0):
    """For each vertex, the index of its mirror image across y = length / 2."""
    mirrored = positions * [1.0, -1.0, 1.0] + [0.0, length, 0.0]
    distance = np.linalg.norm(positions[None, :, :] - mirrored[:, None, :], axis=2)
    match = np.argmin(distance, axis=1)
    assert np.max(distance[np.arange(len(positions)), match]) < 1e-12
    return match


def test_heat_on_a_two_bone_bar_is_symmetric_and_monotone():
    # open ends: the heat equation's natural boundary condition (zero flux) holds there, and
    # the exact solution rises monotonically from one end to the other
    mesh, skeleton, ring_of = two_bone_bar(caps=False)
    weights = all_weights(skinlab.bind(mesh, skeleton, method="heat"))
    np.testing.assert_allclose(weights.sum(axis=1), 1.0, atol=1e-12)
    mirror = mirror_index(mesh.positions)
    np.testing.assert_allclose(weights[:, 0], weights[mirror, 1], atol=1e-9)
    per_ring = np.array([weights[ring_of == r, 1].mean() for r in range(ring_of.max() + 1)])
    spread = np.array([np.ptp(weights[ring_of == r, 1]) for r in range(ring_of.max() + 1)])
    assert np.all(spread < 1e-9)  # every vertex of a ring gets the same weight
    assert np.all(np.diff(per_ring) > 0)  # strictly rising along the bar
    assert per_ring[0] < 0.01 and per_ring[-1] > 0.99
    assert per_ring[len(per_ring) // 2] == pytest.approx(0.5, abs=1e-9)


def test_heat_spreads_the_joint_over_more_of_the_bar_than_a_step():
    # heat blends smoothly: rings next to the joint ring are neither 0 nor 1
    mesh, skeleton, ring_of = two_bone_bar(caps=False)
    weights = all_weights(skinlab.bind(mesh, skeleton, method="heat", bones_per_vertex=2))
    middle = ring_of.max() // 2
    near_joint = [weights[ring_of == r, 1].mean() for r in (middle - 1, middle + 1)]
    assert 0.05 < near_joint[0] < 0.5 < near_joint[1] < 0.95


def two_separate_legs(gap=0.1, radius=0.08):
    """Two disjoint capped cylinders (legs) hanging from one skeleton: hips in the left leg, a
    pelvis bone across the gap to the right leg, then a thigh and shin in each."""
    x = gap / 2 + radius
    left = bar(length=1.0, radius=radius, rings=21, sides=12, centre=(x, 0.0, 0.0))
    right = bar(length=1.0, radius=radius, rings=21, sides=12, centre=(-x, 0.0, 0.0))
    n = len(left[0])
    mesh = skinlab.Mesh(np.concatenate([left[0], right[0]]), np.concatenate([left[1], right[1] + n]))
    skeleton = skinlab.Skeleton(root_position=(x, 1.0, 0.0))
    down = skinlab.quaternion.from_axis_angle((0, 0, 1), np.pi)
    across = skinlab.quaternion.from_axis_angle((0, 0, 1), -np.pi / 2)  # from down to -X
    skeleton.add_bone("hips", length=0.05, rotation=down)
    skeleton.add_bone("pelvis_r", parent="hips", length=2 * x, rotation=across)
    skeleton.add_bone("thigh_r", parent="pelvis_r", length=0.45, rotation=skinlab.quaternion.conjugate(across))
    skeleton.add_bone("shin_r", parent="thigh_r", length=0.45)
    skeleton.add_bone("thigh_l", parent="hips", length=0.45)
    skeleton.add_bone("shin_l", parent="thigh_l", length=0.45)
    return mesh, skeleton, np.arange(2 * n) < n


def test_the_leg_fixture_is_where_it_should_be():
    mesh, skeleton, left = two_separate_legs()
    pose = skeleton.forward_kinematics()
    np.testing.assert_allclose(pose.tails[skeleton.index("shin_r")], [-0.13, 0.05, 0.0], atol=1e-12)
    np.testing.assert_allclose(pose.tails[skeleton.index("shin_l")], [0.13, 0.05, 0.0], atol=1e-12)
    assert np.all(mesh.positions[left, 0] > 0) and np.all(mesh.positions[~left, 0] < 0)


@pytest.mark.parametrize("method", ["geodesic", "heat"])
def test_two_separate_legs_do_not_leak(method):
    mesh, skeleton, left = two_separate_legs()
    weights = all_weights(skinlab.bind(mesh, skeleton, method=method))
    right_leg = [skeleton.index(b) for b in ("thigh_r", "shin_r")]
    left_leg = [skeleton.index(b) for b in ("thigh_l", "shin_l")]
    assert np.max(weights[left][:, right_leg]) < 1e-12
    assert np.max(weights[~left][:, left_leg]) < 1e-12
    np.testing.assert_allclose(weights.sum(axis=1), 1.0)


def test_straight_line_distance_leaks_between_the_separate_legs():
    # the case the other two methods fix: through the gap, the other leg's bones are near
    mesh, skeleton, left = two_separate_legs()
    weights = all_weights(skinlab.bind(mesh, skeleton, method="distance"))
    right_leg = [skeleton.index(b) for b in ("thigh_r", "shin_r")]
    assert weights[left][:, right_leg].sum(axis=1).mean() > 0.05


def test_geodesic_equals_distance_on_a_convex_mesh():
    # inside a convex body every bone is visible from every vertex: the distance along the
    # body is the straight one
    mesh, skeleton, _ = two_bone_bar()
    straight = skinlab.bind(mesh, skeleton, method="distance", exponent=1.5)
    along = skinlab.bind(mesh, skeleton, method="geodesic", exponent=1.5)
    np.testing.assert_array_equal(along.bone_indices, straight.bone_indices)
    np.testing.assert_allclose(along.weights, straight.weights, atol=1e-12)


def test_geodesic_distance_goes_around_the_gap():
    mesh, skeleton, left = two_separate_legs()
    pose = skeleton.forward_kinematics()
    straight = skinlab.point_segment_distance(mesh.positions, pose.heads, pose.tails)
    along = body_weights.body_distances(mesh.positions, mesh.triangles, pose.heads, pose.tails, straight)
    assert np.all(along >= straight - 1e-12)
    # the left leg cannot reach the right shin at all: separate components
    assert np.all(np.isinf(along[left, skeleton.index("shin_r")]))
    # its own shin it sees straight
    own = skeleton.index("shin_l")
    np.testing.assert_allclose(along[left, own], straight[left, own])


def test_bone_visibility_blocked_by_the_skin():
    mesh, skeleton, left = two_separate_legs()
    pose = skeleton.forward_kinematics()
    visible = body_weights.bone_visibility(mesh.positions, mesh.triangles, pose.heads, pose.tails)
    assert visible[left, skeleton.index("shin_l")].all()
    assert not visible[left, skeleton.index("shin_r")].any()


def test_welded_seam_gives_the_same_heat():
    # a file that splits the bar along a seam (duplicated vertices) binds like the welded bar
    mesh, skeleton, ring_of = two_bone_bar()
    seam = np.flatnonzero(np.isclose(mesh.positions[:, 2], 0.0) & (mesh.positions[:, 0] > 0))
    copies = len(mesh.positions) + np.arange(len(seam))
    remap = np.arange(len(mesh.positions))
    remap[seam] = copies
    triangles = mesh.triangles.copy()
    # triangles on one side of the seam (z < 0) use the copies
    below = mesh.positions[triangles].mean(axis=1)[:, 2] < 0
    triangles[below] = remap[triangles[below]]
    split = skinlab.Mesh(np.concatenate([mesh.positions, mesh.positions[seam]]), triangles)
    welded = all_weights(skinlab.bind(mesh, skeleton, method="heat"))
    seamed = all_weights(skinlab.bind(split, skeleton, method="heat"))
    np.testing.assert_allclose(seamed[: len(mesh.positions)], welded, atol=1e-12)
    np.testing.assert_allclose(seamed[len(mesh.positions) :], welded[seam], atol=1e-12)


@pytest.mark.parametrize("method", ["geodesic", "heat"])
def test_a_component_that_sees_no_bone_is_bound_to_its_nearest_bone(method):
    # a small closed bar floating beside the top of the bar, outside it: no bone is visible
    mesh, skeleton, _ = two_bone_bar()
    floating, floating_triangles, _ = bar(length=0.2, radius=0.05, rings=3, sides=6, centre=(1.0, 1.6, 0.0))
    n = len(mesh.positions)
    both = skinlab.Mesh(
        np.concatenate([mesh.positions, floating]), np.concatenate([mesh.triangles, floating_triangles + n])
    )
    binding = skinlab.bind(both, skeleton, method=method)
    weights = all_weights(binding)
    np.testing.assert_allclose(weights.sum(axis=1), 1.0)
    assert np.all(binding.bone_indices[n:, 0] == skeleton.index("bone1"))


@pytest.mark.parametrize("method", METHODS)
def test_a_bone_far_from_the_mesh_gets_no_weight(method):
    mesh, skeleton, _ = two_bone_bar()
    skeleton.add_bone("antenna", parent="bone1", length=5.0, rotation=(0.0, 0.0, 0.0, 1.0))
    skeleton.add_bone("far", parent="antenna", length=1.0)
    binding = skinlab.bind(mesh, skeleton, method=method, bones_per_vertex=1)
    assert not np.any(np.isnan(binding.weights))
    assert np.all(binding.bone_weights("far") == 0.0)


@settings(deadline=None, max_examples=15)
@given(st.sampled_from(METHODS), st.integers(1, 4), st.integers(0, 2**32 - 1))
def test_every_method_gives_normalized_descending_weights(method, k, seed):
    rng = np.random.default_rng(seed)
    skeleton = random_skeleton(rng, 6)
    binding = skinlab.bind(random_mesh_around(rng, skeleton, 150), skeleton, bones_per_vertex=k, method=method)
    assert binding.method == method
    assert binding.weights.shape == (150, k)
    np.testing.assert_allclose(binding.weights.sum(axis=1), 1.0)
    assert np.all(binding.weights >= 0)
    assert np.all(np.diff(binding.weights, axis=1) <= 1e-15)
    assert np.all([len(set(row)) == k for row in binding.bone_indices])


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"bones_per_vertex": 0}, ValueError, "bones_per_vertex: expected at least 1, got 0"),
        ({"bones_per_vertex": 5}, ValueError, "bones_per_vertex: expected at most 4, got 5"),
        ({"bones_per_vertex": 2.0}, TypeError, "bones_per_vertex: expected an integer"),
        ({"exponent": -1.0}, ValueError, "exponent: expected a positive number, got -1"),
    ],
)
def test_the_same_argument_errors_for_every_method(method, kwargs, error, message):
    mesh, skeleton, _ = two_bone_bar()
    with pytest.raises(error, match=message):
        skinlab.bind(mesh, skeleton, method=method, **kwargs)


def test_unknown_method():
    mesh, skeleton, _ = two_bone_bar()
    with pytest.raises(ValueError, match="method: expected one of 'distance', 'geodesic', 'heat', got 'bbw'"):
        skinlab.bind(mesh, skeleton, method="bbw")
    with pytest.raises(TypeError, match="method: expected one of"):
        skinlab.bind(mesh, skeleton, method=2)


@pytest.mark.parametrize("method", METHODS)
def test_degenerate_triangle_is_named(method):
    mesh, skeleton, _ = two_bone_bar()
    triangles = np.concatenate([mesh.triangles[:5], [[3, 4, 3]], mesh.triangles[5:]])
    with pytest.raises(ValueError, match=r"mesh: triangle 5 \[3, 4, 3\] is degenerate"):
        skinlab.bind(skinlab.Mesh(mesh.positions, triangles), skeleton, method=method)
    flat = mesh.positions.copy()
    flat[mesh.triangles[7]] = flat[mesh.triangles[7][0]] + np.outer([0.0, 1.0, 2.0], [1e-3, 0, 0])
    with pytest.raises(ValueError, match=r"mesh: triangle 7 .* is degenerate \(area 0\)"):
        skinlab.bind(skinlab.Mesh(flat, mesh.triangles), skeleton, method=method)


def test_nan_never_reaches_bind():
    # meshes are immutable and refuse NaN when made, so every method sees finite positions
    positions, triangles, _ = bar()
    positions[9, 1] = np.nan
    with pytest.raises(ValueError, match=r"positions: contains NaN or infinite values \(first at index \(9, 1\)\)"):
        skinlab.Mesh(positions, triangles)
    with pytest.raises((AttributeError, ValueError)):
        skinlab.Mesh(*bar()[:2]).positions[9, 1] = np.nan


class Counter:
    """A stand-in for a tqdm bar: records reset(total) and the updates."""

    def __init__(self):
        self.total, self.done = None, 0

    def reset(self, total):
        self.total, self.done = total, 0

    def update(self, n):
        self.done += n


@pytest.mark.parametrize("method", ["geodesic", "heat"])
def test_progress_reaches_its_total(method):
    mesh, skeleton, _ = two_bone_bar()
    bar_ = Counter()
    skinlab.bind(mesh, skeleton, method=method, progress=bar_)
    assert bar_.total >= skeleton.n_bones and bar_.done == bar_.total


def test_nearest_visible_bone_found_in_rounds_matches_all_rays():
    mesh, skeleton, _ = two_separate_legs()
    pose = skeleton.forward_kinematics()
    straight = skinlab.point_segment_distance(mesh.positions, pose.heads, pose.tails)
    visible = body_weights.bone_visibility(mesh.positions, mesh.triangles, pose.heads, pose.tails)
    expected = np.where(visible, straight, np.inf).min(axis=1)
    found = body_weights.nearest_visible_distance(mesh.positions, mesh.triangles, pose.heads, pose.tails, straight)
    np.testing.assert_array_equal(found, expected)
    assert np.any(expected > straight.min(axis=1))  # some vertex's nearest bone is hidden


def test_heat_ignores_a_nearer_bone_that_is_hidden():
    # the left bar's own bone runs outside it, beyond its outer side; the right bar's bone is
    # nearer to much of the left bar but hidden behind the right bar's skin, so it must not heat it
    gap, radius = 0.02, 0.08
    x = gap / 2 + radius
    left = bar(length=1.0, radius=radius, rings=21, sides=16, centre=(x, 0.0, 0.0))
    right = bar(length=1.0, radius=radius, rings=21, sides=16, centre=(-x, 0.0, 0.0))
    n = len(left[0])
    mesh = skinlab.Mesh(np.concatenate([left[0], right[0]]), np.concatenate([left[1], right[1] + n]))
    skeleton = skinlab.Skeleton(root_position=(-x, 0.95, 0.0))
    down = skinlab.quaternion.from_axis_angle((0, 0, 1), np.pi)
    across = skinlab.quaternion.from_axis_angle((0, 0, 1), np.pi / 2)  # from down to +X
    skeleton.add_bone("shin_r", length=0.9, rotation=down)
    skeleton.add_bone("bridge", parent="shin_r", length=2 * x + radius + 0.1, rotation=across)
    up = skinlab.quaternion.conjugate(skinlab.quaternion.multiply(down, across))  # back to the world's +Y
    skeleton.add_bone("outside_l", parent="bridge", length=0.8, rotation=up)
    pose = skeleton.forward_kinematics()
    np.testing.assert_allclose(pose.tails[skeleton.index("outside_l")], [x + radius + 0.1, 0.85, 0.0], atol=1e-9)
    weights = all_weights(skinlab.bind(mesh, skeleton, method="heat"))
    middle = (np.arange(len(mesh.positions)) < n) & (np.abs(mesh.positions[:, 1] - 0.5) < 0.2)
    straight = skinlab.point_segment_distance(mesh.positions, pose.heads, pose.tails)
    assert np.any(np.argmin(straight[middle], axis=1) == skeleton.index("shin_r"))  # nearer, but hidden
    assert np.max(weights[middle, skeleton.index("shin_r")]) < 1e-12


@settings(deadline=None, max_examples=15)
@given(st.integers(0, 2**32 - 1))
def test_distance_along_the_body_is_the_straight_one_where_the_bone_is_visible(seed):
    rng = np.random.default_rng(seed)
    skeleton = random_skeleton(rng, 5)
    mesh = random_mesh_around(rng, skeleton, 120)
    pose = skeleton.forward_kinematics()
    straight = skinlab.point_segment_distance(mesh.positions, pose.heads, pose.tails)
    along = body_weights.body_distances(mesh.positions, mesh.triangles, pose.heads, pose.tails, straight)
    visible = body_weights.bone_visibility(mesh.positions, mesh.triangles, pose.heads, pose.tails)
    assert np.all(along >= straight * (1 - 1e-12))
    np.testing.assert_allclose(along[visible], straight[visible], rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize(
    ("method", "missing", "package"),
    [
        ("geodesic", "embreex", "embreex"),
        ("heat", "embreex", "embreex"),
        ("heat", "robust_laplacian", "robust-laplacian"),
    ],
)
def test_a_missing_optional_library_is_named_with_the_method(monkeypatch, method, missing, package):
    monkeypatch.setitem(sys.modules, missing, None)  # import raises ImportError, as when not installed
    mesh, skeleton, _ = two_bone_bar()
    with pytest.raises(
        ImportError, match=rf'bind\(method="{method}"\) needs the {package} package: pip install {package}'
    ):
        skinlab.bind(mesh, skeleton, method=method)
    assert skinlab.bind(mesh, skeleton).method == "distance"


def test_skinlab_imports_and_binds_by_distance_without_the_optional_libraries():
    code = (
        "import sys\n"
        "sys.modules['embreex'] = sys.modules['robust_laplacian'] = None\n"
        "import skinlab\n"
        "mesh, skeleton = skinlab.models.tube()\n"
        "print(skinlab.bind(mesh, skeleton).weights.shape)\n"
        "try:\n"
        "    skinlab.bind(mesh, skeleton, method='heat')\n"
        "except ImportError as error:\n"
        "    print(error)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    shape, error = out.stdout.splitlines()
    assert shape.startswith("(") and 'bind(method="heat") needs the embreex package' in error


@pytest.mark.parametrize(
    ("old", "names"),
    [
        (
            "skinlab.core.body_weights",
            ("heat_weights", "body_distances", "bone_visibility", "closest_points_on_segment"),
        ),
        ("skinlab.core.weight_quality", ("weight_report", "leakage", "weight_matrix", "BodyParts")),
    ],
)
def test_the_old_module_paths_warn_and_give_the_same_functions(monkeypatch, old, names):
    monkeypatch.delitem(sys.modules, old, raising=False)
    with pytest.warns(DeprecationWarning, match=old.replace(".", r"\.")):
        module = importlib.import_module(old)
    new = importlib.import_module("skinlab.core.weights.quality" if "quality" in old else "skinlab.core.weights")
    assert all(getattr(module, name) is getattr(new, name) for name in names)
