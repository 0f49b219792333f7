"""skinlab.course.binding_weights (notebook 04): its figures, data and the references of its exercises."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.figure import Figure

import skinlab
from skinlab import models
from skinlab.course import binding_weights, registry
from skinlab.course._style import export


@pytest.mark.parametrize("name", ["influence_zones", "falloff_exponents", "bones_per_vertex"])
def test_binding_figures_are_registered_and_export(name, tmp_path):
    spec = registry.FIGURES[name]
    fig = spec.function()
    assert isinstance(fig, Figure)
    written = export(fig, tmp_path / name, ("png", "svg", "pdf"))
    assert [p.suffix for p in written] == [".png", ".svg", ".pdf"]
    assert {"influence_zones": 7, "bones_per_vertex": 8}.get(name) == spec.thesis_figure


def test_closing_the_legs_binds_left_to_right(humanoid):
    data = binding_weights.leg_crosstalk_data(angles=(0.0, 9.0), target_vertices=3000)
    assert data["n_left"] > 100
    assert data["bound"][1] > 2 * data["bound"][0]
    assert data["max_shift"][1] > 3 * data["max_shift"][0]
    mesh, skeleton = humanoid
    closed_mesh, closed_skeleton = binding_weights.close_legs(mesh, skeleton, 9.0)
    gap = lambda m, s: np.ptp(m.positions[m.positions[:, 1] < 0.3, 0])  # noqa: E731
    assert gap(closed_mesh, closed_skeleton) < gap(mesh, skeleton)
    left_foot = closed_skeleton.forward_kinematics().heads[closed_skeleton.index("foot_l")]
    assert left_foot[0] < skeleton.forward_kinematics().heads[skeleton.index("foot_l")][0]


def test_nearest_bones_reference_passes_and_the_farthest_get_a_hint(capsys):
    assert binding_weights.check_nearest_bones(binding_weights._nearest_bones_reference)
    assert not binding_weights.check_nearest_bones(lambda d, k: np.argsort(d)[::-1][:k])
    assert "farthest" in capsys.readouterr().out
    assert registry.EXERCISES["nearest_bones"].checker(registry._reference("nearest_bones"), verbose=False)


def test_nearest_bones_reference_matches_a_sort():
    rng = np.random.default_rng(41)
    for _ in range(20):
        distances = rng.uniform(0.0, 3.0, 9)
        k = int(rng.integers(1, 10))
        assert sorted(distances[binding_weights._nearest_bones_reference(distances, k)]) == sorted(distances)[:k]


def test_leakage_data_shows_heat_and_geodesic_closing_the_calf_leak():
    data = binding_weights.leakage_data(3000)
    calf = data["leaks"].index("calf_l -> leg_r")
    assert data["distance"][calf] > 0.005
    assert data["heat"][calf] < data["distance"][calf] / 10
    assert data["geodesic"][calf] < data["distance"][calf] / 10
    assert len(data["heat"]) == len(data["leaks"])


def test_binding_methods_figure_titles_each_method(gl_renderer):
    fig = binding_weights.binding_methods(3000)
    titles = [ax.get_title() for ax in fig.axes]
    for method in skinlab.BIND_METHODS:
        assert binding_weights.METHOD_TITLES[method] in titles
    means = [float(t.split("mean ")[1].split(" %")[0]) for t in titles if t.startswith("mean ")]
    assert len(means) == 3 and means[0] > means[1]


def test_point_segment_distance_reference_matches_the_package():
    rng = np.random.default_rng(103)
    points, heads, tails = rng.normal(size=(3, 40, 3)) * 2.0
    tails[:5] = heads[:5]  # zero-length bones too
    expected = [
        skinlab.point_segment_distance(p[None], h[None], t[None])[0, 0] for p, h, t in zip(points, heads, tails)
    ]
    got = [registry._reference("point_segment_distance")(p, h, t) for p, h, t in zip(points, heads, tails)]
    assert np.allclose(got, expected, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("exponent", [1.0, 2.0, 3.5])
def test_binding_weights_reference_matches_bind(exponent):
    mesh, skeleton = models.tube()
    binding = skinlab.bind(mesh, skeleton, bones_per_vertex=skeleton.n_bones, exponent=exponent)
    pose = skeleton.forward_kinematics()
    distances = skinlab.point_segment_distance(mesh.positions, pose.heads, pose.tails)
    bone_indices, weights = binding.padded(skeleton.n_bones)[:2]
    checked = 0
    for vertex in range(mesh.n_vertices):
        d = distances[vertex, bone_indices[vertex]]
        if np.min(d) < 1e-9:
            continue  # on a bone: the package's weight 1 there, the formula divides by zero
        assert np.allclose(registry._reference("binding_weights")(d, exponent), weights[vertex], atol=1e-12)
        checked += 1
    assert checked > mesh.n_vertices // 2


def test_cotangent_weight_reference_matches_robust_laplacian():
    # on two acute flat triangles every edge is Delaunay, so the intrinsic Delaunay Laplacian
    # keeps the mesh as it is: its entry for the shared edge is minus the cotangent weight
    import robust_laplacian

    rng = np.random.default_rng(105)
    checked = 0
    while checked < 20:
        p, q, a, b = np.concatenate([rng.normal(size=(4, 2)), np.zeros((4, 1))], axis=1)
        if np.cross(q - p, a - p)[2] * np.cross(q - p, b - p)[2] >= 0:
            continue  # a and b must lie on opposite sides of the edge
        angles = [
            np.arccos(_cos(x, y, z)) for x, y, z in ((a, p, q), (p, q, a), (q, a, p), (b, p, q), (p, q, b), (q, b, p))
        ]
        if max(angles) > np.radians(85) or min(angles) < 0.2:
            continue  # acute triangles: robust_laplacian's tufted cover then flips no edge either
        laplacian, _ = robust_laplacian.mesh_laplacian(np.array([p, q, a, b]), np.array([[0, 1, 2], [1, 0, 3]]))
        assert registry._reference("cotangent_weight")(p, q, a, b) == pytest.approx(-laplacian[0, 1], rel=1e-6)
        checked += 1


def _cos(apex, u, v):
    e1, e2 = u - apex, v - apex
    return e1 @ e2 / np.linalg.norm(e1) / np.linalg.norm(e2)


def test_heat_jacobi_steps_converge_to_the_solved_heat_equation():
    rng = np.random.default_rng(106)
    n = 6
    upper = np.triu(rng.uniform(0.2, 1.0, (n, n)), 1)
    cot = upper + upper.T
    mass, heat = rng.uniform(0.5, 1.0, n), rng.uniform(1.0, 5.0, n)
    source = (np.arange(n) < 3).astype(float)
    laplacian = np.diag(cot.sum(axis=1)) - cot
    solved = np.linalg.solve(laplacian + np.diag(mass * heat), mass * heat * source)
    w = np.zeros(n)
    for _ in range(500):
        w = registry._reference("heat_jacobi_step")(cot, mass, heat, source, w)
    np.testing.assert_allclose(w, solved, atol=1e-10)


def test_a_bone_that_is_not_there_is_a_value_error():
    with pytest.raises(ValueError, match="pick one of"):
        registry.EXERCISES["winning_bone"].checker("leg")
