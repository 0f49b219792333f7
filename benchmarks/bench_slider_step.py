"""The kernel's share of one slider step on notebook 04's panel (issue 13), stage by stage.

Run: ``make bench`` or ``.venv/bin/python benchmarks/bench_slider_step.py``.

The browser test (``tests/test_browser.py``) measures a whole step, key press to new image,
beside its floor: an :class:`~skinlab.ui.EchoPanel` whose slider swaps two cached images. What
a panel's step takes beyond the floor is spent here, in the kernel, without a browser: this
script times notebook 04's :class:`~skinlab.ui.BindingPanel` (the 12,000-vertex humanoid,
480 x 400, bones shown) stage by stage, from the slider's new value to the ``Image`` value
set, and the same for the echo, interleaved in one loop so that both see the same load.

Stages (``docs/architecture.md``, "One slider step"): the snapshot of the widget values on the
callback thread, forward kinematics, the frame request (bone uniforms, overlay geometry,
lights) on the worker thread, the GL thread's draw and read back (no MSAA while a slider
moves), the JPEG encoding; then the whole step through the worker as the browser sees it.

Wall times grow with the machine's load (other processes take the cores); the CPU time the
process spends on a step (all its threads: the worker, the GL thread, llvmpipe's rasterizer
threads) does not, so it is printed beside them, with the stages' shares of the step.
"""

from __future__ import annotations

import os
import resource
import statistics
import threading
import time

from skinlab import models
from skinlab.render.renderer import Renderer
from skinlab.ui import BindingPanel, CameraControls, EchoPanel
from skinlab.ui.panels import encode_frame

STEPS = 40


def _cpu_seconds() -> float:
    """CPU time of this process so far, all threads, user and system."""
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def _until_shown(image, move, cpu: list) -> float:
    """ms from ``move()`` (a slider's new value) until ``image.value`` is set; appends the
    process's CPU ms in that time to ``cpu``."""
    shown = threading.Event()

    def seen(_change):
        shown.set()

    image.observe(seen, names="value")
    start, start_cpu = time.perf_counter(), _cpu_seconds()
    move()
    if not shown.wait(10):
        raise RuntimeError("no new image within 10 s")
    elapsed = (time.perf_counter() - start) * 1e3
    cpu.append((_cpu_seconds() - start_cpu) * 1e3)
    image.unobserve(seen, names="value")
    return elapsed


def main() -> None:
    mesh, skeleton = models.humanoid(12000)
    panel = BindingPanel(
        mesh,
        skeleton,
        bones=["shin_l", "thigh_l", "forearm_l", "upper_arm_l", "spine"],
        camera=CameraControls(azimuth=45.0),
    )
    panel.controls.set_angles("shin_l", bend_x=-45.0)
    if not panel.wait(30):
        raise RuntimeError("the panel did not draw within 30 s")
    echo = EchoPanel(panel, "thigh_l")
    renderer = panel.quick_renderer
    stages: dict[str, list] = {}
    cpu: dict[str, list] = {"echo": [], "panel": []}

    def timed(name, function, *args):
        start = time.perf_counter()
        result = function(*args)
        stages.setdefault(name, []).append((time.perf_counter() - start) * 1e3)
        return result

    joint, echoed = panel.controls.sliders["shin_l"]["bend_x"], echo.controls.sliders["thigh_l"]["bend_x"]
    for k in range(STEPS):
        step = 1.0 if k < STEPS // 2 else -1.0
        timed(
            "floor: step through the echo's worker",
            _until_shown,
            echo.image,
            lambda: setattr(echoed, "value", k + 1.0),
            cpu["echo"],
        )
        time.sleep(0.05)
        timed(
            "step through the panel's worker",
            _until_shown,
            panel.image,
            lambda: setattr(joint, "value", joint.value + step),
            cpu["panel"],
        )
        if not panel.wait(10):
            raise RuntimeError("the panel did not finish its step within 10 s")
        panel.controls._quiet += 1  # one bone moved, as in a step, without drawing it
        joint.value = joint.value + step
        panel.controls._quiet -= 1
        state = timed("1 snapshot of the widget values", panel._state)
        binding = panel.binding_for(state)
        pose = timed("2 forward kinematics", panel.controls.pose_for, state["rotations"])
        frame = timed(
            "3-5 frame request, GL draw, read back",
            Renderer.render,
            renderer,
            binding,
            pose,
            state["camera"],
            state["color"],
            state["wireframe"],
            state["show_bones"],
        )
        timed("  of which: no mesh (bones only)", Renderer.render, renderer, pose, None, state["camera"])
        timed("6 JPEG encoding", encode_frame, frame, "jpeg")
    load = os.getloadavg()
    print(
        f"one slider step of notebook 04's panel in the kernel, {STEPS} steps, median (quartiles) in ms; "
        f"load average {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} on {os.cpu_count()} cores"
    )
    floor = statistics.median(stages["floor: step through the echo's worker"])
    for name, times in stages.items():
        q1, median, q3 = statistics.quantiles(times, n=4)
        print(f"  {name:<42} {median:6.1f}  ({q1:.1f}-{q3:.1f})")
    whole = statistics.median(stages["step through the panel's worker"])
    print(f"  the panel's step beyond the floor: {whole - floor:.1f} ms")
    panel_cpu, echo_cpu = (statistics.median(cpu[k]) for k in ("panel", "echo"))
    print(f"  CPU time of the process per step: the panel's {panel_cpu:.1f} ms, the echo's {echo_cpu:.1f} ms")
    print("as shares of the panel's step: ", end="")
    parts = [name for name in stages if name[0].isdigit()]
    print(", ".join(f"{name.split()[0]} {statistics.median(stages[name]) / whole:.2f}" for name in parts), end="")
    print(f"; their sum {sum(statistics.median(stages[n]) for n in parts) / whole:.2f}, the floor {floor / whole:.2f}")
    echo.close()
    panel.close()


if __name__ == "__main__":
    main()
