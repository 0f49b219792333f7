"""The procedural models (models/shapes.py): topology, vertex counts, skeletons, caching, bad input."""

from __future__ import annotations

import math

import mesh_checks
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import skinlab
from skinlab import models

HUMANOID_TARGETS = [
    500,
    547,
    2501,
    11735,
    12000,
    18529,
    23470,
    46940,
    pytest.param(70410, marks=pytest.mark.integration),
    pytest.param(100000, marks=pytest.mark.integration),
]
"""The thesis's model sizes and the ends of the range; at 18529 the first grid gives a
surface with a tunnel through a finger, so the model must retry with another grid. The two
largest (about 13 s of CPU, a third of tests/models) run in `make test`, not `make check`."""
SIDE_BONES = ("clavicle", "upper_arm", "forearm", "hand", "pelvis", "thigh", "shin", "foot")
CENTRE_BONES = ("hips", "spine", "chest", "neck", "head")


# ----------------------------------------------------------------------- mesh checks
def winding_numbers(points, mesh):
    """Generalised winding number of each point (1 inside a closed outward mesh, 0 outside)."""
    a, b, c = (mesh.positions[mesh.triangles[:, k]] for k in range(3))
    result = []
    for q in np.atleast_2d(points):
        u, v, w = a - q, b - q, c - q
        lu, lv, lw = (np.linalg.norm(x, axis=1) for x in (u, v, w))
        det = np.einsum("ij,ij->i", u, np.cross(v, w))
        den = (
            lu * lv * lw
            + np.einsum("ij,ij->i", u, v) * lw
            + np.einsum("ij,ij->i", v, w) * lu
            + np.einsum("ij,ij->i", w, u) * lv
        )
        result.append(np.arctan2(det, den).sum() / (2.0 * np.pi))
    return np.array(result)


def assert_mesh_valid(mesh):
    assert mesh.positions.dtype == np.float64 and mesh.positions.shape == (mesh.n_vertices, 3)
    assert mesh.triangles.dtype == np.int64 and mesh.triangles.shape == (mesh.n_triangles, 3)
    assert np.all(np.isfinite(mesh.positions))
    np.testing.assert_allclose(np.linalg.norm(mesh.normals, axis=1), 1.0, atol=1e-12)
    mesh_checks.assert_closed_oriented_manifold(mesh.positions, mesh.triangles)


def segment_distance(point, heads, tails):
    d = tails - heads
    s = np.clip(np.einsum("ij,ij->i", point - heads, d) / np.einsum("ij,ij->i", d, d), 0.0, 1.0)
    return np.linalg.norm(heads + s[:, None] * d - point, axis=1)


# ------------------------------------------------------------------------------ tube
@pytest.mark.parametrize("n_bones", [2, 3])
def test_tube_is_a_closed_cylinder_over_a_chain(n_bones):
    mesh, skeleton = models.tube(n_bones=n_bones)
    assert_mesh_valid(mesh)
    assert mesh_checks.euler_characteristic(mesh.positions, mesh.triangles) == 2
    assert len(np.unique(mesh_checks.component_labels(mesh.positions, mesh.triangles))) == 1
    rings = n_bones * 16 + 1
    assert mesh.n_vertices == 24 * rings + 2
    assert mesh.n_triangles == 2 * (mesh.n_vertices - 2)
    lower, upper = mesh.bounds()
    np.testing.assert_allclose(lower, [-0.25, 0.0, -0.25], atol=1e-12)
    np.testing.assert_allclose(upper, [0.25, 2.0, 0.25], atol=1e-12)
    polygon_area = 0.5 * 24 * 0.25**2 * math.sin(2 * math.pi / 24)
    assert mesh_checks.signed_volume(mesh.positions, mesh.triangles) == pytest.approx(polygon_area * 2.0, rel=1e-9)

    assert skeleton.names == tuple(f"bone{i}" for i in range(n_bones))
    assert skeleton.parents == tuple(range(-1, n_bones - 1))
    np.testing.assert_array_equal(skeleton.root_position, [0.0, 0.0, 0.0])
    pose = skeleton.forward_kinematics()
    expected = np.linspace(0.0, 2.0, n_bones + 1)
    np.testing.assert_allclose(
        pose.heads, np.column_stack([0 * expected[:-1], expected[:-1], 0 * expected[:-1]]), atol=1e-12
    )
    np.testing.assert_allclose(pose.tails[:, 1], expected[1:], atol=1e-12)
    np.testing.assert_allclose(pose.tails[:, [0, 2]], 0.0, atol=1e-12)


@settings(max_examples=30, deadline=None, derandomize=True)
@given(
    n_bones=st.sampled_from([2, 3]),
    length=st.floats(0.1, 10.0),
    radius=st.floats(0.01, 3.0),
    rings_per_bone=st.integers(1, 12),
    segments=st.integers(3, 40),
)
def test_tube_any_valid_arguments_give_a_closed_manifold(n_bones, length, radius, rings_per_bone, segments):
    mesh, skeleton = models.tube(n_bones, length, radius, rings_per_bone, segments)
    mesh_checks.assert_closed_oriented_manifold(mesh.positions, mesh.triangles)
    assert mesh_checks.euler_characteristic(mesh.positions, mesh.triangles) == 2
    assert mesh.n_vertices == segments * (n_bones * rings_per_bone + 1) + 2
    assert mesh_checks.signed_volume(mesh.positions, mesh.triangles) > 0
    radial = np.hypot(mesh.positions[:, 0], mesh.positions[:, 2])
    assert radial.max() == pytest.approx(radius)
    np.testing.assert_allclose(skeleton.lengths, length / n_bones)
    middle = skeleton.forward_kinematics().tails[:-1]
    assert np.all(winding_numbers(middle, mesh) > 0.99)


@pytest.mark.parametrize(
    "kwargs, argument, error",
    [
        ({"n_bones": 1}, "n_bones", ValueError),
        ({"n_bones": 4}, "n_bones", ValueError),
        ({"n_bones": 2.0}, "n_bones", TypeError),
        ({"n_bones": True}, "n_bones", TypeError),
        ({"length": 0.0}, "length", ValueError),
        ({"length": float("nan")}, "length", ValueError),
        ({"radius": -0.1}, "radius", ValueError),
        ({"radius": float("inf")}, "radius", ValueError),
        ({"radius": "thick"}, "radius", TypeError),
        ({"rings_per_bone": 0}, "rings_per_bone", ValueError),
        ({"segments": 2}, "segments", ValueError),
    ],
)
def test_tube_rejects_bad_arguments(kwargs, argument, error):
    with pytest.raises(error, match=f"^{argument}: "):
        models.tube(**kwargs)


def test_tube_bends_at_the_joint():
    mesh, skeleton = models.tube()
    binding = skinlab.bind(mesh, skeleton, bones_per_vertex=1)
    skeleton.set_rotation("bone1", skinlab.quaternion.from_axis_angle([0.0, 0.0, 1.0], math.pi / 2))
    positions, _ = skinlab.skin(binding, skeleton.forward_kinematics())
    top = mesh.positions[:, 1] > 1.95
    bottom = mesh.positions[:, 1] < 0.95
    np.testing.assert_allclose(positions[bottom], mesh.positions[bottom], atol=1e-9)
    expected = np.column_stack([1.0 - mesh.positions[top, 1], 1.0 + mesh.positions[top, 0], mesh.positions[top, 2]])
    np.testing.assert_allclose(positions[top], expected, atol=1e-9)


# ----------------------------------------------------------------------------- helix
def test_helix_strands_and_rungs_are_closed_components():
    mesh, skeleton = models.helix()
    assert_mesh_valid(mesh)
    labels = mesh_checks.component_labels(mesh.positions, mesh.triangles)
    components = np.unique(labels)
    assert len(components) == 2 + 30
    assert mesh_checks.euler_characteristic(mesh.positions, mesh.triangles) == 2 * len(components)
    for label in components:
        faces = mesh.triangles[labels[mesh.triangles[:, 0]] == label]
        assert mesh_checks.signed_volume(mesh.positions, faces) > 0
    strand = np.hypot(mesh.positions[:, 0], mesh.positions[:, 2])
    assert strand.max() == pytest.approx(0.58, abs=1e-9)
    assert skeleton.names == tuple(f"bone{i}" for i in range(12))
    pose = skeleton.forward_kinematics()
    np.testing.assert_allclose(pose.heads[:, [0, 2]], 0.0, atol=1e-12)
    np.testing.assert_allclose(pose.tails[-1], [0.0, 3.0, 0.0], atol=1e-12)


def test_helix_vertex_count_follows_the_arguments():
    mesh, skeleton = models.helix(turns=1.5, n_bones=5, rungs_per_turn=4, segments=6, samples_per_turn=10)
    strand = 6 * (15 + 1) + 2
    rungs = round(4 * 1.5)
    assert mesh.n_vertices == 2 * strand + rungs * (2 * 6 + 2)
    assert len(skeleton) == 5


def test_twisting_the_chain_twists_the_helix():
    mesh, skeleton = models.helix(turns=1.0, n_bones=6, samples_per_turn=24, segments=8)
    binding = skinlab.bind(mesh, skeleton)
    for name in skeleton.names:
        skeleton.set_rotation(name, skinlab.quaternion.from_axis_angle([0.0, 1.0, 0.0], math.radians(10.0)))
    positions, _ = skinlab.skin(binding, skeleton.forward_kinematics())
    turn = np.angle((positions[:, 0] + 1j * positions[:, 2]) / (mesh.positions[:, 0] + 1j * mesh.positions[:, 2]))
    height = mesh.positions[:, 1]
    outer = np.hypot(mesh.positions[:, 0], mesh.positions[:, 2]) > 0.3
    low = np.median(-turn[outer & (height < 0.5)])
    high = np.median(-turn[outer & (height > 2.5)])
    assert math.radians(5.0) < low < math.radians(25.0)
    assert math.radians(50.0) < high < math.radians(65.0)
    radius_before = np.hypot(mesh.positions[outer, 0], mesh.positions[outer, 2])
    radius_after = np.hypot(positions[outer, 0], positions[outer, 2])
    np.testing.assert_allclose(radius_after, radius_before, rtol=0.02)


@pytest.mark.parametrize(
    "kwargs, argument, error",
    [
        ({"turns": 0}, "turns", ValueError),
        ({"turns": 51}, "turns", ValueError),
        ({"n_bones": 0}, "n_bones", ValueError),
        ({"n_bones": 3.5}, "n_bones", TypeError),
        ({"height": -1}, "height", ValueError),
        ({"radius": 0}, "radius", ValueError),
        ({"strand_radius": 0.6}, "strand_radius", ValueError),
        ({"rung_radius": 0.1}, "rung_radius", ValueError),
        ({"rungs_per_turn": 0}, "rungs_per_turn", ValueError),
        ({"segments": 2}, "segments", ValueError),
        ({"samples_per_turn": 3}, "samples_per_turn", ValueError),
    ],
)
def test_helix_rejects_bad_arguments(kwargs, argument, error):
    with pytest.raises(error, match=f"^{argument}: "):
        models.helix(**kwargs)


# -------------------------------------------------------------------------- humanoid
@pytest.mark.parametrize("target", HUMANOID_TARGETS)
def test_humanoid_is_one_closed_genus_zero_surface_at_any_size(target):
    mesh, _ = models.humanoid(target)
    assert abs(mesh.n_vertices - target) <= 0.1 * target
    assert mesh.n_vertices == target
    assert_mesh_valid(mesh)
    assert mesh_checks.euler_characteristic(mesh.positions, mesh.triangles) == 2
    assert mesh.n_triangles == 2 * mesh.n_vertices - 4
    assert len(np.unique(mesh_checks.component_labels(mesh.positions, mesh.triangles))) == 1
    assert 0.03 < mesh_checks.signed_volume(mesh.positions, mesh.triangles) < 0.1


@pytest.fixture(scope="module")
def body():
    return models.humanoid()


def test_humanoid_has_the_named_skeleton(body):
    _, skeleton = body
    names = set(skeleton.names)
    required = set(CENTRE_BONES) | {f"{bone}{side}" for bone in SIDE_BONES for side in models.HUMANOID_SIDES}
    assert required <= names
    assert len(skeleton) >= 15
    assert len(skeleton) == 43
    assert skeleton.names[0] == "hips" and skeleton.parents[0] == -1
    np.testing.assert_allclose(skeleton.root_position, [0.0, 0.95, 0.0])
    for side in models.HUMANOID_SIDES:
        assert skeleton.parent(f"pelvis{side}") == "hips"
        assert skeleton.parent(f"clavicle{side}") == "chest"
        assert skeleton.parent(f"thigh{side}") == f"pelvis{side}"
        for digit in models.HUMANOID_FINGERS:
            assert skeleton.parent(f"{digit}1{side}") == f"hand{side}"
            assert skeleton.parent(f"{digit}2{side}") == f"{digit}1{side}"


def test_humanoid_stands_on_the_ground_facing_forward(body):
    mesh, skeleton = body
    lower, upper = mesh.bounds()
    assert lower[1] == pytest.approx(0.0, abs=0.005)
    assert upper[1] == pytest.approx(1.8, abs=0.03)
    pose = skeleton.forward_kinematics()
    for side in models.HUMANOID_SIDES:
        foot = pose.index(f"foot{side}")
        assert pose.tails[foot, 2] - pose.heads[foot, 2] > 0.1
    head = pose.index("head")
    assert pose.tails[head, 1] - pose.heads[head, 1] > 0.15


@pytest.mark.parametrize("target", [500, 2501, 12000])
def test_every_bone_lies_inside_the_body(target):
    mesh, skeleton = models.humanoid(target)
    pose = skeleton.forward_kinematics()
    samples = np.concatenate([pose.heads, pose.tails, (pose.heads + pose.tails) / 2])
    inside = winding_numbers(samples, mesh)
    outside = [name for name, w in zip(3 * list(pose.names), inside) if abs(w - 1.0) > 1e-6]
    assert outside == []


def test_skeleton_is_mirror_symmetric(body):
    _, skeleton = body
    pose = skeleton.forward_kinematics()
    mirror = np.array([-1.0, 1.0, 1.0])
    for i, name in enumerate(pose.names):
        if name.endswith("_l"):
            j = pose.index(name[:-2] + "_r")
            np.testing.assert_allclose(pose.heads[j], pose.heads[i] * mirror, atol=1e-12)
            np.testing.assert_allclose(pose.tails[j], pose.tails[i] * mirror, atol=1e-12)
            assert pose.tails[i, 0] > 0.0
            parent = pose.names[pose.parents[i]]
            assert pose.names[pose.parents[j]] == (parent[:-2] + "_r" if parent.endswith("_l") else parent)
        elif not name.endswith("_r"):
            np.testing.assert_allclose(pose.tails[i, 0], 0.0, atol=1e-12)


def test_mesh_is_nearly_mirror_symmetric(body):
    mesh, _ = body
    lower, upper = mesh.bounds()
    np.testing.assert_allclose(lower[0], -upper[0], atol=0.005)
    a, b, c = (mesh.positions[mesh.triangles[:, k]] for k in range(3))
    volume = np.einsum("ij,ij->i", a, np.cross(b, c)) / 6.0
    centroid = (volume[:, None] * (a + b + c) / 4.0).sum(axis=0) / volume.sum()
    assert abs(centroid[0]) < 0.001
    sample = np.random.default_rng(7).choice(mesh.n_vertices, 400, replace=False)
    mirrored = mesh.positions[sample] * [-1.0, 1.0, 1.0]
    nearest = np.min(np.linalg.norm(mirrored[:, None, :] - mesh.positions[None, :, :], axis=2), axis=1)
    assert nearest.max() < 0.02


def test_arms_are_spread_and_legs_apart(body):
    mesh, skeleton = body
    pose = skeleton.forward_kinematics()
    torso = [pose.index(n) for n in ("hips", "spine", "chest")]
    for side, sign in (("_l", 1.0), ("_r", -1.0)):
        hand = pose.index(f"hand{side}")
        assert sign * pose.tails[hand, 0] > 0.6
        assert segment_distance(pose.tails[hand], pose.heads[torso], pose.tails[torso]).min() > 0.5
        elbow = pose.tails[pose.index(f"upper_arm{side}")]
        assert segment_distance(elbow, pose.heads[torso], pose.tails[torso]).min() > 0.2
    ankles = [pose.tails[pose.index(f"shin{side}")] for side in models.HUMANOID_SIDES]
    assert np.linalg.norm(ankles[0] - ankles[1]) > 0.3
    below_crotch = mesh.positions[:, 1] < 0.7
    assert np.all(np.abs(mesh.positions[below_crotch, 0]) > 0.03)


def test_binding_keeps_the_legs_apart(body):
    """The thesis's reason for the spread rest pose: the right leg barely moves the left one.

    Four bones per vertex always reach some bone of the other leg, but with the legs apart
    its inverse-square weight stays small below the knee."""
    mesh, skeleton = body
    binding = skinlab.bind(mesh, skeleton)
    right = np.array([name.endswith("_r") for name in binding.names])
    weight_right = (binding.weights * right[binding.bone_indices]).sum(axis=1)
    x, y = mesh.positions[:, 0], mesh.positions[:, 1]
    assert weight_right[(x > 0.0) & (y < 0.45)].max() < 0.1
    assert weight_right[(x > 0.0) & (y < 0.2)].max() < 0.04
    assert weight_right[(x > 0.0) & (y < 0.45)].mean() < 0.03


def test_humanoid_surface_is_smooth(body):
    mesh, _ = body
    a, b, c = (mesh.positions[mesh.triangles[:, k]] for k in range(3))
    face = np.cross(b - a, c - a)
    face /= np.linalg.norm(face, axis=1, keepdims=True)
    edges = mesh_checks.directed_edges(mesh.triangles)
    n = mesh.n_vertices
    owner = np.tile(np.arange(mesh.n_triangles), 3)
    order = np.argsort(edges[:, 0] * n + edges[:, 1])
    reverse = np.searchsorted((edges[:, 0] * n + edges[:, 1])[order], edges[:, 1] * n + edges[:, 0])
    neighbour = owner[order][reverse]
    angle = np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", face[owner], face[neighbour]), -1.0, 1.0)))
    body_edges = np.abs(mesh.positions[edges[:, 0], 0]) < 0.6
    assert np.median(angle) < 6.0
    assert np.quantile(angle[body_edges], 0.99) < 25.0
    assert angle[body_edges].max() < 60.0
    assert angle.max() < 150.0


def test_humanoid_is_deterministic():
    mesh, skeleton = models.humanoid(2501)
    fresh_mesh, fresh_skeleton = models.shapes._humanoid.__wrapped__(2501)
    np.testing.assert_array_equal(mesh.positions, fresh_mesh.positions)
    np.testing.assert_array_equal(mesh.triangles, fresh_mesh.triangles)
    np.testing.assert_array_equal(skeleton.rotations, fresh_skeleton.rotations)
    np.testing.assert_array_equal(skeleton.lengths, fresh_skeleton.lengths)


@pytest.mark.parametrize("make", [lambda: models.humanoid(2501), lambda: models.tube(), lambda: models.helix()])
def test_returned_models_cannot_change_later_results(make):
    mesh, skeleton = make()
    positions, triangles = mesh.positions.copy(), mesh.triangles.copy()
    rotations, root = skeleton.rotations, skeleton.root_position
    for array in (mesh.positions, mesh.triangles, mesh.normals):
        with pytest.raises(ValueError, match="read-only"):
            array[:] = 0
    skeleton.set_rotation(skeleton.names[-1], [0.0, 1.0, 0.0, 0.0])
    skeleton.add_bone("extra", parent=skeleton.names[0])
    skeleton.root_position = (5.0, 5.0, 5.0)
    again, skeleton_again = make()
    np.testing.assert_array_equal(again.positions, positions)
    np.testing.assert_array_equal(again.triangles, triangles)
    np.testing.assert_allclose(np.linalg.norm(again.normals, axis=1), 1.0)
    np.testing.assert_array_equal(skeleton_again.rotations, rotations)
    np.testing.assert_array_equal(skeleton_again.root_position, root)
    assert "extra" not in skeleton_again.names


def test_bind_pose_local_frames_follow_the_bones(body):
    _, skeleton = body
    pose = skeleton.forward_kinematics()
    forward = skinlab.quaternion.rotate([0.0, 0.0, 1.0], pose.orientations)
    direction = (pose.tails - pose.heads) / skeleton.lengths[:, None]
    np.testing.assert_allclose(skinlab.quaternion.rotate([0.0, 1.0, 0.0], pose.orientations), direction, atol=1e-12)
    limbs = [i for i, name in enumerate(pose.names) if not name.startswith(("foot", "toe"))]
    assert np.all(forward[limbs, 2] > 0.4)


@pytest.mark.parametrize(
    ("target", "error"),
    [(499, ValueError), (100001, ValueError), (0, ValueError), (-5, ValueError)]
    + [(target, TypeError) for target in (12000.0, "12000", None, True, 2.5)],
)
def test_humanoid_rejects_bad_targets(target, error):
    with pytest.raises(error, match="^target_vertices: "):
        models.humanoid(target)


def test_humanoid_accepts_numpy_integers():
    mesh, _ = models.humanoid(np.int64(547))
    assert mesh.n_vertices == 547


def test_humanoid_skeleton_is_the_humanoids_without_the_mesh():
    alone, (_, bound) = models.humanoid_skeleton(), models.humanoid(2000)
    assert alone.names == bound.names and alone.parents == bound.parents
    np.testing.assert_array_equal(alone.rotations, bound.rotations)
    np.testing.assert_array_equal(alone.forward_kinematics().tails, bound.forward_kinematics().tails)
    assert alone is not models.humanoid_skeleton()
