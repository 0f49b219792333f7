"""Notebooks 04 and 09 in a real JupyterLab, driven by headless Chromium (issues 4 and 14).

The only test where widget callbacks run where they do for a student: JupyterLab >= 4.4 with
ipykernel 7 calls them on kernel subshell threads, so an OpenGL call outside the renderer's own
thread would show up here as black or missing frames. The test starts JupyterLab on a free
port with a random token on a copy of the notebooks in which 04 and 09 keep only the cells that
their panels and 3D views need (``notebook_client.needed_cells``; every cell of every notebook
runs once, in tests/test_notebooks.py), runs all cells of notebook 04, moves the
falloff exponent and a joint slider with the keyboard, checks the pixels of the rendered image
and of the pythreejs canvas, and measures how long a slider step takes to reach the screen,
beside the floor of that path: an :class:`~skinlab.ui.EchoPanel` added in a new cell, whose
slider swaps two cached images (steps on the two sliders alternate, so both see the same load;
each floor step waits until the panel's previous step has sent its sharp PNG and its 3D view
update, so that it never competes with them).
It counts the bytes the browser receives over the kernel websocket per slider step of two
standalone 3D views of the humanoid added in another cell, one sending vertices and one bone
transforms (issue 25).
Then it runs notebook 09 and slides the inverse-kinematics target of the left hand: the arm
follows in the rendered image and in the three.js view.

Screenshots go to ``test-artifacts/browser/``. Needs Debian's ``/usr/bin/chromium``
(``apt-get install chromium``; Playwright never downloads a browser here): without it the test
is skipped, unless the environment variable ``CI`` is set, in which case it fails.
"""

from __future__ import annotations

import io
import json
import os
import secrets
import shutil
import socket
import statistics
import subprocess
import sys
import time
import urllib.error
import urllib.request
from contextlib import contextmanager
from pathlib import Path
from types import SimpleNamespace

import nbformat
import numpy as np
import pytest
from PIL import Image

from notebook_client import needed_cells

pytestmark = [pytest.mark.browser, pytest.mark.integration]

ROOT = Path(__file__).resolve().parents[1]
ARTIFACTS = ROOT / "test-artifacts" / "browser"
CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--enable-unsafe-swiftshader",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
NOTEBOOK = "04_binding_weights.ipynb"
PANEL = ".skinlab-binding-panel"
IK_NOTEBOOK = "09_inverse_kinematics.ipynb"
IK_PANEL = ".skinlab-ik-panel"
SHOWN = {NOTEBOOK: ("BindingPanel(", "ThreeView("), IK_NOTEBOOK: ("IKPanel(", "ThreeView(")}
"""The notebooks the test opens, and text of the cells (the panels, the 3D views) their copies keep."""
FINISHED = "skinlab: every cell has run"
"""Printed by the last cell of each cut copy: the page is handed over once it shows."""
LATENCY_STEPS = 12
FLOOR_STEPS = 12
"""Single steps on the panel's joint slider, each after one on the echo's (the floor)."""
LATENCY_TARGET_MS = 80.0
"""The goal for the median slider-step-to-new-image time (issue 4); printed and saved."""
OVER_FLOOR_TARGET_MS = 20.0
"""The goal for the median single step beyond the floor's median (issue 13); printed and saved."""
ECHO_CELL = "from skinlab.ui import EchoPanel; echo = EchoPanel(panel, 'thigh_l'); echo"
BYTES_STEPS = 3
"""Slider steps on each of the two 3D views whose received bytes are counted."""
BYTES_CELL = (
    "def bytes_view(mode):\n"
    "    view = ThreeView(binding, skeleton, controls=skinlab.ui.PoseControls(skeleton, ['thigh_l'], step=8.0),\n"
    "                     skinning=mode, width=320, height=260, name=f'bytes-{mode}')\n"
    "    return widgets.VBox([view.controls.widget, view.widget]).add_class(f'skinlab-bytes-{mode}')\n"
    "widgets.HBox([bytes_view('vertices'), bytes_view('bones')])"
)
"""A cell showing the humanoid's 3D view twice, ``skinning="vertices"`` and ``"bones"``, each
with its own slider bending ``thigh_l`` by 8 degrees a step."""
LATENCY_LIMIT_MS = float(os.environ.get("SKINLAB_LATENCY_LIMIT_MS", "1000"))
"""The median that fails the test: frames queueing up or stalling take seconds, while a busy
shared machine can slow an honest step well past the 80 ms goal (speed is measured, not
asserted, on these noisy machines). Set ``SKINLAB_LATENCY_LIMIT_MS=80`` to enforce the goal
on a quiet machine."""
OVER_FLOOR_LIMIT_MS = float(os.environ.get("SKINLAB_OVER_FLOOR_LIMIT_MS", "inf"))
"""The single steps' median beyond the floor's median (measured in the same run) that fails
the test; not enforced by default, for the same reason. ``SKINLAB_OVER_FLOOR_LIMIT_MS=20``
enforces issue 13's goal."""


def _require_chromium() -> None:
    if CHROMIUM.is_file():
        return
    message = f"{CHROMIUM} is missing: install Debian's Chromium (apt-get install -y chromium)"
    if os.environ.get("CI"):
        pytest.fail(message + " (CI is set, so the browser test may not be skipped)")
    pytest.skip(message)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _decode(png: bytes) -> np.ndarray:
    return np.array(Image.open(io.BytesIO(png)).convert("RGB"))


def _drawn_fraction(image: np.ndarray) -> float:
    """Fraction of pixels that are not (near) white background."""
    return float(np.mean(np.any(image < 240, axis=-1)))


def _black_fraction(image: np.ndarray) -> float:
    return float(np.mean(np.all(image < 16, axis=-1)))


def _changed_fraction(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.mean(np.any(np.abs(a.astype(int) - b.astype(int)) > 24, axis=-1)))


def _assert_a_real_frame(image: np.ndarray, what: str) -> None:
    drawn, black = _drawn_fraction(image), _black_fraction(image)
    if drawn <= 0.03:
        pytest.fail(f"{what}: only {drawn:.1%} of the pixels show anything (blank frame)")
    if black >= 0.2:
        pytest.fail(f"{what}: {black:.1%} of the pixels are black (a GL call outside the GL thread?)")


def _write_cut_copy(source: Path, target: Path, shown: tuple[str, ...]) -> None:
    """``source`` with only the code cells that its cells holding any of ``shown`` need, then one
    printing :data:`FINISHED`."""
    notebook = needed_cells(nbformat.read(source, as_version=4), lambda cell: any(s in cell.source for s in shown))
    notebook.cells.append(nbformat.v4.new_code_cell(f"print({FINISHED!r})"))
    nbformat.write(notebook, target)


class _KernelBytes:
    """Payload bytes and frames a page has received over its kernel websockets
    (``/api/kernels/<id>/channels``), and the :func:`time.monotonic` time the last frame came
    (as Playwright hands it over)."""

    def __init__(self):
        self.total = 0
        self.frames = 0
        self.last = time.monotonic()

    def watch(self, websocket) -> None:
        """Count ``websocket``'s received frames if it is a kernel's (a ``page.on("websocket")`` handler)."""
        if "/api/kernels/" in websocket.url:
            websocket.on("framereceived", self._received)

    def _received(self, payload) -> None:
        self.total += len(payload.encode() if isinstance(payload, str) else payload)
        self.frames += 1
        self.last = time.monotonic()


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    """JupyterLab on a free port with a random token, serving a copy of notebooks/."""
    _require_chromium()
    base = tmp_path_factory.mktemp("lab")
    notebooks = base / "notebooks"
    shutil.copytree(ROOT / "notebooks", notebooks, ignore=shutil.ignore_patterns("figures", ".ipynb_checkpoints"))
    for name, shown in SHOWN.items():
        _write_cut_copy(ROOT / "notebooks" / name, notebooks / name, shown)
    notification = base / "settings" / "@jupyterlab" / "apputils-extension" / "notification.jupyterlab-settings"
    notification.parent.mkdir(parents=True)
    notification.write_text(json.dumps({"fetchNews": "false"}))  # no "get Jupyter news?" toast over the widgets
    port, token = _free_port(), secrets.token_hex(16)
    env = dict(
        os.environ,
        JUPYTER_CONFIG_DIR=str(base / "config"),
        JUPYTER_RUNTIME_DIR=str(base / "runtime"),
        JUPYTER_DATA_DIR=str(base / "data"),
        PYTHONUNBUFFERED="1",
    )
    command = [
        sys.executable,
        "-m",
        "jupyterlab",
        "--no-browser",
        "--allow-root",
        f"--port={port}",
        "--ServerApp.ip=127.0.0.1",
        f"--ServerApp.token={token}",
        f"--notebook-dir={notebooks}",
        f"--LabApp.workspaces_dir={base / 'workspaces'}",
        f"--LabApp.user_settings_dir={base / 'settings'}",
    ]
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    log = open(ARTIFACTS / "jupyterlab.log", "wb")
    server = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT, env=env, cwd=base)
    url = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 90
        while True:
            try:
                with urllib.request.urlopen(f"{url}/api/status?token={token}", timeout=2) as response:
                    json.load(response)
                break
            except (urllib.error.URLError, ConnectionError, TimeoutError):
                if server.poll() is not None or time.monotonic() > deadline:
                    raise RuntimeError(f"JupyterLab did not start; see {ARTIFACTS / 'jupyterlab.log'}") from None
                time.sleep(0.3)
        yield {"url": url, "token": token, "notebooks": notebooks}
    finally:
        server.terminate()
        try:
            server.wait(20)
        except subprocess.TimeoutExpired:
            server.kill()
            server.wait(10)
        log.close()


@pytest.fixture(scope="module")
def playwright_driver(lab):
    """One Playwright driver for the module's browsers (the sync API allows one per thread)."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as driver:
        yield driver


@contextmanager
def _notebook_page(playwright, lab, profile: Path, notebook: str):
    """A fresh headless Chromium (own user data dir) with ``notebook`` open and all its cells run
    (the page is handed over once the last cell has printed :data:`FINISHED`)."""
    problems, received = [], _KernelBytes()
    context = playwright.chromium.launch_persistent_context(
        str(profile),
        executable_path=str(CHROMIUM),
        headless=True,
        args=CHROMIUM_ARGS,
        viewport={"width": 1600, "height": 1200},
    )
    try:
        page = context.pages[0] if context.pages else context.new_page()
        page.on("console", lambda m: problems.append(f"console {m.type}: {m.text}") if m.type == "error" else None)
        page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
        page.on("websocket", received.watch)
        page.goto(f"{lab['url']}/lab/tree/{notebook}?token={lab['token']}&reset")
        page.get_by_text("Python 3 (ipykernel) | Idle").first.wait_for(timeout=120_000)
        _run_all_cells(page)
        page.locator(".jp-OutputArea-output", has_text=FINISHED).first.wait_for(timeout=240_000)
        page.get_by_text("Python 3 (ipykernel) | Idle").first.wait_for(timeout=120_000)
        page.screenshot(path=ARTIFACTS / f"{notebook[:2]}_after_run_all.png")
        yield SimpleNamespace(page=page, problems=problems, received=received)
    finally:
        context.close()


@pytest.fixture(scope="module")
def lab_page(playwright_driver, lab, tmp_path_factory):
    """Notebook 04 open and run."""
    with _notebook_page(playwright_driver, lab, tmp_path_factory.mktemp("chromium-profile"), NOTEBOOK) as p:
        yield p


@pytest.fixture
def ik_page(playwright_driver, lab, tmp_path_factory):
    """Notebook 09 (inverse kinematics) open and run, in a browser of its own, closed after the test."""
    profile = tmp_path_factory.mktemp("chromium-ik")
    with _notebook_page(playwright_driver, lab, profile, IK_NOTEBOOK) as p:
        yield p


def _run_all_cells(page, attempts: int = 3) -> None:
    """Run > Run All Cells, until a code cell shows that it is running or has run."""
    started = """() => [...document.querySelectorAll('.jp-CodeCell .jp-InputPrompt')]
                          .some(p => /\\[(\\*|\\d+)\\]/.test(p.textContent))"""
    for _ in range(attempts):
        page.locator(".jp-NotebookPanel .jp-Notebook").first.click(position={"x": 5, "y": 5})
        page.locator(".lm-MenuBar-itemLabel", has_text="Run").first.click()
        page.locator(".lm-Menu-itemLabel", has_text="Run All Cells").first.click()
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:
            if page.evaluate(started):
                return
            page.wait_for_timeout(200)
    raise AssertionError(f"Run All Cells did not start the notebook after {attempts} attempts")


def _screenshot(locator, name: str) -> np.ndarray:
    locator.scroll_into_view_if_needed()
    png = locator.screenshot(path=ARTIFACTS / name, animations="disabled")
    return _decode(png)


def _install_frame_clock(page, image, clock: str = "__skinlab") -> None:
    """Record, in page time, every key press and every time ``image`` loads a new frame, in
    ``window[clock]``."""
    image.evaluate(f"""img => {{
        const clock = window.{clock} = {{loads: [], keys: []}};
        img.addEventListener("load", () => clock.loads.push(performance.now()));
        document.addEventListener("keydown", () => clock.keys.push(performance.now()), true);
    }}""")


def _step(page, handle, key: str = "ArrowRight", timeout: float = 15_000, clock: str = "__skinlab") -> float:
    """Press ``key`` on a slider handle; return ms from the key press to the next new frame of
    the image that ``window[clock]`` watches."""
    pressed = page.evaluate(f"() => window.{clock}.keys.length")
    handle.press(key)
    arrived = f"""() => {{
        const clock = window.{clock};
        return clock.keys.length > {pressed} && clock.loads.some(t => t > clock.keys[{pressed}]);
    }}"""
    page.wait_for_function(arrived, timeout=timeout)
    return page.evaluate(f"""() => {{
        const clock = window.{clock}, key = clock.keys[{pressed}];
        return clock.loads.find(t => t > key) - key;
    }}""")


def _settle(page, quiet_ms: int = 600, timeout: float = 15.0) -> None:
    """Wait until no new frame has arrived for ``quiet_ms`` (the sharp PNG after a drag included)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if page.evaluate(
            f"() => {{ const l = window.__skinlab.loads; return !l.length || "
            f"performance.now() - l[l.length - 1] > {quiet_ms}; }}"
        ):
            return
        page.wait_for_timeout(100)


def _canvas_after_update(page, canvas, before: np.ndarray, name: str, timeout: float = 20.0) -> np.ndarray:
    """A screenshot of the three.js ``canvas`` once it differs from ``before`` (the view follows a
    panel after the panel's frame, later on a busy machine), or the last one after ``timeout`` s."""
    deadline = time.monotonic() + timeout
    while True:
        page.wait_for_timeout(250)
        shot = _screenshot(canvas, name)
        if _changed_fraction(before, shot) > 0.002 or time.monotonic() > deadline:
            return shot


def _settle_sharp(page, image, timeout: float = 30.0) -> None:
    """Wait until ``image`` shows the sharp PNG that follows a step's JPEG, then until no new
    frame has arrived for a while: the step's follow-ups (the PNG, the 3D view) are over, so
    they cannot slow down the next measured step."""
    shown = """async img => { try { return (await (await fetch(img.src)).blob()).type; }
                              catch (e) { return ""; } }"""
    deadline = time.monotonic() + timeout
    while image.evaluate(shown) != "image/png":
        if time.monotonic() > deadline:
            raise AssertionError(f"no sharp PNG within {timeout:.0f} s of a slider step")
        page.wait_for_timeout(100)
    _settle(page, quiet_ms=350)


def _first_frames(page, panel, notebook: str, what: str) -> tuple:
    """A pose panel's image and the three.js canvas once the image has loaded, and their first
    screenshots (``<notebook>_image_initial.png``, ``<notebook>_threejs_initial.png``), the image's
    checked as a real frame (``what`` names it); the frame clock installed on the image."""
    image = panel.locator("img.skinlab-pose-image").first
    canvas = page.locator(".skinlab-three-canvas canvas").first
    image.scroll_into_view_if_needed()
    page.wait_for_function("img => img.complete && img.naturalWidth > 0", arg=image.element_handle(), timeout=30_000)
    _install_frame_clock(page, image)
    first = _screenshot(image, f"{notebook}_image_initial.png")
    _assert_a_real_frame(first, what)
    return image, canvas, first, _screenshot(canvas, f"{notebook}_threejs_initial.png")


def test_sliders_in_jupyterlab_update_the_image_and_the_3d_view(lab_page):
    page = lab_page.page
    panel = page.locator(PANEL).first
    image, canvas, first, canvas_first = _first_frames(page, panel, "04", "initial image")
    if _drawn_fraction(canvas_first) <= 0.03:
        pytest.fail("the pythreejs canvas shows nothing")

    exponent = panel.locator(".skinlab-exponent .noUi-handle").first
    readout = panel.locator(".skinlab-exponent .widget-readout").first
    before_text = readout.inner_text()
    for _ in range(6):  # 2 -> 2 ** -0.5: the influence zones smear along the limbs
        _step(page, exponent, "ArrowLeft")
    _settle(page)
    assert readout.inner_text() != before_text
    rebound = _screenshot(image, "04_image_exponent_moved.png")
    _assert_a_real_frame(rebound, "image after the exponent moved")
    if _changed_fraction(first, rebound) <= 0.005:
        pytest.fail("moving the exponent did not change the image")

    joint = panel.locator(".skinlab-joint-thigh_l-bend_x .noUi-handle").first
    joint.scroll_into_view_if_needed()
    for _ in range(20):
        _step(page, joint)
    _settle(page)
    image.scroll_into_view_if_needed()
    posed = _screenshot(image, "04_image_joint_moved.png")
    _assert_a_real_frame(posed, "image after the joint slider moved")
    if _changed_fraction(rebound, posed) <= 0.005:
        pytest.fail("moving the joint slider did not change the image")
    canvas_posed = _canvas_after_update(page, canvas, canvas_first, "04_threejs_joint_moved.png")
    if _drawn_fraction(canvas_posed) <= 0.03:
        pytest.fail("the pythreejs canvas went blank")
    if _changed_fraction(canvas_first, canvas_posed) <= 0.002:
        pytest.fail("the pythreejs view did not follow the sliders")

    page.screenshot(path=ARTIFACTS / "04_full_page.png", full_page=False)
    assert lab_page.problems == []


def _add_cell(page, after, source: str) -> None:
    """Type ``source`` into a new cell below the cell of ``after`` and run it."""
    cell = page.locator(".jp-Notebook .jp-CodeCell", has=after).first
    cell.locator(".jp-InputPrompt").first.click()
    page.keyboard.press("Escape")
    page.keyboard.press("b")
    page.keyboard.press("Enter")
    page.keyboard.insert_text(source)
    page.keyboard.press("Shift+Enter")


def _add_echo_panel(page, after):
    """A new cell below the cell of ``after`` showing :data:`ECHO_CELL`; returns the echo panel."""
    _add_cell(page, after, ECHO_CELL)
    echo = page.locator(".skinlab-echo-panel").first
    echo.wait_for(timeout=60_000)
    image = echo.locator("img.skinlab-echo-image").first
    page.wait_for_function("img => img.complete && img.naturalWidth > 0", arg=image.element_handle(), timeout=30_000)
    return echo


def _spread(times: list) -> str:
    q1, median, q3 = statistics.quantiles(times, n=4)
    return f"median {median:.0f} ms (quartiles {q1:.0f}-{q3:.0f} ms)"


def test_slider_step_latency_at_12000_vertices(lab_page):
    """Median time from a key press on a joint slider to the new frame on screen, beside the
    floor: the same from a key press on an :class:`~skinlab.ui.EchoPanel`'s slider."""
    page = lab_page.page
    panel = page.locator(PANEL).first
    image = panel.locator("img.skinlab-pose-image").first
    joint = panel.locator(".skinlab-joint-shin_l-bend_x .noUi-handle").first
    echo = _add_echo_panel(page, panel)
    echo_joint = echo.locator(".skinlab-joint-thigh_l-bend_x .noUi-handle").first
    _install_frame_clock(page, image)
    _install_frame_clock(page, echo.locator("img.skinlab-echo-image").first, "__skinlab_echo")
    image.evaluate("e => e.scrollIntoView({block: 'start'})")
    _settle(page)
    floor, single = [], []
    for k in range(FLOOR_STEPS):
        key = "ArrowRight" if k < FLOOR_STEPS // 2 else "ArrowLeft"
        floor.append(_step(page, echo_joint, key, clock="__skinlab_echo"))
        page.wait_for_timeout(150)
        single.append(_step(page, joint, key))
        _settle_sharp(page, image)
    dragged = []
    for _ in range(LATENCY_STEPS):
        dragged.append(_step(page, joint, "ArrowLeft"))
        page.wait_for_timeout(40)
    _settle(page)
    image.scroll_into_view_if_needed()
    _assert_a_real_frame(_screenshot(image, "04_image_after_latency_run.png"), "image after the latency run")
    floor_ms, single_ms, dragged_ms = (statistics.median(x) for x in (floor, single, dragged))
    over = [s - f for s, f in zip(single, floor)]
    load = os.getloadavg()
    report = (
        f"slider step -> new image at 12,000 vertices, {FLOOR_STEPS} single steps each after one of the floor "
        f"(an EchoPanel swapping two cached images), {LATENCY_STEPS} while dragging; load average "
        f"{load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} on {os.cpu_count()} cores\n"
        f"floor: {_spread(floor)}\nsingle steps: {_spread(single)}, "
        f"{single_ms - floor_ms:.0f} ms over the floor's median (goal {OVER_FLOOR_TARGET_MS:.0f} ms; "
        f"per pair of steps: {_spread(over)})\n"
        f"dragging: {_spread(dragged)} (goal {LATENCY_TARGET_MS:.0f} ms, limit {LATENCY_LIMIT_MS:.0f} ms)\n"
        f"floor (ms): {[round(x) for x in floor]}\nsingle steps (ms): {[round(x) for x in single]}\n"
        f"dragging (ms): {[round(x) for x in dragged]}"
    )
    print(report)
    (ARTIFACTS / "latency.txt").write_text(report + "\n")
    if max(single_ms, dragged_ms) > LATENCY_LIMIT_MS or single_ms - floor_ms > OVER_FLOOR_LIMIT_MS:
        pytest.fail(report)
    assert lab_page.problems == []


def _websocket_quiet(page, received: _KernelBytes, quiet_s: float = 0.5, timeout: float = 60.0) -> None:
    """Wait until the kernel websocket has been silent for ``quiet_s`` (counted from the call at the earliest)."""
    start = time.monotonic()
    while time.monotonic() - max(received.last, start) < quiet_s:
        if time.monotonic() - start > timeout:
            raise AssertionError(f"the kernel websocket was not quiet for {quiet_s} s within {timeout:.0f} s")
        page.wait_for_timeout(100)


def _bytes_per_step(page, handle, received: _KernelBytes, steps: int) -> tuple[list, list]:
    """Bytes and frames received over the kernel websocket from each of ``steps`` key presses on
    ``handle`` until the websocket is quiet (a late reply counts for the next step; the sums are exact)."""
    sizes, frames = [], []
    for _ in range(steps):
        before, frames_before = received.total, received.frames
        handle.press("ArrowRight")
        _websocket_quiet(page, received)
        sizes.append(received.total - before)
        frames.append(received.frames - frames_before)
    return sizes, frames


def test_bytes_per_slider_step_of_the_3d_view(lab_page):
    """Bytes the browser receives per slider step of the humanoid's 3D view: every vertex
    (``skinning="vertices"``, before issue 25) against bone transforms (``"bones"``, after)."""
    page, received = lab_page.page, lab_page.received
    _add_cell(page, page.locator(PANEL).first, BYTES_CELL)
    sizes, frames, canvases = {}, {}, {}
    for mode in ("vertices", "bones"):
        view = page.locator(f".skinlab-bytes-{mode}").first
        view.wait_for(timeout=60_000)
        handle = view.locator(".skinlab-joint-thigh_l-bend_x .noUi-handle").first
        canvas = view.locator(".skinlab-three-canvas canvas").first
        canvas.scroll_into_view_if_needed()
        _websocket_quiet(page, received)
        before = _screenshot(canvas, f"04_bytes_{mode}_initial.png")
        sizes[mode], frames[mode] = _bytes_per_step(page, handle, received, BYTES_STEPS)
        canvases[mode] = (before, _canvas_after_update(page, canvas, before, f"04_bytes_{mode}_moved.png"))
    vertices, bones = (statistics.median(sizes[m]) for m in ("vertices", "bones"))
    report = (
        f"bytes received over the kernel websocket per slider step of the 12,000-vertex humanoid's 3D view, "
        f"median of {BYTES_STEPS} steps: skinning='vertices' {vertices / 1024:.1f} KiB, "
        f"skinning='bones' {bones / 1024:.1f} KiB ({vertices / bones:.0f} times fewer); means "
        f"{statistics.mean(sizes['vertices']) / 1024:.1f} and {statistics.mean(sizes['bones']) / 1024:.1f} KiB\n"
        + "".join(f"{m} (bytes): {sizes[m]}, frames: {frames[m]}\n" for m in sizes)
    )
    print(report)
    (ARTIFACTS / "bytes_per_step.txt").write_text(report)
    if not bones < vertices / 5:
        pytest.fail(report)
    before, moved = canvases["bones"]
    if _drawn_fraction(moved) <= 0.03:
        pytest.fail("the canvas of the bones view shows nothing")
    if _changed_fraction(before, moved) <= 0.002:
        pytest.fail("the canvas of the bones view did not follow its slider")
    assert lab_page.problems == []


def _solid(mask: np.ndarray) -> np.ndarray:
    """``mask`` without its one-pixel lines (eroded by a 3x3 cross): a moved limb is a solid
    region, while a frame caught before its antialiased (PNG) replacement differs only along edges."""
    inner = mask[1:-1, 1:-1] & mask[:-2, 1:-1] & mask[2:, 1:-1] & mask[1:-1, :-2] & mask[1:-1, 2:]
    return np.pad(inner, 1)


def test_the_arm_follows_an_ik_target_slider(ik_page):
    """Slide the left hand's target inwards: the left arm (the image's right half) moves, the rest stays."""
    page = ik_page.page
    panel = page.locator(IK_PANEL).first
    readout = panel.locator(".skinlab-ik-readout").first
    image, canvas, first, canvas_first = _first_frames(page, panel, "09", "initial IK image")
    before_text = readout.inner_text()
    target_x = panel.locator(".skinlab-ik-target-x .noUi-handle").first
    target_x.scroll_into_view_if_needed()
    for _ in range(40):  # 0.2 towards the body: the hand comes in, the elbow bends
        _step(page, target_x, "ArrowLeft")
    _settle(page)
    text = readout.inner_text()
    assert text != before_text and "reached" in text and "not reached" not in text
    image.scroll_into_view_if_needed()
    moved = _screenshot(image, "09_image_target_moved.png")
    _assert_a_real_frame(moved, "IK image after the target moved")
    changed = _solid(np.any(np.abs(moved[..., :3].astype(int) - first[..., :3].astype(int)) > 40, axis=-1))
    width = changed.shape[1]
    # the camera looks at the humanoid's front, so its left arm is on the image's right
    if changed.mean() <= 0.005:
        pytest.fail("sliding the IK target did not change the image")
    if changed[:, width // 2 :].sum() <= 0.95 * changed.sum():
        pytest.fail(f"the image changed away from the left arm: {changed[:, : width // 2].sum()} pixels on the left")
    canvas_moved = _canvas_after_update(page, canvas, canvas_first, "09_threejs_target_moved.png")
    if _changed_fraction(canvas_first, canvas_moved) <= 0.002:
        pytest.fail("the pythreejs view did not follow the IK target")
    page.screenshot(path=ARTIFACTS / "09_full_page.png", full_page=False)
    assert ik_page.problems == []
