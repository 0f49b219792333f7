"""Figures and exercises of notebooks 04 (binding weights) and 05 (the shader)."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.figure import Figure
from twins import twin

import skinlab
from skinlab import joint_rotation
from skinlab import quaternion as quat
from skinlab.course import binding_weights, registry, shader
from skinlab.course._style import export
from skinlab.render.uniforms import pack_lbs


@pytest.mark.parametrize("name", ["influence_zones", "falloff_exponents", "bones_per_vertex"])
def test_binding_figures_are_registered_and_export(name, tmp_path):
    spec = registry.FIGURES[name]
    fig = spec.function()
    assert isinstance(fig, Figure)
    written = export(fig, tmp_path / name, ("png", "svg", "pdf"))
    assert [p.suffix for p in written] == [".png", ".svg", ".pdf"]
    assert {"influence_zones": 7, "bones_per_vertex": 8}.get(name) == spec.thesis_figure


def test_one_bone_per_vertex_folds_and_four_do_not():
    mesh, skeleton = binding_weights.strip_2d(n_bones=4, columns_per_bone=10, rows=6)
    posed = skeleton.copy()
    posed.set_rotation("b1", joint_rotation(skeleton.rotation("b1"), bend_z=90.0))
    pose = posed.forward_kinematics()
    folded = {
        k: shader.folded_triangles(skinlab.skin(skinlab.bind(mesh, skeleton, k), pose)[0], mesh.triangles)
        for k in (1, 2, 4)
    }
    assert folded[1] > 0
    assert folded[2] == 0 and folded[4] == 0
    assert shader.folded_triangles(mesh.positions, mesh.triangles) == 0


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


def test_exercise_references_pass_and_mistakes_get_hints(capsys):
    assert binding_weights.check_nearest_bones(binding_weights._nearest_bones_reference)
    assert shader.check_pack_bone_uniforms(shader._pack_bone_uniforms_reference)
    assert not binding_weights.check_nearest_bones(lambda d, k: np.argsort(d)[::-1][:k])
    assert "farthest" in capsys.readouterr().out

    pack = twin(shader._pack_bone_uniforms_reference)

    def w_last(pose, max_bones):
        rotations, positions = pack(pose, max_bones)
        rotations[: pose.n_bones] = quat.to_xyzw(pose.orientations)
        return rotations, positions

    assert not shader.check_pack_bone_uniforms(w_last)
    assert "w first" in capsys.readouterr().out
    assert not shader.check_pack_bone_uniforms(lambda pose, m: None)
    assert "not attempted" in capsys.readouterr().out
    for name in ("nearest_bones", "pack_bone_uniforms"):
        assert registry.EXERCISES[name].checker(registry._reference(name), verbose=False)


def test_nearest_bones_reference_matches_a_sort():
    rng = np.random.default_rng(41)
    for _ in range(20):
        distances = rng.uniform(0.0, 3.0, 9)
        k = int(rng.integers(1, 10))
        assert sorted(distances[binding_weights._nearest_bones_reference(distances, k)]) == sorted(distances)[:k]


def test_uniform_reference_is_what_the_renderer_uploads(tube):
    _, rest = tube
    skeleton = rest.copy()
    skeleton.set_rotation(rest.names[1], joint_rotation(rest.rotation(rest.names[1]), 40.0, 0.0, 70.0))
    pose = skeleton.forward_kinematics()
    rotations, positions = shader._pack_bone_uniforms_reference(pose, 8)
    expected_rotations, expected_positions = pack_lbs(pose, 8)
    np.testing.assert_array_equal(rotations, expected_rotations)
    np.testing.assert_array_equal(positions, expected_positions)
    assert rotations.dtype == np.float32 and rotations.shape == (8, 4)
    np.testing.assert_allclose(rotations[:3], quat.normalize(pose.orientations), atol=1e-7)
    np.testing.assert_allclose(positions[:3], pose.heads, atol=1e-6)
    np.testing.assert_array_equal(rotations[3:], np.tile([1.0, 0.0, 0.0, 0.0], (5, 1)))
    np.testing.assert_array_equal(positions[3:], 0.0)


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


def test_pack_bone_uniforms_accepts_negated_orientations(capsys):
    pack = twin(shader._pack_bone_uniforms_reference)

    def negated(pose, max_bones):
        rotations, positions = pack(pose, max_bones)
        return -rotations, positions

    assert shader.check_pack_bone_uniforms(negated) is True
    assert capsys.readouterr().out.startswith("✓ pack_bone_uniforms")
