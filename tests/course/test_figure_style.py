"""Figures of notebooks 01-03 and the figure framework (_style, the registry): style, labels, export, drift."""

from __future__ import annotations

import importlib
import io
import math
import os

os.environ.setdefault("MPLBACKEND", "Agg")

import numpy as np
import pytest
from matplotlib.figure import Figure
from PIL import Image

from skinlab import quaternion as quat
from skinlab.core.posing import planar_chain
from skinlab.course import bone_chains, complex_numbers, quaternions, registry
from skinlab.course._style import FigureSpec, export, export_many, figure, new_figure

OWN_FIGURES = {
    "complex_plane": 1,
    "rotation_2d": None,
    "composition_2d": None,
    "quaternion_rotation_3d": None,
    "quaternion_drift": None,
    "chain_2d": None,
    "relative_angles_2d": 5,
    "skeleton_3d": None,
    "relative_angles_3d": 6,
}

FAST_ARGUMENTS = {"quaternion_drift": {"n_steps": 300, "n_trials": 4}}


def _draw(name: str) -> Figure:
    return registry.FIGURES[name].function(**FAST_ARGUMENTS.get(name, {}))


def _labels(ax) -> list[str]:
    labels = [ax.get_xlabel(), ax.get_ylabel()]
    if hasattr(ax, "get_zlabel"):
        labels.append(ax.get_zlabel())
    return labels


@pytest.mark.parametrize("name", sorted(OWN_FIGURES))
def test_registered_with_thesis_number(name):
    spec = registry.FIGURES[name]
    assert spec.thesis_figure == OWN_FIGURES[name]
    assert spec.caption.strip()
    spec_name, function, caption, number = spec
    assert spec_name == name and callable(function) and caption == spec.caption and number == spec.thesis_figure


@pytest.mark.parametrize("name", sorted(OWN_FIGURES))
def test_figure_is_labelled_and_captioned(name):
    fig = _draw(name)
    assert isinstance(fig, Figure)
    assert fig.axes
    for ax in fig.axes:
        if not (all(label.strip() for label in _labels(ax))):
            pytest.fail(f"{name}: unlabelled axis in {ax}")
        assert ax.get_title().strip() or len(fig.axes) == 1
    assert " ".join(fig.get_suptitle().split()) == " ".join(registry.FIGURES[name].caption.split())


@pytest.mark.parametrize("name", sorted(OWN_FIGURES))
def test_figure_png_is_not_blank(name, tmp_path):
    (png,) = export(_draw(name), tmp_path / name, formats=("png",), dpi=60)
    pixels = np.asarray(Image.open(png).convert("RGB"), dtype=np.float64)
    non_white = np.mean(np.any(pixels < 240, axis=-1))
    if not (0.01 < non_white < 0.9):
        pytest.fail(f"{name}: {non_white:.1%} of pixels are not white")
    assert len(np.unique(pixels.reshape(-1, 3), axis=0)) > 20
    assert pixels[..., 2].std() > 10


def test_registered_figures_use_the_house_style():
    fig = complex_numbers.complex_plane()
    texts = [t for ax in fig.axes for t in ax.texts]
    assert texts and all(t.get_fontfamily() == ["DejaVu Sans"] for t in texts)
    assert all(not ax.spines["top"].get_visible() for ax in fig.axes)


def test_export_writes_every_format(tmp_path):
    fig = complex_numbers.rotation_2d(0.5)
    paths = export(fig, tmp_path / "new" / "folder" / "rotation", dpi=80)
    assert [p.name for p in paths] == ["rotation.png", "rotation.svg", "rotation.pdf"]
    png, svg, pdf = (p.read_bytes() for p in paths)
    assert png.startswith(b"\x89PNG\r\n\x1a\n") and len(png) > 1000
    assert svg.lstrip().startswith(b"<?xml") and b"<svg" in svg[:2000] and svg.rstrip().endswith(b"</svg>")
    assert pdf.startswith(b"%PDF-") and b"%%EOF" in pdf[-64:]
    assert sorted(p.name for p in paths[0].parent.iterdir()) == sorted(p.name for p in paths)
    assert Image.open(io.BytesIO(png)).size == (int(5.2 * 80), int(5.0 * 80))


def test_export_is_reproducible(tmp_path):
    first = [p.read_bytes() for p in export(complex_numbers.composition_2d(), tmp_path / "a")]
    second = [p.read_bytes() for p in export(complex_numbers.composition_2d(), tmp_path / "b")]
    assert first == second


def test_export_overwrites_atomically(tmp_path):
    stem = tmp_path / "fig"
    export(complex_numbers.rotation_2d(0.1), stem, formats=("svg",))
    export(complex_numbers.rotation_2d(1.0), stem, formats=("svg",))
    assert [p.name for p in tmp_path.iterdir()] == ["fig.svg"]


@pytest.mark.parametrize(
    ("arguments", "error"),
    [
        ({"formats": ("jpg",)}, ValueError),
        ({"formats": ()}, ValueError),
        ({"dpi": 0}, ValueError),
        ({"dpi": 72.5}, TypeError),
    ],
)
def test_export_rejects_bad_options(tmp_path, arguments, error):
    with pytest.raises(error):
        export(complex_numbers.rotation_2d(), tmp_path / "x", **arguments)


def test_export_rejects_non_figures(tmp_path):
    with pytest.raises(TypeError, match="fig: expected Figure"):
        export("not a figure", tmp_path / "x")


def test_the_course_exports_with_the_renderers_exporter():
    assert export is importlib.import_module("skinlab.render.images").export_figure


def test_export_all_uses_registry_names(tmp_path):
    written = registry.export_all(tmp_path, names=["complex_plane", "relative_angles_2d"], formats=("png",), dpi=50)
    assert sorted(written) == ["complex_plane", "relative_angles_2d"]
    assert (tmp_path / "complex_plane.png").stat().st_size > 0
    with pytest.raises(KeyError, match="no figures called"):
        registry.export_all(tmp_path, names=["nonexistent"])


def test_the_figure_decorator_attaches_a_spec_and_registers_nothing():
    before = dict(registry.FIGURES)

    @figure("test_only_figure", "A figure declared by another module", thesis_figure=13)
    def test_only_figure(height=1.0):
        fig, ax = new_figure()
        ax.plot([0, 1], [0, height])
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        return fig

    spec = test_only_figure.figure_spec
    assert spec == FigureSpec("test_only_figure", test_only_figure, "A figure declared by another module", 13)
    fig = test_only_figure(2.0)
    assert fig.get_suptitle() == "A figure declared by another module"
    assert test_only_figure.__name__ == "test_only_figure"
    assert registry.FIGURES == before


@pytest.mark.parametrize(
    ("arguments", "error"),
    [
        (("bad name", "caption"), ValueError),
        (("name", ""), ValueError),
        (("name", "caption", 0), ValueError),
        (("name", "caption", "7"), TypeError),
        ((7, "caption"), TypeError),
    ],
)
def test_figure_decorator_rejects_bad_entries(arguments, error):
    with pytest.raises(error):
        figure(*arguments)


def test_a_figure_function_must_return_a_figure():
    broken = figure("test_broken", "returns nothing")(lambda: None)
    with pytest.raises(TypeError, match="must return a matplotlib Figure"):
        broken()


def test_export_many_writes_each_figure_and_prints_the_paths(tmp_path, capsys):
    figures = {"01_a": complex_numbers.rotation_2d(0.2), "01_b": complex_numbers.composition_2d()}
    written = export_many(figures, tmp_path / "out", formats=("png", "svg"), dpi=40)
    assert list(written) == ["01_a", "01_b"]
    expected = [tmp_path / "out" / f"{stem}.{fmt}" for stem in figures for fmt in ("png", "svg")]
    assert [path for paths in written.values() for path in paths] == expected
    assert capsys.readouterr().out.split() == [str(path) for path in expected]
    assert export_many([("01_c", complex_numbers.rotation_2d())], tmp_path, formats="pdf", verbose=False)
    assert capsys.readouterr().out == ""
    with pytest.raises(ValueError, match="without folders"):
        export_many({"sub/name": complex_numbers.rotation_2d()}, tmp_path)
    with pytest.raises(TypeError):
        export_many({"name": "not a figure"}, tmp_path)


def test_every_registry_entry_is_well_formed():
    for name, spec in registry.FIGURES.items():
        assert isinstance(spec, FigureSpec)
        assert name.isidentifier() and callable(spec.function) and spec.caption.strip()
        assert spec.thesis_figure is None or (isinstance(spec.thesis_figure, int) and spec.thesis_figure >= 1)


# ---------------------------------------------------------------------------- drift
@pytest.fixture(scope="module")
def drift():
    return quaternions.rotation_drift(n_steps=2000, n_trials=8, seed=0)


def test_renormalised_quaternion_stays_at_float32_precision(drift):
    assert np.max(drift.norm_error["quaternion + normalise"]) < 2e-7
    assert np.max(drift.length_error["quaternion + normalise"]) < 3e-7


def test_unnormalised_representations_drift(drift):
    matrix = drift.orthogonality_error["matrix"]
    assert matrix[-1] > 1e-6 and matrix[-1] > 20 * matrix[0]
    raw = drift.norm_error["quaternion"]
    assert raw[-1] > 2e-7 and raw[-1] > 5 * drift.norm_error["quaternion + normalise"][-1]
    assert drift.length_error["matrix"][-1] > 5e-7


def test_gram_schmidt_also_fixes_the_matrix(drift):
    assert np.max(drift.orthogonality_error["matrix + Gram-Schmidt"]) < 5e-7
    assert np.max(drift.length_error["matrix + Gram-Schmidt"]) < 2e-7


def test_renormalising_does_not_fix_the_direction_error(drift):
    for method in quaternions.DRIFT_METHODS:
        error = drift.direction_error[method]
        assert error[-1] > 10 * error[0]


def test_drift_result_shapes_and_final(drift):
    n = drift.steps.shape
    assert drift.steps[0] == 1 and drift.steps[-1] == 2000 and np.all(np.diff(drift.steps) > 0)
    for table in (drift.length_error, drift.direction_error):
        assert set(table) == set(quaternions.DRIFT_METHODS)
        assert all(v.shape == n for v in table.values())
    final = drift.final()
    assert final["quaternion"]["norm_error"] == drift.norm_error["quaternion"][-1]
    assert "orthogonality_error" in final["matrix"]


def test_float64_drift_is_negligible():
    result = quaternions.rotation_drift(n_steps=200, n_trials=4, dtype=np.float64)
    assert max(v["length_error"] for v in result.final().values()) < 1e-13


def test_drift_is_deterministic():
    a = quaternions.rotation_drift(n_steps=50, n_trials=2, seed=3)
    b = quaternions.rotation_drift(n_steps=50, n_trials=2, seed=3)
    assert np.array_equal(a.norm_error["quaternion"], b.norm_error["quaternion"])


@pytest.mark.parametrize(
    ("arguments", "error"),
    [
        ({"n_steps": 0}, ValueError),
        ({"n_steps": 1.5}, TypeError),
        ({"dtype": np.int32}, ValueError),
        ({"step_angle": math.nan}, ValueError),
    ],
)
def test_drift_rejects_bad_arguments(arguments, error):
    with pytest.raises(error):
        quaternions.rotation_drift(**arguments)


def test_drift_figure_takes_a_result_or_arguments(drift):
    assert len(quaternions.quaternion_drift(drift).axes) == 4
    with pytest.raises(TypeError, match="either a result"):
        quaternions.quaternion_drift(drift, n_steps=10)
    with pytest.raises(TypeError, match="DriftResult"):
        quaternions.quaternion_drift({"steps": []})


def test_renormalisation_cost_report():
    report = quaternions.renormalisation_cost(n_rotations=2000, repeats=2)
    assert report.floats == {"quaternion": 4, "matrix": 9}
    assert report.flops["quaternion"] < report.flops["matrix"]
    assert all(s > 0 for s in report.seconds.values())
    text = str(report)
    assert "floats/bone" in text and "quaternion" in text and "Gram-Schmidt" in text


def test_gram_schmidt_returns_a_rotation():
    rng = np.random.default_rng(0)
    noisy = quat.to_matrix(quat.normalize(rng.normal(size=(50, 4)))) + 1e-3 * rng.normal(size=(50, 3, 3))
    fixed = quaternions._gram_schmidt(noisy)
    assert np.allclose(np.swapaxes(fixed, -1, -2) @ fixed, np.eye(3), atol=1e-12)
    assert np.allclose(np.linalg.det(fixed), 1.0)


# --------------------------------------------------------------------------- chains
def test_planar_chain_matches_the_complex_number_formula():
    angles = np.array([0.3, -0.5, 1.1, 0.2])
    lengths = np.array([1.0, 0.5, 2.0, 0.7])
    pose = planar_chain(angles, lengths).forward_kinematics()
    expected = registry._reference("chain_points_2d")(angles, lengths)
    assert np.allclose(pose.tails[:, :2], expected[1:])
    assert np.allclose(pose.heads[0], 0.0) and np.allclose(pose.tails[:, 2], 0.0)
    assert pose.names == ("root", "k0", "k1", "k2")


def test_changing_alpha_keeps_the_other_relative_angles():
    before = planar_chain([0.2, 0.3, -0.4, 0.5])
    after = planar_chain([0.2, 1.0, -0.4, 0.5])
    for name in ("root", "k1", "k2"):
        assert np.allclose(before.rotation(name), after.rotation(name))
    moved = after.forward_kinematics()
    assert np.allclose(moved.tails[0], before.forward_kinematics().tails[0])
    segment_angles = np.diff(np.unwrap(np.arctan2(*(moved.tails - moved.heads)[:, 1::-1].T)))
    assert np.allclose(segment_angles[1:], [-0.4, 0.5])


@pytest.mark.parametrize(
    ("arguments", "error"),
    [
        (([],), ValueError),
        (([0.1, 0.2], [1.0]), ValueError),
        (([0.1], None, ["a", "b"]), ValueError),
        (([math.inf],), ValueError),
    ],
)
def test_planar_chain_rejects_bad_input(arguments, error):
    with pytest.raises(error):
        planar_chain(*arguments)


def test_figure_functions_check_their_arguments():
    with pytest.raises(TypeError):
        complex_numbers.complex_plane("one", 1j)
    with pytest.raises(ValueError):
        complex_numbers.rotation_2d(math.nan)
    with pytest.raises(ValueError):
        complex_numbers.rotation_2d(0.3, shape=[[0, 0], [1, 1]])
    with pytest.raises(TypeError):
        bone_chains.skeleton_3d("not a skeleton")
    with pytest.raises(ValueError):
        quaternions.quaternion_rotation_3d((0, 0, 0), 1.0)


def test_complex_plane_shows_the_product_angle():
    fig = complex_numbers.complex_plane(1.0 + 0j, 1j)
    assert "α + β = 90°" in fig.axes[2].get_title()
