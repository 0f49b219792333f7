"""skinlab.course.figures: every figure is styled and labelled, export writes real files, the drift numbers."""

from __future__ import annotations

import io
import math
import os

os.environ.setdefault("MPLBACKEND", "Agg")

import numpy as np
import pytest
from matplotlib.figure import Figure
from PIL import Image

from skinlab import quaternion as quat
from skinlab.course import exercises, figures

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
    return figures.FIGURES[name].function(**FAST_ARGUMENTS.get(name, {}))


def _labels(ax) -> list[str]:
    labels = [ax.get_xlabel(), ax.get_ylabel()]
    if hasattr(ax, "get_zlabel"):
        labels.append(ax.get_zlabel())
    return labels


@pytest.mark.parametrize("name", sorted(OWN_FIGURES))
def test_registered_with_thesis_number(name):
    spec = figures.FIGURES[name]
    assert spec.thesis_figure == OWN_FIGURES[name]
    assert spec.caption.strip()
    function, caption, number = spec
    assert callable(function) and caption == spec.caption and number == spec.thesis_figure


@pytest.mark.parametrize("name", sorted(OWN_FIGURES))
def test_figure_is_labelled_and_captioned(name):
    fig = _draw(name)
    assert isinstance(fig, Figure)
    assert fig.axes
    for ax in fig.axes:
        if not (all(label.strip() for label in _labels(ax))):
            pytest.fail(f"{name}: unlabelled axis in {ax}")
        assert ax.get_title().strip() or len(fig.axes) == 1
    assert " ".join(fig.get_suptitle().split()) == " ".join(figures.FIGURES[name].caption.split())


@pytest.mark.parametrize("name", sorted(OWN_FIGURES))
def test_figure_png_is_not_blank(name, tmp_path):
    (png,) = figures.export(_draw(name), tmp_path / name, formats=("png",), dpi=60)
    pixels = np.asarray(Image.open(png).convert("RGB"), dtype=np.float64)
    non_white = np.mean(np.any(pixels < 240, axis=-1))
    if not (0.01 < non_white < 0.9):
        pytest.fail(f"{name}: {non_white:.1%} of pixels are not white")
    assert len(np.unique(pixels.reshape(-1, 3), axis=0)) > 20
    assert pixels[..., 2].std() > 10


def test_registered_figures_use_the_house_style():
    fig = figures.complex_plane()
    texts = [t for ax in fig.axes for t in ax.texts]
    assert texts and all(t.get_fontfamily() == ["DejaVu Sans"] for t in texts)
    assert all(not ax.spines["top"].get_visible() for ax in fig.axes)


def test_export_writes_every_format(tmp_path):
    fig = figures.rotation_2d(0.5)
    paths = figures.export(fig, tmp_path / "new" / "folder" / "rotation", dpi=80)
    assert [p.name for p in paths] == ["rotation.png", "rotation.svg", "rotation.pdf"]
    png, svg, pdf = (p.read_bytes() for p in paths)
    assert png.startswith(b"\x89PNG\r\n\x1a\n") and len(png) > 1000
    assert svg.lstrip().startswith(b"<?xml") and b"<svg" in svg[:2000] and svg.rstrip().endswith(b"</svg>")
    assert pdf.startswith(b"%PDF-") and b"%%EOF" in pdf[-64:]
    assert sorted(p.name for p in paths[0].parent.iterdir()) == sorted(p.name for p in paths)
    assert Image.open(io.BytesIO(png)).size == (int(5.2 * 80), int(5.0 * 80))


def test_export_is_reproducible(tmp_path):
    first = [p.read_bytes() for p in figures.export(figures.composition_2d(), tmp_path / "a")]
    second = [p.read_bytes() for p in figures.export(figures.composition_2d(), tmp_path / "b")]
    assert first == second


def test_export_overwrites_atomically(tmp_path):
    stem = tmp_path / "fig"
    figures.export(figures.rotation_2d(0.1), stem, formats=("svg",))
    figures.export(figures.rotation_2d(1.0), stem, formats=("svg",))
    assert [p.name for p in tmp_path.iterdir()] == ["fig.svg"]


@pytest.mark.parametrize(
    ("arguments", "error"),
    [
        ({"formats": ("jpg",)}, ValueError),
        ({"formats": ()}, ValueError),
        ({"dpi": 0}, ValueError),
        ({"dpi": 72.5}, ValueError),
    ],
)
def test_export_rejects_bad_options(tmp_path, arguments, error):
    with pytest.raises(error):
        figures.export(figures.rotation_2d(), tmp_path / "x", **arguments)


def test_export_rejects_non_figures(tmp_path):
    with pytest.raises(TypeError, match="matplotlib Figure"):
        figures.export("not a figure", tmp_path / "x")


def test_export_all_uses_registry_names(tmp_path):
    written = figures.export_all(tmp_path, names=["complex_plane", "relative_angles_2d"], formats=("png",), dpi=50)
    assert sorted(written) == ["complex_plane", "relative_angles_2d"]
    assert (tmp_path / "complex_plane.png").stat().st_size > 0
    with pytest.raises(KeyError, match="no figures called"):
        figures.export_all(tmp_path, names=["nonexistent"])


def test_register_extends_the_registry(monkeypatch):
    monkeypatch.setattr(figures, "FIGURES", dict(figures.FIGURES))

    @figures.register("test_only_figure", "A figure added by another module", thesis_figure=13)
    def test_only_figure(height=1.0):
        fig, ax = figures.new_figure()
        ax.plot([0, 1], [0, height])
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        return fig

    spec = figures.FIGURES["test_only_figure"]
    assert spec.thesis_figure == 13 and spec.function is test_only_figure
    fig = test_only_figure(2.0)
    assert fig.get_suptitle() == "A figure added by another module"
    assert test_only_figure.__name__ == "test_only_figure"

    @figures.register("test_only_figure", "re-registering the same function (a module reload)")
    def test_only_figure(height=1.0):  # noqa: F811
        return figures.new_figure()[0]

    with pytest.raises(ValueError, match="already registered"):
        figures.register("complex_plane", "a different function")(lambda: figures.new_figure()[0])


@pytest.mark.parametrize(
    ("arguments", "error"),
    [
        (("bad name", "caption"), ValueError),
        (("name", ""), ValueError),
        (("name", "caption", 0), ValueError),
        (("name", "caption", "7"), ValueError),
    ],
)
def test_register_rejects_bad_entries(arguments, error):
    with pytest.raises(error):
        figures.register(*arguments)


def test_registered_function_must_return_a_figure(monkeypatch):
    monkeypatch.setattr(figures, "FIGURES", dict(figures.FIGURES))
    broken = figures.register("test_broken", "returns nothing")(lambda: None)
    with pytest.raises(TypeError, match="must return a matplotlib Figure"):
        broken()


def test_every_registry_entry_is_well_formed():
    for name, spec in figures.FIGURES.items():
        assert isinstance(spec, figures.FigureSpec)
        assert name.isidentifier() and callable(spec.function) and spec.caption.strip()
        assert spec.thesis_figure is None or (isinstance(spec.thesis_figure, int) and spec.thesis_figure >= 1)


# ---------------------------------------------------------------------------- drift
@pytest.fixture(scope="module")
def drift():
    return figures.rotation_drift(n_steps=2000, n_trials=8, seed=0)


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
    for method in figures.DRIFT_METHODS:
        error = drift.direction_error[method]
        assert error[-1] > 10 * error[0]


def test_drift_result_shapes_and_final(drift):
    n = drift.steps.shape
    assert drift.steps[0] == 1 and drift.steps[-1] == 2000 and np.all(np.diff(drift.steps) > 0)
    for table in (drift.length_error, drift.direction_error):
        assert set(table) == set(figures.DRIFT_METHODS)
        assert all(v.shape == n for v in table.values())
    final = drift.final()
    assert final["quaternion"]["norm_error"] == drift.norm_error["quaternion"][-1]
    assert "orthogonality_error" in final["matrix"]


def test_float64_drift_is_negligible():
    result = figures.rotation_drift(n_steps=200, n_trials=4, dtype=np.float64)
    assert max(v["length_error"] for v in result.final().values()) < 1e-13


def test_drift_is_deterministic():
    a = figures.rotation_drift(n_steps=50, n_trials=2, seed=3)
    b = figures.rotation_drift(n_steps=50, n_trials=2, seed=3)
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
        figures.rotation_drift(**arguments)


def test_drift_figure_takes_a_result_or_arguments(drift):
    assert len(figures.quaternion_drift(drift).axes) == 4
    with pytest.raises(TypeError, match="either a result"):
        figures.quaternion_drift(drift, n_steps=10)
    with pytest.raises(TypeError, match="DriftResult"):
        figures.quaternion_drift({"steps": []})


def test_renormalisation_cost_report():
    report = figures.renormalisation_cost(n_rotations=2000, repeats=2)
    assert report.floats == {"quaternion": 4, "matrix": 9}
    assert report.flops["quaternion"] < report.flops["matrix"]
    assert all(s > 0 for s in report.seconds.values())
    text = str(report)
    assert "floats/bone" in text and "quaternion" in text and "Gram-Schmidt" in text


def test_gram_schmidt_returns_a_rotation():
    rng = np.random.default_rng(0)
    noisy = quat.to_matrix(quat.normalize(rng.normal(size=(50, 4)))) + 1e-3 * rng.normal(size=(50, 3, 3))
    fixed = figures._gram_schmidt(noisy)
    assert np.allclose(np.swapaxes(fixed, -1, -2) @ fixed, np.eye(3), atol=1e-12)
    assert np.allclose(np.linalg.det(fixed), 1.0)


# --------------------------------------------------------------------------- chains
def test_planar_chain_matches_the_complex_number_formula():
    angles = np.array([0.3, -0.5, 1.1, 0.2])
    lengths = np.array([1.0, 0.5, 2.0, 0.7])
    pose = figures.planar_chain(angles, lengths).forward_kinematics()
    expected = exercises.reference("chain_points_2d")(angles, lengths)
    assert np.allclose(pose.tails[:, :2], expected[1:])
    assert np.allclose(pose.heads[0], 0.0) and np.allclose(pose.tails[:, 2], 0.0)
    assert pose.names == ("root", "k0", "k1", "k2")


def test_changing_alpha_keeps_the_other_relative_angles():
    before = figures.planar_chain([0.2, 0.3, -0.4, 0.5])
    after = figures.planar_chain([0.2, 1.0, -0.4, 0.5])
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
        figures.planar_chain(*arguments)


def test_figure_functions_check_their_arguments():
    with pytest.raises(TypeError):
        figures.complex_plane("one", 1j)
    with pytest.raises(ValueError):
        figures.rotation_2d(math.nan)
    with pytest.raises(ValueError):
        figures.rotation_2d(0.3, shape=[[0, 0], [1, 1]])
    with pytest.raises(TypeError):
        figures.skeleton_3d("not a skeleton")
    with pytest.raises(ValueError):
        figures.quaternion_rotation_3d((0, 0, 0), 1.0)


def test_complex_plane_shows_the_product_angle():
    fig = figures.complex_plane(1.0 + 0j, 1j)
    assert "α + β = 90°" in fig.axes[2].get_title()
