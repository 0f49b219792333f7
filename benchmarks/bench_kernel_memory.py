"""Peak memory of the kernel of every course notebook: what one student's server needs.

Each notebook runs in a fresh ``python3`` kernel (the notebook tests' client, from notebooks/,
with ``MPLBACKEND=Agg``), solutions included, as a student runs it top to bottom. A last cell,
appended here, reads the kernel's own high-water mark: ``VmHWM`` of ``/proc/self/status``
(Linux), the peak resident set, and ``ru_maxrss`` of ``resource.getrusage`` for the kernel and
for its finished children (ffmpeg, compilers). The table prints one row per notebook in MiB and
the verdict on the target: the heaviest kernel under :data:`TARGET_MIB` (issue 22), so that
docs/teaching.md can size a JupyterHub's per-user memory limit from it.

The kernels run one after another (a second one at the same time would not change a kernel's
own peak, but would slow the shared machine). Not part of the test suite: ``make bench`` runs it.

Run: ``.venv/bin/python benchmarks/bench_kernel_memory.py [NOTEBOOK ...]`` (default every notebook).
"""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = ROOT / "notebooks"
TARGET_MIB = 1024.0
"""The heaviest notebook's kernel may peak at this many MiB (1 GiB)."""
CELL_TIMEOUT = 600

sys.path.insert(0, str(Path(__file__).parent))
sys.path.insert(0, str(ROOT / "tests"))
from _timing import verdict  # noqa: E402
from notebook_client import SlicedPollingClient  # noqa: E402

PROBE = """\
import json as _json, resource as _resource
_status = {}
try:
    with open("/proc/self/status") as _file:
        _status = dict(line.split(":", 1) for line in _file if ":" in line)
except OSError:
    pass
_scale = 1 if __import__("sys").platform != "darwin" else 1 / 1024
print(_json.dumps({
    "vmhwm_kib": int(_status["VmHWM"].split()[0]) if "VmHWM" in _status else None,
    "maxrss_kib": _resource.getrusage(_resource.RUSAGE_SELF).ru_maxrss * _scale,
    "children_maxrss_kib": _resource.getrusage(_resource.RUSAGE_CHILDREN).ru_maxrss * _scale,
}))
"""
"""The probe cell: the kernel's peaks in KiB (``ru_maxrss`` is KiB on Linux, bytes on macOS)."""


def peaks(path: Path) -> tuple[dict, float]:
    """Run notebook ``path`` in a fresh kernel, then the probe: its peaks in KiB and the wall seconds."""
    notebook = nbformat.read(path, as_version=4)
    notebook.cells.append(new_code_cell(PROBE))
    client = SlicedPollingClient(
        notebook, timeout=CELL_TIMEOUT, kernel_name="python3", resources={"metadata": {"path": str(NOTEBOOKS)}}
    )
    started = time.perf_counter()
    client.execute()
    seconds = time.perf_counter() - started
    text = "".join(o.get("text", "") for o in notebook.cells[-1].outputs if o.output_type == "stream")
    return json.loads(text.strip().splitlines()[-1]), seconds


def main(names: list[str]) -> None:
    """Print the table of peaks and the verdict on :data:`TARGET_MIB`."""
    os.environ["MPLBACKEND"] = "Agg"
    paths = [NOTEBOOKS / f"{name}.ipynb" for name in names] if names else sorted(NOTEBOOKS.glob("*.ipynb"))
    print(f"peak kernel memory per notebook (MiB; a fresh kernel each, solutions run; target < {TARGET_MIB:.0f}):")
    print(f"  {'notebook':28} {'VmHWM':>8} {'maxrss':>8} {'children':>9} {'run s':>7}")
    heaviest = 0.0
    for path in paths:
        measured, seconds = peaks(path)
        kernel = (measured["vmhwm_kib"] or measured["maxrss_kib"]) / 1024
        heaviest = max(heaviest, kernel)
        vmhwm = "n/a" if measured["vmhwm_kib"] is None else f"{measured['vmhwm_kib'] / 1024:.0f}"
        print(
            f"  {path.stem:28} {vmhwm:>8} {measured['maxrss_kib'] / 1024:8.0f}"
            f" {measured['children_maxrss_kib'] / 1024:9.0f} {seconds:7.1f}",
            flush=True,
        )
    print(f"heaviest kernel: {heaviest:.0f} MiB, target < {TARGET_MIB:.0f} MiB: {verdict(heaviest, TARGET_MIB)}")


if __name__ == "__main__":
    main(sys.argv[1:])
