"""skinlab.course._style, the figure framework, on the figures of notebooks 01-03: registry, style, labels, export."""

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
