import numpy as np
import pytest
import scipy.spatial
from hypothesis import given, settings
from hypothesis import strategies as st

import skinlab
from skinlab import artifacts, models
from skinlab import quaternion as Q
from strategies import unit_quaternions

CUBE_POSITIONS = np.array([[x, y, z] for x in (0.0, 1.0) for y in (0.0, 1.0) for z in (0.0, 1.0)])
CUBE_TRIANGLES = np.array(
    [
        [0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5],  # x = 0, x = 1
        [0, 4, 5], [0, 5, 1], [2, 3, 7], [2, 7, 6],  # y = 0, y = 1
        [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3],  # z = 0, z = 1
    ]
)  # fmt: skip


def uv_sphere(radius=1.0, n_lat=24, n_lon=48):
    """A closed UV sphere, outward triangles."""
    theta = np.linspace(0.0, np.pi, n_lat + 1)[1:-1]
    phi = 2.0 * np.pi * np.arange(n_lon) / n_lon
    rings = radius * np.stack(
        [
            np.sin(theta)[:, None] * np.cos(phi),
            np.cos(theta)[:, None] * np.ones_like(phi),
            np.sin(theta)[:, None] * np.sin(phi),
        ],
        -1,
    ).reshape(-1, 3)
    positions = np.concatenate([[[0.0, radius, 0.0]], rings, [[0.0, -radius, 0.0]]])
    triangles = []
    for j in range(n_lon):
        k = (j + 1) % n_lon
        triangles.append([0, 1 + k, 1 + j])
        for i in range(n_lat - 2):
            a, b = 1 + i * n_lon + j, 1 + i * n_lon + k
            c, d = a + n_lon, b + n_lon
            triangles += [[a, b, d], [a, d, c]]
        last = 1 + (n_lat - 2) * n_lon
        triangles.append([len(positions) - 1, last + j, last + k])
    triangles = np.array(triangles)
    if artifacts.mesh_volume(positions, triangles) < 0:
        triangles = triangles[:, ::-1]
    return positions, triangles


def polygon_area(n, radius):
    """Area of the regular n-gon inscribed in a circle."""
    return 0.5 * n * radius**2 * np.sin(2.0 * np.pi / n)


# ------------------------------------------------------------------------------ volume
def test_cube_volume():
    assert artifacts.mesh_volume(CUBE_POSITIONS, CUBE_TRIANGLES) == pytest.approx(1.0, abs=1e-15)
    box = CUBE_POSITIONS * [2.0, 3.0, 0.5] + [10.0, -4.0, 7.0]
    assert artifacts.mesh_volume(box, CUBE_TRIANGLES) == pytest.approx(3.0, rel=1e-12)
    assert artifacts.mesh_volume(box, CUBE_TRIANGLES[:, ::-1]) == pytest.approx(-3.0, rel=1e-12)


def test_sphere_volume_against_its_convex_hull_and_the_formula():
    positions, triangles = uv_sphere(radius=0.7)
    volume = artifacts.mesh_volume(positions, triangles)
    assert volume == pytest.approx(scipy.spatial.ConvexHull(positions).volume, rel=1e-12)
    assert volume == pytest.approx(4.0 / 3.0 * np.pi * 0.7**3, rel=0.01)


def test_close_holes_caps_an_open_tube():
    mesh, _ = models.tube(segments=32)
    closed = artifacts.mesh_volume(mesh.positions, mesh.triangles)
    centres = [mesh.n_vertices - 2, mesh.n_vertices - 1]
    sides = mesh.triangles[~np.isin(mesh.triangles, centres).any(axis=1)]
    assert artifacts.mesh_volume(mesh.positions, sides, close_holes=True) == pytest.approx(closed, rel=1e-12)
    assert artifacts.mesh_volume(mesh.positions, sides) != pytest.approx(closed, rel=0.01)
    assert artifacts.mesh_volume(mesh.positions, mesh.triangles, close_holes=True) == closed
    assert closed == pytest.approx(2.0 * polygon_area(32, 0.25), rel=1e-12)


# ------------------------------------------------------------------------ cross-section
@pytest.mark.parametrize("height", [0.5, 0.53125, 1.0, 1.77])  # 0.5 and 1.0 lie exactly on a ring
def test_cylinder_cross_section_is_its_polygon(height):
    mesh, _ = models.tube(segments=24)
    area = artifacts.cross_section_area(mesh.positions, mesh.triangles, [0.0, height, 0.0], [0.0, 1.0, 0.0])
    assert area == pytest.approx(polygon_area(24, 0.25), rel=1e-12)
    fine, _ = models.tube(segments=256, rings_per_bone=2)
    area = artifacts.cross_section_area(fine.positions, fine.triangles, [0.0, height, 0.0], [0.0, -2.0, 0.0])
    assert area == pytest.approx(np.pi * 0.25**2, rel=1e-3)


@pytest.mark.parametrize("tilt", np.radians([10.0, 35.0, 60.0]))
def test_oblique_section_of_a_prism_is_the_stretched_polygon(tilt):
    mesh, _ = models.tube(segments=20, rings_per_bone=3)
    normal = [np.sin(tilt), np.cos(tilt), 0.0]
    area = artifacts.cross_section_area(mesh.positions, mesh.triangles, [0.0, 1.0, 0.0], normal)
    assert area == pytest.approx(polygon_area(20, 0.25) / np.cos(tilt), rel=1e-12)


def test_cube_section_through_the_centre_along_the_diagonal_is_a_regular_hexagon():
    area = artifacts.cross_section_area(CUBE_POSITIONS, CUBE_TRIANGLES, [0.5, 0.5, 0.5], [1.0, 1.0, 1.0])
    assert area == pytest.approx(3.0 * np.sqrt(3.0) / 4.0, rel=1e-12)
    loops = artifacts.cross_section_loops(CUBE_POSITIONS, CUBE_TRIANGLES, [0.5, 0.5, 0.5], [1.0, 1.0, 1.0])
    assert len(loops) == 1
    np.testing.assert_allclose(loops[0] @ np.ones(3), 1.5)


def test_the_section_around_the_origin_is_measured():
    thin, _ = models.tube(radius=0.2, segments=16)
    thick, _ = models.tube(radius=0.5, segments=16)
    positions = np.concatenate([thin.positions, thick.positions + [3.0, 0.0, 0.0]])
    triangles = np.concatenate([thin.triangles, thick.triangles + thin.n_vertices])
    up = [0.0, 1.0, 0.0]
    loops = artifacts.cross_section_loops(positions, triangles, [0.0, 0.7, 0.0], up)
    assert len(loops) == 2

    def area(origin):
        return artifacts.cross_section_area(positions, triangles, origin, up)

    assert area([0.0, 0.7, 0.0]) == pytest.approx(polygon_area(16, 0.2))
    assert area([3.1, 0.7, 0.2]) == pytest.approx(polygon_area(16, 0.5))
    assert area([1.0, 0.7, 0.0]) == pytest.approx(polygon_area(16, 0.2))  # nearer the thin tube
    assert area([2.0, 0.7, 0.0]) == pytest.approx(polygon_area(16, 0.5))
    assert area([0.0, 5.0, 0.0]) == 0.0
    assert artifacts.cross_section_loops(positions, triangles, [0.0, -1.0, 0.0], up) == []


@settings(max_examples=25, deadline=None)
@given(q=unit_quaternions, shift=st.lists(st.floats(-5.0, 5.0), min_size=3, max_size=3), height=st.floats(0.05, 1.95))
def test_measurements_do_not_depend_on_placement(q, shift, height):
    mesh, _ = models.tube(segments=12, rings_per_bone=3)
    reference_area = artifacts.cross_section_area(mesh.positions, mesh.triangles, [0.0, height, 0.0], [0.2, 1.0, 0.1])
    moved = Q.rotate(mesh.positions, q) + shift
    area = artifacts.cross_section_area(
        moved, mesh.triangles, Q.rotate([0.0, height, 0.0], q) + shift, Q.rotate([0.2, 1.0, 0.1], q)
    )
    assert area == pytest.approx(reference_area, rel=1e-9)
    assert artifacts.mesh_volume(moved, mesh.triangles) == pytest.approx(
        artifacts.mesh_volume(mesh.positions, mesh.triangles), rel=1e-9
    )


def test_section_and_volume_check_their_arguments():
    with pytest.raises(ValueError, match="normal: must not be the zero vector"):
        artifacts.cross_section_area(CUBE_POSITIONS, CUBE_TRIANGLES, [0.5, 0.5, 0.5], [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"positions: expected shape \(\.\.\., 3\)"):
        artifacts.mesh_volume(CUBE_POSITIONS[:, :2], CUBE_TRIANGLES)
    with pytest.raises(ValueError, match=r"triangles: vertex indices must be in 0..7"):
        artifacts.mesh_volume(CUBE_POSITIONS, CUBE_TRIANGLES + 1)
    with pytest.raises(TypeError, match="triangles: expected integer vertex indices"):
        artifacts.mesh_volume(CUBE_POSITIONS, CUBE_TRIANGLES * 1.0)
    with pytest.raises(ValueError, match=r"origin: expected shape \(\.\.\., 3\)"):
        artifacts.cross_section_loops(CUBE_POSITIONS, CUBE_TRIANGLES, [0.5, 0.5], [1.0, 0.0, 0.0])


# ----------------------------------------------------------------------------- sweeps
ANGLES = np.radians([0.0, 45.0, 90.0, 135.0, 180.0])


@pytest.fixture(scope="module")
def tube():
    mesh, skeleton = models.tube()
    return mesh, skeleton, skinlab.bind(mesh, skeleton)


def test_twist_sweep_lbs_collapses_and_dqs_does_not(tube):
    mesh, skeleton, binding = tube
    lbs = artifacts.twist_sweep(mesh, skeleton, "bone1", ANGLES, method="lbs")
    dqs = artifacts.twist_sweep(binding, skeleton, "bone1", ANGLES, method="dqs")
    assert (lbs.kind, lbs.method, lbs.bone, dqs.method) == ("twist", "lbs", "bone1", "dqs")
    assert lbs.rest_area == pytest.approx(polygon_area(24, 0.25), rel=1e-12)
    assert lbs.rest_min_radius == pytest.approx(0.25, rel=1e-12)
    assert lbs.rest_volume == pytest.approx(2.0 * polygon_area(24, 0.25), rel=1e-12)
    assert lbs.radius_ratio[-1] < 0.2
    assert dqs.radius_ratio[-1] > 0.9
    # The joint ring is weighted half and half: LBS shrinks it to cos(angle / 2) of its radius.
    np.testing.assert_allclose(lbs.radius_ratio, np.cos(ANGLES / 2), atol=1e-9)
    np.testing.assert_allclose(lbs.area_ratio, np.cos(ANGLES / 2) ** 2, atol=1e-9)
    np.testing.assert_allclose(dqs.radius_ratio, 1.0, atol=1e-9)
    np.testing.assert_allclose(dqs.area_ratio, 1.0, atol=1e-9)
    assert np.all(np.diff(lbs.volume) < 0)
    assert np.all(dqs.volume_ratio > 0.99)
    np.testing.assert_allclose(lbs.degrees, [0.0, 45.0, 90.0, 135.0, 180.0])


def test_bend_sweep_flattens_with_lbs(tube):
    mesh, skeleton, binding = tube
    angles = np.radians([0.0, 30.0, 60.0, 90.0, 120.0])
    lbs = artifacts.bend_sweep(binding, skeleton, "bone1", angles)
    dqs = artifacts.bend_sweep(binding, skeleton, "bone1", angles, method="dqs", axis=(1.0, 0.3, 0.0))
    # Half-and-half blending squeezes the ring in the bending plane by cos(angle / 2).
    np.testing.assert_allclose(lbs.area_ratio, np.cos(angles / 2), atol=1e-9)
    np.testing.assert_allclose(lbs.radius_ratio, np.cos(angles / 2), atol=1e-9)
    np.testing.assert_allclose(dqs.area_ratio, 1.0, atol=1e-9)
    assert np.all(np.diff(lbs.volume) < 0)
    assert np.all(dqs.volume > lbs.volume - 1e-12)
    text = lbs.table()
    assert text.splitlines()[0] == "bend of 'bone1' with LBS"
    assert len(text.splitlines()) == 2 + len(angles)


def test_sweeps_leave_the_skeleton_alone_and_accept_a_binding(tube):
    mesh, skeleton, binding = tube
    before = skeleton.rotations
    from_mesh = artifacts.twist_sweep(mesh, skeleton, "bone1", ANGLES[:3], bones_per_vertex=2)
    from_binding = artifacts.twist_sweep(binding, skeleton, "bone1", ANGLES[:3])
    np.testing.assert_array_equal(skeleton.rotations, before)
    np.testing.assert_allclose(from_mesh.area, from_binding.area)
    np.testing.assert_allclose(from_mesh.volume, from_binding.volume)


def test_sweeps_check_their_arguments(tube):
    mesh, skeleton, binding = tube
    with pytest.raises(ValueError, match="bone: 'bone0' is the root"):
        artifacts.twist_sweep(mesh, skeleton, "bone0", ANGLES)
    with pytest.raises(ValueError, match="bone: expected one of 'bone0', 'bone1', got 'elbow'"):
        artifacts.twist_sweep(mesh, skeleton, "elbow", ANGLES)
    with pytest.raises(TypeError, match="bone: expected one of .*, got int"):
        artifacts.twist_sweep(mesh, skeleton, 1, ANGLES)
    with pytest.raises(ValueError, match="method: expected one of 'lbs', 'dqs', 'delta_mush', got 'matrix'"):
        artifacts.twist_sweep(mesh, skeleton, "bone1", ANGLES, method="matrix")
    with pytest.raises(ValueError, match="angles: expected a non-empty 1-D array"):
        artifacts.twist_sweep(mesh, skeleton, "bone1", [])
    with pytest.raises(ValueError, match="angles: contains NaN"):
        artifacts.twist_sweep(mesh, skeleton, "bone1", [0.0, np.nan])
    with pytest.raises(ValueError, match="angles: a bend of 180 degrees"):
        artifacts.bend_sweep(mesh, skeleton, "bone1", ANGLES)
    with pytest.raises(ValueError, match="axis: must not be parallel to the bone"):
        artifacts.bend_sweep(mesh, skeleton, "bone1", ANGLES[:2], axis=(0.0, 2.0, 0.0))
    with pytest.raises(TypeError, match="mesh: expected Mesh or Binding, got"):
        artifacts.twist_sweep(mesh.positions, skeleton, "bone1", ANGLES)
    with pytest.raises(TypeError, match="skeleton: expected Skeleton, got NoneType"):
        artifacts.twist_sweep(mesh, None, "bone1", ANGLES)
    _, three = models.tube(n_bones=3)
    with pytest.raises(ValueError, match="mesh: the binding was made for a skeleton with other bones"):
        artifacts.twist_sweep(binding, three, "bone1", ANGLES)


def test_joint_plane_passes_through_the_head_along_the_bisector(tube):
    _, skeleton, _ = tube
    origin, normal = artifacts.joint_plane(skeleton.forward_kinematics(), "bone1")
    np.testing.assert_allclose(origin, [0.0, 1.0, 0.0])
    np.testing.assert_allclose(normal, [0.0, 1.0, 0.0])
    bent = skeleton.copy()
    bent.set_rotation("bone1", skinlab.joint_rotation(skeleton.rotation("bone1"), bend_z=90.0))
    origin, normal = artifacts.joint_plane(bent.forward_kinematics(), "bone1")
    np.testing.assert_allclose(origin, [0.0, 1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(normal, np.array([-1.0, 1.0, 0.0]) / np.sqrt(2.0), atol=1e-12)


def test_joint_plane_checks_its_arguments(tube):
    _, skeleton, _ = tube
    pose = skeleton.forward_kinematics()
    with pytest.raises(ValueError, match="bone: 'bone0' is the root"):
        artifacts.joint_plane(pose, "bone0")
    with pytest.raises(TypeError, match="bone: expected one of .*, got int"):
        artifacts.joint_plane(pose, 1)
    with pytest.raises(TypeError, match="pose: expected Pose, got Skeleton"):
        artifacts.joint_plane(skeleton, "bone1")


def test_humanoid_forearm_twist_pinches_with_lbs_only():
    mesh, skeleton = models.humanoid()
    binding = skinlab.bind(mesh, skeleton)
    lbs = artifacts.twist_sweep(binding, skeleton, "forearm_l", np.radians([0.0, 90.0, 180.0]))
    dqs = artifacts.twist_sweep(binding, skeleton, "forearm_l", np.radians([0.0, 90.0, 180.0]), method="dqs")
    # The section at the elbow is the arm's (about 4.6 cm in radius), not the torso's.
    assert lbs.rest_area == pytest.approx(np.pi * 0.046**2, rel=0.1)
    assert lbs.radius_ratio[-1] < 0.2
    assert lbs.area_ratio[-1] < 0.05
    assert dqs.radius_ratio[-1] > 0.9
    assert dqs.area_ratio[-1] > 0.9
    assert lbs.volume_ratio[-1] < dqs.volume_ratio[-1]
