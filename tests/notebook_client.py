"""The suite's notebook client, its one execution of each course notebook, and notebook slicing.

Shared by tests/test_notebooks.py (which executes the course), tests/test_book.py (which builds
the book from those executions), tests/test_browser.py (which runs only the cells its checks
need: :func:`needed_cells`), tests/test_assignments.py (:func:`cell_names`) and the Binder check.

It also runs as a script inside another environment:
``python tests/notebook_client.py NOTEBOOK OUTPUT`` executes NOTEBOOK and writes OUTPUT.
"""

import ast
import copy
import os
import subprocess
import symtable
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from queue import Empty

import nbformat
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK_DIR = ROOT / "notebooks"
NOTEBOOKS = sorted(NOTEBOOK_DIR.glob("*.ipynb"))
CELL_TIMEOUT = 300
"""A cell running longer than this has hung; speed itself is measured by benchmarks/, not here."""


class SlicedPollingClient(NotebookClient):
    """nbclient that polls the shell channel in 1 s slices.

    With ipykernel 7, a reply that has already arrived is sometimes only returned when the
    whole per-cell timeout expires (jupyter/nbclient#312, PR #311), which stalled a notebook
    with widgets for exactly 300 s. Re-polling in short slices up to the same deadline sees it.
    """

    async def async_start_new_kernel_client(self):
        client = await super().async_start_new_kernel_client()
        channel = client.shell_channel
        get_msg = channel.get_msg

        async def sliced_get_msg(timeout=None):
            deadline = None if timeout is None else time.monotonic() + timeout
            while True:
                remaining = 1.0 if deadline is None else min(1.0, max(0.0, deadline - time.monotonic()))
                try:
                    return await get_msg(timeout=remaining)
                except Empty:
                    if deadline is not None and time.monotonic() >= deadline:
                        raise

        channel.get_msg = sliced_get_msg
        return client


def main(notebook: str, output: str, timeout: str = "600") -> None:
    """Execute ``notebook`` in its own folder with the ``python3`` kernel and save ``output``.

    The last line printed is the processor seconds of this process and its finished kernel.
    """
    nb = nbformat.read(notebook, as_version=4)
    SlicedPollingClient(
        nb, timeout=float(timeout), kernel_name="python3", resources={"metadata": {"path": str(Path(notebook).parent)}}
    ).execute()
    nbformat.write(nb, output)
    times = os.times()
    print(f"cpu {times.user + times.system + times.children_user + times.children_system:.2f}")


# ------------------------------------------------------------ one execution per session
class Execution:
    """One run of a course notebook: ``notebook`` (executed, or None when a cell failed),
    ``seconds`` of wall time, ``cpu`` seconds (client and kernel), ``started`` (``time.time()``),
    and ``error`` (the failure's text)."""

    def __init__(self, notebook, seconds: float, cpu: float, started: float, error: str = ""):
        self.notebook, self.seconds, self.cpu, self.started, self.error = notebook, seconds, cpu, started, error


_POOL: ThreadPoolExecutor | None = None
_RUNS: dict = {}
_FOLDER: Path | None = None


def _execute(path: Path) -> Execution:
    """Run ``path`` in a process of its own (this file as a script), from notebooks/, with MPLBACKEND=Agg."""
    output = _FOLDER / path.name
    env = dict(os.environ, MPLBACKEND="Agg")
    command = [sys.executable, __file__, str(path), str(output), str(CELL_TIMEOUT)]
    started = time.time()
    done = subprocess.run(command, cwd=NOTEBOOK_DIR, env=env, capture_output=True, text=True)
    seconds = time.time() - started
    if done.returncode:
        return Execution(None, seconds, float("nan"), started, done.stderr[-6000:])
    cpu = float(done.stdout.split()[-1])
    notebook = nbformat.read(output, as_version=4)
    (_FOLDER / f"{path.stem}.timing.txt").write_text(_timing(path, notebook, seconds, cpu))
    return Execution(notebook, seconds, cpu, started)


def _timing(path: Path, nb, seconds: float, cpu: float) -> str:
    """The run's wall time and its slowest cells (from nbclient's recorded timestamps)."""
    from datetime import datetime

    rows = []
    for index, cell in enumerate(nb.cells):
        stamps = cell.get("metadata", {}).get("execution", {})
        if "iopub.status.busy" in stamps and "iopub.status.idle" in stamps:
            busy, idle = (
                datetime.fromisoformat(stamps[k].replace("Z", "+00:00"))
                for k in ("iopub.status.busy", "iopub.status.idle")
            )
            rows.append(((idle - busy).total_seconds(), index, cell.source.splitlines()[0][:60] if cell.source else ""))
    busy = sum(r[0] for r in rows)
    lines = [f"{path.name}: {seconds:.1f} s in all, {cpu:.1f} s of CPU (client and kernel), cells busy {busy:.1f} s"]
    lines += [f"{t:8.2f} s  cell {i}: {first}" for t, i, first in sorted(rows, reverse=True)[:8]]
    return "\n".join(lines) + "\n"


def start(folder: Path, workers: int = 2) -> None:
    """Start executing every course notebook, ``workers`` at a time, writing the copies to ``folder``.

    Each notebook is executed once per session; :func:`execution` waits for its run. Starting
    early lets the runs overlap the tests that need no notebook (two cores, one pytest process).
    """
    global _POOL, _FOLDER
    if _POOL is not None:
        return
    _FOLDER = folder
    _POOL = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="notebook")
    for path in NOTEBOOKS:
        _RUNS[path] = _POOL.submit(_execute, path)


def execution(path: Path) -> Execution:
    """The session's one run of the course notebook ``path`` (started by :func:`start`)."""
    if _POOL is None:
        raise RuntimeError("notebook_client.start() was not called: request the `executed` fixture")
    return _RUNS[path].result()


def stop() -> None:
    """Cancel the runs not started yet and wait for the others."""
    global _POOL
    if _POOL is not None:
        _POOL.shutdown(wait=True, cancel_futures=True)
        _POOL = None


# ------------------------------------------------------------------- slicing
def python_source(source: str) -> str:
    """A cell's source as plain Python (IPython's ``%magic`` lines turned into calls)."""
    from IPython.core.inputtransformer2 import TransformerManager

    return TransformerManager().transform_cell(source)


def cell_names(source: str) -> tuple[set[str], set[str]]:
    """The top-level names a code cell binds or changes, and those it reads.

    Parameters
    ----------
    source : str
        The cell's source (IPython magics allowed).

    Returns
    -------
    binds, reads : set of str
        ``binds``: names assigned, imported, defined or declared ``global`` and assigned, and the
        base names of attribute or item assignments (``mesh.x = ...`` changes ``mesh``);
        ``reads``: names read at the top level or as globals from inside functions, classes and
        comprehensions. Changes through method calls are not seen.
    """
    python = python_source(source)
    table = symtable.symtable(python, "<cell>", "exec")
    binds = {s.get_name() for s in table.get_symbols() if s.is_assigned() or s.is_imported()}
    reads = {s.get_name() for s in table.get_symbols() if s.is_referenced()}
    scopes = list(table.get_children())
    while scopes:
        scope = scopes.pop()
        for symbol in scope.get_symbols():
            if symbol.is_global() and symbol.is_referenced():
                reads.add(symbol.get_name())
            if symbol.is_declared_global() and symbol.is_assigned():
                binds.add(symbol.get_name())
        scopes += scope.get_children()
    for node in ast.walk(ast.parse(python)):
        if isinstance(node, (ast.Attribute, ast.Subscript)) and not isinstance(node.ctx, ast.Load):
            base = node
            while isinstance(base, (ast.Attribute, ast.Subscript)):
                base = base.value
            if isinstance(base, ast.Name):
                binds.add(base.id)
    return binds, reads


def needed_cells(notebook, wanted):
    """A copy of ``notebook`` without the code cells that the ``wanted`` cells do not need.

    A code cell is kept when ``wanted(cell)`` is true, or when it binds or changes a name that a
    later kept cell reads (:func:`cell_names`), transitively; markdown cells are kept.

    Parameters
    ----------
    notebook : nbformat.NotebookNode
        The notebook (left unchanged).
    wanted : callable
        ``wanted(cell) -> bool`` for each code cell.

    Returns
    -------
    nbformat.NotebookNode
        The copy, its cells in their order.
    """
    kept, needed = [], set()
    for cell in reversed(notebook.cells):
        if cell.cell_type == "code":
            binds, reads = cell_names(cell.source)
            if not (wanted(cell) or binds & needed):
                continue
            needed |= reads
        kept.append(cell)
    sliced = copy.deepcopy(notebook)
    sliced.cells = copy.deepcopy(kept[::-1])
    return sliced


if __name__ == "__main__":
    main(*sys.argv[1:])
