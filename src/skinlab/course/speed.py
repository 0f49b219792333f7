"""How fast is skinning? The thesis's speed table (section 4.3) and this machine's numbers.

The thesis measured its program on a 2007 PC (:data:`THESIS_MACHINE`) with its character at
six sizes, from 547 to 70,410 vertices (:data:`THESIS_TABLE`). Its times are whole frames at
1680 x 1050 without antialiasing, about 8 ms of which were the user interface and
housekeeping (:data:`THESIS_OVERHEAD_MS`). The "double", "quadruple" and "sextuple" models
were 2, 4 and 6 copies of the original (their vertex and triangle counts are exact
multiples of it).

:func:`measure_speed` times the same vertex counts here, with :func:`skinlab.models.humanoid`
of exactly those sizes, in up to six ways (:data:`SPEED_METHODS`):

``"numpy_lbs"``
    :func:`skinlab.skin` with linear blend skinning (one sparse matrix product).
``"numpy_dqs"``
    :func:`skinlab.skin` with dual quaternion skinning.
``"gpu_skin"``
    :meth:`skinlab.Renderer.skin_on_gpu`: the shader's skinning alone, read back by
    transform feedback (no drawing).
``"gpu_frame"``
    :meth:`skinlab.Renderer.render`: a whole frame (bone upload, skinning in the
    vertex shader, shading, reading the image back into numpy) at the thesis's 1680 x 1050.
``"gpu_skin_dqs"``, ``"gpu_frame_dqs"``
    The same two with the dual quaternion skinning shader.

Every time is the median of several calls (timings on a shared machine are noisy; the
medians are what the tables and plots show), each call with another pose of a walk so
nothing is cached between calls.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from skinlab.core.binding import Binding, bind
from skinlab.core.skinning import skin
from skinlab.core.validation import check_int
from skinlab.course._checking import agree, exercise, make_cases, run
from skinlab.course._predictions import check_predicted
from skinlab.course._style import PALETTE, figure, new_figure
from skinlab.models.clips import walk_cycle

__all__ = [
    "gpu_path_times",
    "check_work_groups",
    "check_crowd_row",
    "check_morph_texel",
    "ThesisRow",
    "THESIS_TABLE",
    "THESIS_VERTEX_COUNTS",
    "THESIS_MACHINE",
    "THESIS_OVERHEAD_MS",
    "THESIS_SIZE",
    "SPEED_METHODS",
    "METHOD_LABELS",
    "Timing",
    "time_call",
    "SpeedRow",
    "speed_binding",
    "measure_speed",
    "fit_line",
    "comparison_table",
    "comparison_markdown",
]


@dataclass(frozen=True)
class ThesisRow:
    """One row of the thesis's speed table.

    Attributes
    ----------
    model : str
        The thesis's name of the model.
    vertices, triangles : int
    ms : float
        Milliseconds per frame, skinned, including about 8 ms of user interface.
    fps : float
        Frames per second.
    """

    model: str
    vertices: int
    triangles: int
    ms: float
    fps: float


THESIS_TABLE = (
    ThesisRow("reduced (2)", 547, 1362, 13.0, 77.0),
    ThesisRow("reduced (1)", 2501, 5539, 16.0, 63.0),
    ThesisRow("original", 11735, 22971, 18.0, 56.0),
    ThesisRow("double", 23470, 45942, 27.0, 37.0),
    ThesisRow("quadruple", 46940, 91884, 45.0, 22.0),
    ThesisRow("sextuple", 70410, 137826, 63.0, 16.0),
)
"""The thesis's table (section 4.3): frame times of the skinned model at six sizes."""

THESIS_VERTEX_COUNTS = tuple(row.vertices for row in THESIS_TABLE)
"""``(547, 2501, 11735, 23470, 46940, 70410)``."""

THESIS_MACHINE = (
    "Windows XP, Core2 Duo E6550 2.33 GHz, 2 GB DDR2, ATI Radeon HD 2400 "
    "(512 MB, 40 shader processors), 1680 x 1050 without antialiasing"
)
"""The computer the thesis measured on."""

THESIS_OVERHEAD_MS = 8.0
"""Milliseconds per frame the thesis's program spent on its user interface and housekeeping."""

THESIS_SIZE = (1680, 1050)
"""The thesis's screen size in pixels, ``(width, height)``."""

SPEED_METHODS = ("numpy_lbs", "numpy_dqs", "gpu_skin", "gpu_frame", "gpu_skin_dqs", "gpu_frame_dqs")
"""What :func:`measure_speed` can time; see the module documentation."""

METHOD_LABELS = {
    "numpy_lbs": "numpy skin(), LBS",
    "numpy_dqs": "numpy skin(), DQS",
    "gpu_skin": "shader skinning only (transform feedback)",
    "gpu_frame": "shader frame incl. readback",
    "gpu_skin_dqs": "DQS shader skinning only",
    "gpu_frame_dqs": "DQS shader frame incl. readback",
}
"""Human-readable names of :data:`SPEED_METHODS`, for tables and legends."""


# ---------------------------------------------------------------------- arguments
def _check_methods(methods) -> tuple:
    if methods is None:
        return SPEED_METHODS
    if isinstance(methods, str):
        methods = (methods,)
    methods = tuple(methods)
    unknown = [m for m in methods if m not in SPEED_METHODS]
    if unknown or not methods:
        raise ValueError(f"methods: choose from {SPEED_METHODS}, got {list(methods)}")
    return methods


# ------------------------------------------------------------------------- timing
@dataclass(frozen=True, eq=False)
class Timing:
    """Wall-clock times of repeated calls.

    Attributes
    ----------
    seconds : numpy.ndarray, shape (repeats,)
        One entry per timed call, in seconds.
    """

    seconds: np.ndarray

    @property
    def median_ms(self) -> float:
        """Median time per call in milliseconds."""
        return float(np.median(self.seconds) * 1e3)

    @property
    def min_ms(self) -> float:
        """Fastest call in milliseconds."""
        return float(np.min(self.seconds) * 1e3)

    @property
    def fps(self) -> float:
        """Calls per second at the median time (``1000 / median_ms``)."""
        return 1e3 / self.median_ms if self.median_ms > 0 else math.inf

    def __repr__(self) -> str:
        return f"Timing(median {self.median_ms:.3g} ms, min {self.min_ms:.3g} ms, {len(self.seconds)} calls)"


def time_call(function, repeats: int = 5, warmup: int = 1, arguments=None) -> Timing:
    """Time ``function`` over several calls with :func:`time.perf_counter`.

    Parameters
    ----------
    function : callable
        Called as ``function()``, or ``function(a)`` for each ``a`` of ``arguments``.
    repeats : int
        Timed calls (>= 1).
    warmup : int
        Untimed calls first (>= 0): the first call of many functions prepares caches
        (sparse matrices, GPU buffers, compiled shaders).
    arguments : sequence, optional
        One argument per call, used in turn (cycled), so that successive calls differ.

    Returns
    -------
    Timing
    """
    if not callable(function):
        raise TypeError(f"function: expected a callable, got {type(function).__name__}")
    repeats = check_int(repeats, "repeats", low=1)
    warmup = check_int(warmup, "warmup", low=0)
    arguments = None if arguments is None else list(arguments)
    if arguments is not None and not arguments:
        raise ValueError("arguments: give at least one argument, or None")

    def call(k):
        if arguments is None:
            return function()
        return function(arguments[k % len(arguments)])

    for k in range(warmup):
        call(k)
    seconds = np.empty(repeats)
    for k in range(repeats):
        start = time.perf_counter()
        call(warmup + k)
        seconds[k] = time.perf_counter() - start
    return Timing(seconds)


@dataclass(frozen=True, eq=False)
class SpeedRow:
    """This machine's times for one model size.

    Attributes
    ----------
    vertices, triangles : int
        Size of the model measured.
    timings : dict
        Method name (of :data:`SPEED_METHODS`) -> :class:`Timing`.
    size : tuple of int
        ``(width, height)`` of the rendered frames.
    thesis : ThesisRow or None
        The thesis's row with the same vertex count, if there is one.
    """

    vertices: int
    triangles: int
    timings: dict = field(default_factory=dict)
    size: tuple = THESIS_SIZE
    thesis: ThesisRow | None = None

    def ms(self, method: str) -> float:
        """Median milliseconds of ``method`` (NaN if it was not measured)."""
        timing = self.timings.get(method)
        return timing.median_ms if timing is not None else math.nan


def speed_binding(n_vertices: int) -> tuple:
    """The humanoid with ``n_vertices`` vertices, bound, and poses of a walk to time it with.

    Parameters
    ----------
    n_vertices : int
        500 to 100,000 (:func:`skinlab.models.humanoid`).

    Returns
    -------
    binding : Binding
        4 bones per vertex, falloff exponent 2 (the thesis's choice).
    poses : list of Pose
        8 poses evenly spaced over one walk cycle.
    """
    from skinlab.models import shapes as models

    mesh, skeleton = models.humanoid(check_int(n_vertices, "n_vertices", low=1))
    binding = bind(mesh, skeleton)
    walk = walk_cycle(skeleton)
    poses = []
    for k in range(8):
        walk.apply(skeleton, k / 8.0)
        poses.append(skeleton.forward_kinematics())
    return binding, poses


def measure_speed(
    vertex_counts=THESIS_VERTEX_COUNTS,
    repeats: int = 3,
    methods=None,
    size=THESIS_SIZE,
    samples: int = 0,
    renderer=None,
    progress=None,
) -> list:
    """Time skinning on this machine for several model sizes.

    Parameters
    ----------
    vertex_counts : sequence of int
        Model sizes (each 500 to 100,000); default the thesis's six.
    repeats : int
        Timed calls per method and size (each after one untimed warm-up call). 3 is quick
        and rough; 20 or more for numbers to quote.
    methods : sequence of str, optional
        Which of :data:`SPEED_METHODS` to time; default all of them.
    size : tuple of int
        ``(width, height)`` of the rendered frames; default the thesis's 1680 x 1050.
    samples : int
        MSAA samples of the frames; default 0, as the thesis (no antialiasing).
    renderer : Renderer, optional
        Used for the GPU methods (its own size and samples then apply); default a new
        renderer of ``size`` and ``samples``, closed afterwards.
    progress : callable, optional
        Called as ``progress(n_vertices)`` before each size is measured.

    Returns
    -------
    list of SpeedRow
        One per vertex count, in the given order.

    Raises
    ------
    RuntimeError
        If a GPU method is asked for and no OpenGL context can be made (see ``skinlab
        doctor``).
    """
    counts = [check_int(n, "vertex_counts", low=500) for n in vertex_counts]
    if not counts:
        raise ValueError("vertex_counts: give at least one model size")
    repeats = check_int(repeats, "repeats", low=1)
    methods = _check_methods(methods)
    if progress is not None and not callable(progress):
        raise TypeError(f"progress: expected a callable or None, got {type(progress).__name__}")
    own_renderer = renderer is None and any(m.startswith("gpu") for m in methods)
    if own_renderer:
        from skinlab.render.renderer import Renderer

        width, height = size
        renderer = Renderer(width, height, samples=samples)
    thesis = {row.vertices: row for row in THESIS_TABLE}
    rows = []
    try:
        for n in counts:
            if progress is not None:
                progress(n)
            binding, poses = speed_binding(n)
            rows.append(_measure_one(binding, poses, repeats, methods, renderer, thesis.get(n), size))
    finally:
        if own_renderer:
            renderer.close()
    return rows


def _measure_one(binding: Binding, poses, repeats, methods, renderer, thesis_row, size) -> SpeedRow:
    calls = {
        "numpy_lbs": lambda pose: skin(binding, pose),
        "numpy_dqs": lambda pose: skin(binding, pose, method="dqs"),
        "gpu_skin": lambda pose: renderer.skin_on_gpu(binding, pose),
        "gpu_frame": lambda pose: renderer.render(binding, pose, color="plain"),
        "gpu_skin_dqs": lambda pose: renderer.skin_on_gpu(binding, pose, method="dqs"),
        "gpu_frame_dqs": lambda pose: renderer.render(binding, pose, color="plain", method="dqs"),
    }
    timings = {m: time_call(calls[m], repeats=repeats, warmup=1, arguments=poses) for m in methods}
    frame_size = (renderer.width, renderer.height) if renderer is not None else tuple(size)
    return SpeedRow(binding.n_vertices, binding.mesh.n_triangles, timings, frame_size, thesis_row)


# ------------------------------------------------------------------------ analysis
def fit_line(vertices, ms):
    """Least-squares line ``ms = fixed + per_vertex * vertices``.

    Parameters
    ----------
    vertices : array_like, shape (k,)
        Model sizes, at least two different ones.
    ms : array_like, shape (k,)
        Times in milliseconds.

    Returns
    -------
    fixed : float
        Milliseconds at zero vertices (per-frame cost independent of the model).
    per_vertex : float
        Milliseconds per vertex.
    """
    x = np.asarray(vertices, dtype=np.float64)
    y = np.asarray(ms, dtype=np.float64)
    if x.ndim != 1 or x.shape != y.shape:
        raise ValueError(
            f"vertices, ms: expected two 1-D arrays of the same length, got shapes {x.shape} and {y.shape}"
        )
    if len(np.unique(x)) < 2:
        raise ValueError("vertices: a line needs at least two different model sizes")
    per_vertex, fixed = np.polyfit(x, y, 1)
    return float(fixed), float(per_vertex)


def _columns(rows) -> list:
    return [m for m in SPEED_METHODS if any(m in row.timings for row in rows)]


def comparison_table(rows) -> str:
    """The thesis's table next to this machine's medians, as plain text.

    Parameters
    ----------
    rows : sequence of SpeedRow
        From :func:`measure_speed`.

    Returns
    -------
    str
        One line per row: vertices, the thesis's ms and fps, then this machine's median ms of
        every measured method (and the fps of a shader frame).
    """
    rows = list(rows)
    methods = _columns(rows)
    short = {
        "numpy_lbs": "numpy LBS",
        "numpy_dqs": "numpy DQS",
        "gpu_skin": "GPU skin",
        "gpu_frame": "GPU frame",
        "gpu_skin_dqs": "GPU skin DQS",
        "gpu_frame_dqs": "GPU frame DQS",
    }
    widths = {m: max(13, len(short[m]) + 3) for m in methods}
    header = f"{'vertices':>8}  {'triangles':>9}  {'thesis ms':>9}  {'fps':>4}  " + "  ".join(
        f"{short[m] + ' ms':>{widths[m]}}" for m in methods
    )
    if "gpu_frame" in methods:
        header += f"  {'frame fps':>9}"
    lines = [header, "-" * len(header)]
    for row in rows:
        thesis = row.thesis
        line = (
            f"{row.vertices:>8}  {row.triangles:>9}  "
            + (f"{thesis.ms:>9.0f}  {thesis.fps:>4.0f}  " if thesis else f"{'':>9}  {'':>4}  ")
            + "  ".join(f"{row.ms(m):>{widths[m]}.2f}" for m in methods)
        )
        if "gpu_frame" in methods:
            line += f"  {1e3 / row.ms('gpu_frame'):>9.0f}"
        lines.append(line)
    if rows:
        width, height = rows[0].size
        lines.append(
            f"(frames here {width} x {height}; the thesis's times are whole frames "
            f"incl. ~8 ms of UI, on {THESIS_MACHINE})"
        )
    return "\n".join(lines)


def comparison_markdown(rows) -> str:
    """:func:`comparison_table` as a Markdown table (for ``IPython.display.Markdown``).

    Parameters
    ----------
    rows : sequence of SpeedRow

    Returns
    -------
    str
    """
    rows = list(rows)
    methods = _columns(rows)
    header = ["model (thesis)", "vertices", "thesis ms", "thesis fps", *(METHOD_LABELS[m] + " ms" for m in methods)]
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join(["---"] + ["---:"] * (len(header) - 1)) + "|"]
    for row in rows:
        thesis = row.thesis
        cells = [
            thesis.model if thesis else "",
            f"{row.vertices:,}",
            f"{thesis.ms:.0f}" if thesis else "",
            f"{thesis.fps:.0f}" if thesis else "",
            *(f"{row.ms(m):.2f}" for m in methods),
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


@figure(
    "speed",
    "Time per frame against model size: the thesis's 2007 PC against this machine, numpy skinning against the shader",
)
def speed_plot(rows=None, repeats: int = 3, vertex_counts=THESIS_VERTEX_COUNTS):
    """The thesis's frame times and this machine's medians against the vertex count (log-log).

    Parameters
    ----------
    rows : sequence of SpeedRow, optional
        From :func:`skinlab.measure_speed`; default: measured now with ``repeats``
        and ``vertex_counts`` (about 10 s for the thesis's six sizes).
    repeats : int
    vertex_counts : sequence of int

    Returns
    -------
    matplotlib.figure.Figure
    """
    rows = measure_speed(vertex_counts, repeats=repeats) if rows is None else list(rows)
    fig, ax = new_figure(width=6.4, height=5.0)
    thesis = THESIS_TABLE
    x = [row.vertices for row in thesis]
    ax.plot(x, [row.ms for row in thesis], "-s", color="black", label="thesis: frame (HD 2400, incl. ~8 ms UI)")
    ax.plot(
        x,
        [row.ms - THESIS_OVERHEAD_MS for row in thesis],
        ":s",
        color=PALETTE["muted"],
        ms=4,
        label="thesis: frame minus ~8 ms UI",
    )
    styles = {
        "gpu_frame": (PALETTE["c1"], "-o"),
        "gpu_skin": (PALETTE["quaternion_fixed"], "--o"),
        "gpu_frame_dqs": (PALETTE["product"], "-D"),
        "gpu_skin_dqs": (PALETTE["product"], ":D"),
        "numpy_lbs": (PALETTE["highlight"], "-^"),
        "numpy_dqs": (PALETTE["c2"], "--^"),
    }
    mine = [row.vertices for row in rows]
    for method, (color, style) in styles.items():
        if any(method in row.timings for row in rows):
            label = f"here: {METHOD_LABELS[method]}"
            if method.startswith("gpu_frame") and rows:
                label += f" ({rows[0].size[0]} x {rows[0].size[1]})"
            ax.plot(mine, [row.ms(method) for row in rows], style, color=color, ms=4, label=label)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ticks = sorted(set(x) | set(mine))
    ax.set_xticks(ticks, [f"{n:,}" for n in ticks], rotation=30, fontsize=8)
    ax.minorticks_off()
    ax.set_xlabel("vertices")
    ax.set_ylabel("milliseconds (median)")
    ax.axhline(1000.0 / 60.0, color=PALETTE["light"], lw=1)
    ax.annotate(
        "60 fps",
        (ticks[-1], 1000.0 / 60.0),
        textcoords="offset points",
        xytext=(-30, 3),
        fontsize=8,
        color=PALETTE["muted"],
    )
    fig.legend(loc="outside lower center", ncols=2, fontsize=7.5)
    return fig


def _fit_line_reference(vertices, ms):
    """Least-squares line ``ms = fixed + per_vertex * vertices`` (:func:`skinlab.speed.fit_line`).

    Parameters
    ----------
    vertices, ms : numpy.ndarray, shape (k,)

    Returns
    -------
    (float, float)
        ``(fixed, per_vertex)``.
    """
    x, y = np.asarray(vertices, dtype=np.float64), np.asarray(ms, dtype=np.float64)
    per_vertex = float(np.sum((x - x.mean()) * (y - y.mean())) / np.sum((x - x.mean()) ** 2))
    return float(y.mean() - per_vertex * x.mean()), per_vertex


def _max_vertices_reference(fixed_ms, per_vertex_ms, fps):
    """The largest model that still renders at ``fps`` under the cost model ``fixed + per_vertex n``.

    Parameters
    ----------
    fixed_ms, per_vertex_ms : float
        Milliseconds per frame, and per vertex (> 0).
    fps : float
        Wanted frames per second.

    Returns
    -------
    int
        ``floor((1000 / fps - fixed_ms) / per_vertex_ms)``, or 0 if even an empty frame is too slow.
    """
    return max(0, math.floor((1000.0 / fps - fixed_ms) / per_vertex_ms))


@exercise(
    "fit_line",
    "08",
    "a least-squares line through (vertices, ms)",
    _fit_line_reference,
    forbidden=(fit_line,),
)
def check_fit_line(fit_line, n_cases: int = 12, seed: int = 81, verbose: bool = True) -> bool:
    """Check ``fit_line(vertices, ms) -> (fixed, per_vertex)``.

    Parameters
    ----------
    fit_line : callable
        Your function.
    n_cases, seed, verbose
        As in :func:`check_key_segment`.

    Returns
    -------
    bool
    """
    thesis_x = np.array([547.0, 2501.0, 11735.0, 23470.0, 46940.0, 70410.0])
    fixed = [(thesis_x, np.array([13.0, 16.0, 18.0, 27.0, 45.0, 63.0])), (np.array([0.0, 1.0]), np.array([1.0, 3.0]))]

    def random_case(rng):
        x = np.sort(rng.uniform(500, 100_000, int(rng.integers(3, 8))))
        return x, rng.uniform(1, 10) + rng.uniform(1e-4, 1e-3) * x + rng.normal(0, 0.5, len(x))

    cases = make_cases(n_cases, seed, fixed, random_case)

    def swapped(args, expected, got):
        return "return (fixed, per_vertex): the intercept first, then the slope" if agree(got[::-1], expected) else None

    return run("fit_line", fit_line, cases, _fit_line_reference, ("vertices", "ms"), (swapped,), verbose)


@exercise("max_vertices", "08", "the largest model that still renders at a frame rate", _max_vertices_reference)
def check_max_vertices(max_vertices, n_cases: int = 12, seed: int = 82, verbose: bool = True) -> bool:
    """Check ``max_vertices(fixed_ms, per_vertex_ms, fps) -> int``.

    Parameters
    ----------
    max_vertices : callable
        Your function.
    n_cases, seed, verbose
        As in :func:`check_key_segment`.

    Returns
    -------
    bool
    """
    fixed = [(8.0, 0.0008, 60.0), (9.0, 0.00035, 30.0), (20.0, 0.001, 60.0)]
    cases = make_cases(
        n_cases,
        seed,
        fixed,
        lambda rng: (float(rng.uniform(0, 15)), float(rng.uniform(1e-4, 2e-3)), float(rng.choice([24, 30, 60, 120]))),
    )

    def negative(args, expected, got):
        return "if the fixed cost alone exceeds the frame budget no model fits: return 0" if got < 0 else None

    def budget(args, expected, got):
        fixed_ms, per_vertex_ms, fps = args
        if abs(got - (1.0 / fps - fixed_ms) / per_vertex_ms) < 1:
            return "the frame budget in milliseconds is 1000 / fps"
        return None

    return run(
        "max_vertices",
        max_vertices,
        cases,
        _max_vertices_reference,
        ("fixed_ms", "per_vertex_ms", "fps"),
        (budget, negative),
        verbose,
    )


LARGER_MODEL = 140_820
"""The prediction ``larger_frame_ms``: vertices of a model twice the thesis's largest."""


def _larger_frame_ms_reference():
    """The line fitted to :data:`THESIS_TABLE` at :data:`LARGER_MODEL` vertices, in milliseconds."""
    fixed, per_vertex = _fit_line_reference([r.vertices for r in THESIS_TABLE], [r.ms for r in THESIS_TABLE])
    return fixed + per_vertex * LARGER_MODEL


@exercise(
    "larger_frame_ms",
    "08",
    "predict the frame time of a twice larger model from the fitted line",
    _larger_frame_ms_reference,
    kind="predict",
)
def check_larger_frame_ms(larger_frame_ms, verbose: bool = True) -> bool:
    """Check the prediction ``larger_frame_ms``: the thesis PC's frame time for 140,820 vertices.

    Read off the line fitted to the thesis's table (``fixed + per_vertex * n``, printed in the
    notebook); within 3 % of :func:`_larger_frame_ms_reference` is right (the printed
    coefficients are rounded).

    Parameters
    ----------
    larger_frame_ms : float
        Your prediction in milliseconds, or ``...`` while you think.
    verbose : bool
        Print the verdict.

    Returns
    -------
    bool

    Raises
    ------
    TypeError
        ``larger_frame_ms`` is not a number.
    """

    def verdict(ms):
        expected = _larger_frame_ms_reference()
        fixed, _ = _fit_line_reference([r.vertices for r in THESIS_TABLE], [r.ms for r in THESIS_TABLE])
        largest = max(THESIS_TABLE, key=lambda r: r.vertices)

        def near(value):
            return abs(ms - value) <= 0.03 * abs(value)

        hints = (
            "add the fixed cost: a frame costs fixed + per_vertex * n" if near(expected - fixed) else None,
            "twice the vertices doubles only the per-vertex part, not the fixed part" if near(2 * largest.ms) else None,
            "use the line fitted to the thesis's table (the first line printed above), in milliseconds",
        )
        return near(expected), hints

    return check_predicted("larger_frame_ms", larger_frame_ms, verdict, verbose)


# ------------------------------------------------------- the GPU as engines use it
def gpu_path_times(renderer, n_vertices: int = 2000, views: int = 3, crowd: int = 20, repeats: int = 5) -> dict:
    """Median ms ``{case: (baseline, candidate)}`` of the engine paths on ``renderer`` (no antialiasing).

    The humanoid of ``n_vertices`` (:func:`speed_binding`), ``repeats`` calls each as poses change
    (:func:`time_call`): ``"1 view"`` and ``f"{views} views"`` compare the vertex shader in every draw
    with compute pre-skinning once; ``f"crowd of {crowd}"`` one draw per character with one
    instanced draw.
    """
    from skinlab.render.camera import Camera

    binding, poses = speed_binding(n_vertices)
    cameras = [renderer.camera_for(binding.mesh, azimuth=a) for a in np.linspace(0.0, 240.0, views)]
    times = {}
    for label, chosen in (("1 view", cameras[:1]), (f"{views} views", cameras)):
        times[label] = tuple(
            time_call(
                lambda pose, pre=pre, chosen=chosen: renderer.render_views(
                    binding, pose, chosen, pre_skin=pre, antialias=False
                ),
                repeats,
                arguments=poses,
            ).median_ms
            for pre in (False, True)
        )
    offsets = np.array([[1.2 * (k % 5), 0.0, -1.2 * (k // 5)] for k in range(crowd)])
    lower, upper = binding.mesh.bounds()
    camera = Camera.frame(lower + offsets.min(axis=0), upper + offsets.max(axis=0), elevation=25.0)
    phases = [[poses[(shift + k) % len(poses)] for k in range(crowd)] for shift in range(len(poses))]
    times[f"crowd of {crowd}"] = tuple(
        time_call(
            lambda chosen, one=one: renderer.render_crowd(
                binding, chosen, offsets, camera, instanced=one, antialias=False
            ),
            repeats,
            arguments=phases,
        ).median_ms
        for one in (False, True)
    )
    return times


def _work_groups_reference(n_vertices, local_size):
    """Work groups of ``local_size`` invocations that cover ``n_vertices``: the ceiling of the quotient."""
    return -(-int(n_vertices) // int(local_size))


@exercise(
    "work_groups",
    "08",
    "the work groups a compute shader dispatches to skin every vertex once",
    _work_groups_reference,
    forbidden=(math.ceil,),
)
def check_work_groups(work_groups, n_cases: int = 12, seed: int = 84, verbose: bool = True) -> bool:
    """Check ``work_groups(n_vertices, local_size) -> int``.

    Parameters
    ----------
    work_groups : callable
        Your function: a vertex count and the shader's ``local_size_x`` in, the number of work
        groups to dispatch out (every vertex covered, no group wasted).
    n_cases, seed, verbose
        Number of cases (the first ones are fixed), seed of the random ones, print the verdict.

    Returns
    -------
    bool
    """
    fixed = [(12000, 64), (64, 64), (65, 64), (1, 256)]
    cases = make_cases(n_cases, seed, fixed, lambda rng: (int(rng.integers(1, 200_000)), int(2 ** rng.integers(4, 10))))

    def floor(args, expected, got):
        n, size = args
        if got == n // size and n % size:
            return "n // local_size leaves the last vertices out: the last group is partly used, round up"
        return None

    return run(
        "work_groups", work_groups, cases, _work_groups_reference, ("n_vertices", "local_size"), (floor,), verbose
    )


def _crowd_row_reference(instance, bone, n_bones):
    """The bone texture's row of ``bone`` in character ``instance`` (palettes one after another)."""
    return int(instance) * int(n_bones) + int(bone)


@exercise(
    "crowd_row",
    "08",
    "the bone texture row an instanced crowd's vertex shader reads for one bone of one character",
    _crowd_row_reference,
)
def check_crowd_row(crowd_row, n_cases: int = 12, seed: int = 85, verbose: bool = True) -> bool:
    """Check ``crowd_row(instance, bone, n_bones) -> int``.

    Parameters
    ----------
    crowd_row : callable
        Your function: ``gl_InstanceID``, the vertex's bone index and the rig's bone count in, the
        texture row of that bone's matrix out (instance 0's palette first, then instance 1's, ...).
    n_cases, seed, verbose
        As in :func:`check_work_groups`.

    Returns
    -------
    bool
    """
    fixed = [(0, 5, 43), (2, 0, 43), (3, 7, 24)]

    def random_case(rng):
        n_bones = int(rng.integers(1, 200))
        return int(rng.integers(0, 100)), int(rng.integers(0, n_bones)), n_bones

    def swapped(args, expected, got):
        instance, bone, n_bones = args
        if got == bone * n_bones + instance and got != expected:
            return "one character's bones are consecutive rows: instance * n_bones + bone"
        return None

    cases = make_cases(n_cases, seed, fixed, random_case)
    return run(
        "crowd_row", crowd_row, cases, _crowd_row_reference, ("instance", "bone", "n_bones"), (swapped,), verbose
    )


def _morph_texel_reference(target, vertex, width, rows):
    """The texel ``(x, y)`` of ``target``'s position offset of ``vertex`` in ``morph.glsl``'s layout."""
    return np.array([int(vertex) % int(width), int(target) * int(rows) + int(vertex) // int(width)])


@exercise(
    "morph_texel",
    "08",
    "where a morph target's offset of one vertex sits in the GPU's offsets texture",
    _morph_texel_reference,
)
def check_morph_texel(morph_texel, n_cases: int = 12, seed: int = 86, verbose: bool = True) -> bool:
    """Check ``morph_texel(target, vertex, width, rows) -> (x, y)``.

    Parameters
    ----------
    morph_texel : callable
        Your function: a target index, a vertex index, the texture's width in texels and the rows
        each target takes (``ceil(n_vertices / width)``) in; the texel's column and row out.
    n_cases, seed, verbose
        As in :func:`check_work_groups`.

    Returns
    -------
    bool
    """
    fixed = [(0, 5, 4096, 3), (2, 4100, 4096, 2)]

    def random_case(rng):
        width = int(rng.integers(16, 5000))
        n_vertices = int(rng.integers(1, 40_000))
        rows = -(-n_vertices // width)
        return int(rng.integers(0, 8)), int(rng.integers(0, n_vertices)), width, rows

    def transposed(args, expected, got):
        target, vertex, width, rows = args
        if agree(np.asarray(got, dtype=float), expected[::-1].astype(float)):
            return "(x, y) is (column, row): the column is vertex % width"
        return None

    cases = make_cases(n_cases, seed, fixed, random_case)
    return run(
        "morph_texel",
        morph_texel,
        cases,
        _morph_texel_reference,
        ("target", "vertex", "width", "rows"),
        (transposed,),
        verbose,
    )
