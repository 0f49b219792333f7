"""The benchmarks' own reference measurement draws and captures what it claims to.

The benchmarks are run by hand (``make bench``), not timed here; these tests only check that
the simple-shader reference in ``benchmarks/bench_render.py`` is a real frame and a real
transform feedback, so its ratios compare like with like.
"""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import skinlab
from skinlab import models

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


@pytest.fixture(scope="module")
def bench_render():
    sys.path.insert(0, str(BENCHMARKS))
    try:
        import bench_render

        yield bench_render
    finally:
        sys.path.remove(str(BENCHMARKS))


@pytest.fixture(scope="module")
def reference(bench_render, gl_renderer):
    mesh, skeleton = models.humanoid(2_000)
    binding = skinlab.bind(mesh, skeleton)
    measured = bench_render.SimpleShaderReference(mesh, gl_renderer.camera_for(binding), size=(128, 128))
    yield mesh, measured
    measured.release()


def test_reference_frame_draws_the_mesh_in_the_middle(reference):
    _, measured = reference
    image = measured.frame()
    assert image.shape == (128, 128, 4) and image.dtype == np.uint8
    drawn = np.any(image[..., :3] != 255, axis=-1)
    assert 0.05 < drawn.mean() < 0.6
    rows, columns = np.nonzero(drawn)
    assert abs(rows.mean() - 64) < 16 and abs(columns.mean() - 64) < 16
    assert measured.ctx.error == "GL_NO_ERROR"


def test_reference_feedback_passes_the_positions_through(reference):
    mesh, measured = reference
    captured = measured.feedback()
    np.testing.assert_array_equal(captured, mesh.positions.astype(np.float32))
    assert measured.ctx.error == "GL_NO_ERROR"


def test_msaa_floor_frame_is_a_resolved_empty_multisampled_frame(reference):
    _, measured = reference
    with measured.empty_frame((64, 48), samples=4) as (draw, image):
        draw()
        assert image.shape == (48, 64, 4)
        np.testing.assert_array_equal(image, 255)
    assert measured.ctx.error == "GL_NO_ERROR"


def test_rounds_take_each_tasks_ratio_within_its_round():
    # a machine twice as slow in some rounds: the per-round ratios stay 3 and 0.5
    sys.path.insert(0, str(BENCHMARKS))
    try:
        import _timing
    finally:
        sys.path.remove(str(BENCHMARKS))
    fast, slow = [2.0, 6.0, 1.0], [4.0, 12.0, 2.0]
    durations = iter(fast + slow + fast + slow + slow)
    now = [0.0]

    def clock():
        return now[0]

    def task():
        now[0] += next(durations) / 1e3

    medians, ratios = _timing.rounds_ms([task, task, task], clock, repeats=5, warmup=0)
    np.testing.assert_allclose(ratios, [1.0, 3.0, 0.5])
    np.testing.assert_allclose(medians, [4.0, 12.0, 2.0])


@pytest.fixture(scope="module")
def bench_blender():
    sys.path.insert(0, str(BENCHMARKS))
    try:
        import bench_blender

        yield bench_blender
    finally:
        sys.path.remove(str(BENCHMARKS))


def test_blender_bench_without_bpy_says_why_it_skips(bench_blender, monkeypatch, capsys):
    if importlib.util.find_spec("bpy") is not None:
        pytest.skip("bpy is installed here: the benchmark runs instead of skipping")
    monkeypatch.delenv(bench_blender.BPY_PYTHON, raising=False)
    bench_blender.main()
    assert "skipped, no bpy" in capsys.readouterr().out


def test_blender_deforms_as_skinlab_and_the_check_catches_another_pose(bench_blender):
    pytest.importorskip("bpy")
    mesh, skeleton = models.humanoid(2_000)
    binding = skinlab.bind(mesh, skeleton, bones_per_vertex=4)
    rig = bench_blender.BlenderRig(binding)
    poses = bench_blender.seeded_rotations(skeleton, 2)
    checked = bench_blender.check_same_pose(rig, binding, skeleton, poses)
    assert checked["error"] <= bench_blender.TOLERANCE
    median, _ = checked["normal degrees"]
    assert 0.0 < median < 10.0  # computed otherwise, yet mostly normals of the same surface
    # pose bones given skinlab's relative rotations as they are, not relative to the rest: another pose
    forgets_the_rest = skeleton.copy()
    forgets_the_rest.set_rotations(np.tile([1.0, 0.0, 0.0, 0.0], (skeleton.n_bones, 1)))
    with pytest.raises(RuntimeError, match="does not deform as skinlab does"):
        bench_blender.check_same_pose(rig, binding, forgets_the_rest, poses)


def test_blender_bench_rows_compare_like_with_like(bench_blender):
    pytest.importorskip("bpy")
    row = bench_blender.compare(2_000, rounds=3)
    for clock in ("wall", "CPU"):
        assert len(row[clock]["ms"]) == len(bench_blender.TASKS) and np.all(row[clock]["ms"] > 0)
        for outputs in ("positions", "+normals"):
            low, median, high = row[clock]["speed-up"][outputs]
            assert 0 < low <= median <= high
    lines = bench_blender.table_rows(row)
    assert len(lines) == 2 and "positions" in lines[0] and "+normals" in lines[1]


def test_fk_benchmark_times_what_it_names():
    sys.path.insert(0, str(BENCHMARKS))
    try:
        import bench_fk
    finally:
        sys.path.remove(str(BENCHMARKS))
    measured = bench_fk.measure(repeats=2, n_vertices=2_000)
    assert measured["n_bones"] == 43 and measured["fox_bones"] == 24
    times = ("skin_ms", "fk_ms", "after_skin_ms", "sheared_fk_ms", "set_rotation_us")
    assert all(measured[key] > 0 for key in times)
    assert all(measured[key] > 0 for key in ("fk_share", "after_skin_share", "sheared_share"))


def test_import_bench_takes_ratios_within_rounds_and_gives_a_verdict(monkeypatch, capsys):
    sys.path.insert(0, str(BENCHMARKS))
    try:
        import bench_import
    finally:
        sys.path.remove(str(BENCHMARKS))
    # an untimed warm-up round (99 ms each, left out), then the machine twice as slow in the second
    # round: the per-round ratios are 1.3 and 1.5
    durations = iter([99.0, 99.0, 10.0, 13.0, 20.0, 30.0])
    monkeypatch.setattr(bench_import, "fresh_run", lambda statement: (next(durations), []))
    statements = {bench_import.FLOOR: "import numpy, scipy.sparse", "import skinlab": "import skinlab"}
    rows = bench_import.measure(statements, runs=2)
    assert rows[bench_import.FLOOR][:2] == (15.0, 1.0)
    assert rows["import skinlab"][0] == 21.5 and abs(rows["import skinlab"][1] - 1.4) < 1e-12
    monkeypatch.setattr(bench_import, "measure", lambda: rows)
    bench_import.main()
    assert "import skinlab: 1.40x import numpy, scipy.sparse (target <= 1.5x): ok" in capsys.readouterr().out
    rows["import skinlab"] = (30.0, 2.0, [])
    bench_import.main()
    assert capsys.readouterr().out.rstrip().endswith("(target <= 1.5x): OVER")


def test_mixer_benchmark_times_what_it_names():
    sys.path.insert(0, str(BENCHMARKS))
    try:
        import bench_mixer
    finally:
        sys.path.remove(str(BENCHMARKS))
    measured = bench_mixer.measure(repeats=2)
    assert measured["n_bones"] == 43 and measured["clips"] == ["walk", "faster", "wave"]
    assert all(measured[key] > 0 for key in ("fk_ms", "mix_ms", "mix_ratio", "slerp_ms", "hermite_ms", "squad_ms"))


@pytest.mark.integration  # grades notebook 00 (two answers' processes): about 1 s
def test_bench_grading_completes_the_course_so_that_it_earns_full_marks(tmp_path):
    sys.path.insert(0, str(BENCHMARKS))
    try:
        import bench_grading
    finally:
        sys.path.remove(str(BENCHMARKS))
    paths = bench_grading.completed_course(tmp_path)
    assert [p.name for p in paths] == sorted(p.name for p in (BENCHMARKS.parent / "notebooks").glob("*.ipynb"))
    wall, cpu, score, most = bench_grading.grade_timed(paths[0], seed=0)
    assert score == most == 2 and 0 < cpu < wall + 10


@pytest.mark.integration  # two interpreters with numpy: about 1-2 s
def test_kernel_memory_probe_reads_the_peak_of_what_the_process_touched():
    sys.path.insert(0, str(BENCHMARKS))
    try:
        import bench_kernel_memory
    finally:
        sys.path.remove(str(BENCHMARKS))
    touch = "import numpy as np\nblock = np.ones(40 * 2**20 // 8)\ndel block\n"  # 40 MiB, then freed

    def peak(prelude: str) -> dict:
        done = subprocess.run([sys.executable, "-c", prelude + bench_kernel_memory.PROBE], capture_output=True)
        return json.loads(done.stdout.decode().strip().splitlines()[-1])

    idle, touched = peak("import numpy as np\n"), peak(touch)
    key = "vmhwm_kib" if idle["vmhwm_kib"] is not None else "maxrss_kib"
    assert 38 * 1024 < touched[key] - idle[key] < 60 * 1024
