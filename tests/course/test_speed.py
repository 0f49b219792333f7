"""skinlab.course.speed: the thesis's table, timing helpers and the measurement (no timing assertions)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from skinlab.course import speed


def test_the_thesis_table_is_consistent():
    assert speed.THESIS_VERTEX_COUNTS == (547, 2501, 11735, 23470, 46940, 70410)
    for row in speed.THESIS_TABLE:
        assert abs(row.fps - 1000.0 / row.ms) < 1.0
    original = speed.THESIS_TABLE[2]
    for copies, row in zip((2, 4, 6), speed.THESIS_TABLE[3:]):
        assert row.vertices == copies * original.vertices
        assert row.triangles == copies * original.triangles


def test_time_call_repeats_after_a_warm_up_and_cycles_arguments():
    seen = []
    timing = speed.time_call(seen.append, repeats=4, warmup=2, arguments=["a", "b", "c"])
    assert seen == ["a", "b", "c", "a", "b", "c"]
    assert timing.seconds.shape == (4,)
    assert np.all(timing.seconds >= 0)
    assert timing.min_ms <= timing.median_ms
    assert timing.fps > 0
    assert "median" in repr(timing)


def test_time_call_without_arguments():
    calls = []
    timing = speed.time_call(lambda: calls.append(1), repeats=3, warmup=0)
    assert len(calls) == 3 and len(timing.seconds) == 3


@pytest.mark.parametrize(
    "kwargs, error",
    [
        ({"function": 3}, TypeError),
        ({"function": print, "repeats": 0}, ValueError),
        ({"function": print, "warmup": -1}, ValueError),
        ({"function": print, "repeats": 2.5}, TypeError),
        ({"function": print, "arguments": []}, ValueError),
    ],
)
def test_time_call_rejects_bad_arguments(kwargs, error):
    with pytest.raises(error):
        speed.time_call(**kwargs)


def test_speed_binding_is_the_humanoid_with_walk_poses():
    binding, poses = speed.speed_binding(600)
    assert binding.n_vertices == 600
    assert len(poses) == 8
    assert not np.allclose(poses[0].tails, poses[4].tails)


def test_measure_speed_returns_sane_rows():
    progress = []
    rows = speed.measure_speed((547, 600), repeats=2, size=(64, 48), progress=progress.append)
    assert progress == [547, 600]
    first, second = rows
    assert (first.vertices, second.vertices) == (547, 600)
    assert first.thesis is speed.THESIS_TABLE[0] and second.thesis is None
    assert first.size == (64, 48)
    for row in rows:
        assert tuple(row.timings) == speed.SPEED_METHODS
        for method in speed.SPEED_METHODS:
            assert math.isfinite(row.ms(method)) and 0 < row.ms(method) < 10_000
            assert len(row.timings[method].seconds) == 2


class _RecordingRenderer:
    """Stands in for a Renderer: records how each GPU method is asked to skin or draw."""

    width, height = 64, 48

    def __init__(self):
        self.calls = []

    def skin_on_gpu(self, binding, pose, method="lbs"):
        self.calls.append(("skin", method))

    def render(self, binding, pose, color="plain", method="lbs"):
        self.calls.append(("frame", method))


def test_each_gpu_method_runs_its_own_shader():
    gpu_methods = [m for m in speed.SPEED_METHODS if m.startswith("gpu")]
    expected = {"gpu_skin": ("skin", "lbs"), "gpu_frame": ("frame", "lbs")}
    expected |= {"gpu_skin_dqs": ("skin", "dqs"), "gpu_frame_dqs": ("frame", "dqs")}
    assert sorted(gpu_methods) == sorted(expected)
    for method in gpu_methods:
        renderer = _RecordingRenderer()
        speed.measure_speed((547,), repeats=2, methods=method, renderer=renderer)
        assert renderer.calls == [expected[method]] * 3
    assert set(speed.METHOD_LABELS) == set(speed.SPEED_METHODS)


def test_measure_speed_of_chosen_methods():
    (row,) = speed.measure_speed((547,), repeats=1, methods="numpy_lbs")
    assert list(row.timings) == ["numpy_lbs"]
    assert math.isnan(row.ms("gpu_frame"))


@pytest.mark.parametrize(
    "kwargs",
    [
        {"vertex_counts": ()},
        {"vertex_counts": (100,)},
        {"repeats": 0},
        {"methods": ("numpy_lbs", "abacus")},
        {"methods": ()},
    ],
)
def test_measure_speed_rejects_bad_arguments(kwargs):
    with pytest.raises(ValueError):
        speed.measure_speed(**{"vertex_counts": (547,), **kwargs})


def test_measure_speed_rejects_a_bad_progress_callback():
    with pytest.raises(TypeError):
        speed.measure_speed((547,), methods="numpy_lbs", progress="yes")


def test_fit_line_recovers_a_line():
    x = np.array([500.0, 5000.0, 50000.0])
    fixed, per_vertex = speed.fit_line(x, 8.0 + 0.0007 * x)
    assert fixed == pytest.approx(8.0)
    assert per_vertex == pytest.approx(0.0007)
    with pytest.raises(ValueError):
        speed.fit_line([1.0, 1.0], [2.0, 3.0])
    with pytest.raises(ValueError):
        speed.fit_line([1.0, 2.0, 3.0], [2.0, 3.0])


def _fake_rows():
    rows = []
    for n, ms in ((547, 1.0), (11735, 4.0)):
        timings = {m: speed.Timing(np.full(3, ms / 1e3)) for m in ("numpy_lbs", "gpu_frame")}
        thesis = next((r for r in speed.THESIS_TABLE if r.vertices == n), None)
        rows.append(speed.SpeedRow(n, 2 * n - 4, timings, (320, 200), thesis))
    return rows


def test_comparison_tables_put_the_thesis_next_to_this_machine():
    rows = _fake_rows()
    text = speed.comparison_table(rows)
    assert "numpy LBS ms" in text and "GPU frame ms" in text and "numpy DQS" not in text
    assert "11735" in text and "  18  " in text and "4.00" in text and "frames here 320 x 200" in text
    markdown = speed.comparison_markdown(rows)
    lines = markdown.splitlines()
    assert lines[0].startswith("| model (thesis) | vertices | thesis ms")
    assert lines[3] == "| original | 11,735 | 18 | 56 | 4.00 | 4.00 |"


def test_speed_plot_of_given_rows_does_not_measure():
    timings = {m: speed.Timing(np.array([0.002, 0.003])) for m in speed.SPEED_METHODS}
    rows = [speed.SpeedRow(n, 2 * n, timings, (64, 48), None) for n in (600, 1200)]
    fig = speed.speed_plot(rows)
    lines = fig.axes[0].get_lines()
    labels = [line.get_label() for line in lines]
    assert any("thesis: frame" in label for label in labels)
    assert any("(64 x 48)" in label for label in labels)
    assert len([label for label in labels if label.startswith("here:")]) == len(speed.SPEED_METHODS)


def test_max_vertices_reference():
    assert speed._max_vertices_reference(20.0, 0.001, 60.0) == 0
    assert speed._max_vertices_reference(8.0, 0.0008, 60.0) == 10833
