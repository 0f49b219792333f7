"""``skinlab doctor``: what a user needs to know when something does not work."""

from __future__ import annotations

import argparse
import importlib.metadata
import json
import platform
import sys
from pathlib import Path

__all__ = ["report", "gl_info", "widget_extensions", "add_parser", "run"]

_PACKAGES = (
    "skinlab",
    "numpy",
    "scipy",
    "matplotlib",
    "moderngl",
    "glcontext",
    "pillow",
    "ipywidgets",
    "pythreejs",
    "jupyterlab",
    "ipykernel",
)
_EXTENSIONS = {"@jupyter-widgets/jupyterlab-manager": "ipywidgets", "jupyter-threejs": "pythreejs"}


def _version(name: str) -> str:
    try:
        return importlib.metadata.version(name)
    except importlib.metadata.PackageNotFoundError:
        return "not installed"


def gl_info() -> dict:
    """Create the renderer's own OpenGL context (:func:`skinlab.render.probe.probe`) and describe it.

    Returns
    -------
    dict
        ``ok`` (bool) and either ``renderer``, ``version``, ``vendor`` (and ``max_samples``)
        or ``error`` and ``help`` (:data:`skinlab.render.probe.GL_INSTALL_HINT`). The context is
        made exactly as :class:`~skinlab.Renderer` makes it, with OpenGL 3.3 required, so
        ``ok`` means a renderer can be created.
    """
    from skinlab.render.probe import probe

    return probe()


def widget_extensions() -> dict:
    """Whether the JupyterLab extensions the widgets need are installed and enabled.

    Returns
    -------
    dict
        Extension name -> ``"enabled"``, ``"disabled"`` or ``"missing"``.
    """
    try:
        from jupyter_core.paths import jupyter_config_path, jupyter_path
    except ImportError:
        return {name: "missing" for name in _EXTENSIONS}
    disabled = set()
    for folder in jupyter_config_path():
        config = Path(folder) / "labconfig" / "page_config.json"
        if config.is_file():
            try:
                entries = json.loads(config.read_text()).get("disabledExtensions", {})
            except (OSError, ValueError):
                continue
            disabled |= {k for k, v in entries.items() if v} if isinstance(entries, dict) else set(entries)
    status = {}
    for name in _EXTENSIONS:
        present = any((Path(folder) / "labextensions" / name / "package.json").is_file() for folder in jupyter_path())
        status[name] = "missing" if not present else ("disabled" if name in disabled else "enabled")
    return status


def report() -> str:
    """The full doctor report as text."""
    lines = ["skinlab doctor", "", f"python      {sys.version.split()[0]} ({platform.platform()})"]
    lines += [f"{name:<11} {_version(name)}" for name in _PACKAGES]
    lines.append("")
    gl = gl_info()
    if gl["ok"]:
        lines.append(f"OpenGL      ok: {gl['renderer']} | {gl['version']}")
    else:
        lines += [f"OpenGL      FAILED: {gl['error']}", f"            fix: {gl['help']}"]
    lines.append("")
    for name, state in widget_extensions().items():
        advice = ""
        if state == "missing":
            advice = f"  (pip install {_EXTENSIONS[name]} in the environment that runs JupyterLab)"
        elif state == "disabled":
            advice = f"  (jupyter labextension enable {name})"
        lines.append(f"extension   {name}: {state}{advice}")
    lines += [
        "",
        "Black frames in widgets: skinlab renders on its own GL thread; update skinlab if you see them.",
        "Widgets not showing: restart JupyterLab after installing, and check the extensions above.",
    ]
    return "\n".join(lines)


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``doctor`` with ``subparsers``; return its parser."""
    return subparsers.add_parser(
        "doctor",
        help="check the installation (versions, OpenGL, widget extensions)",
        description="Print versions, the OpenGL renderer and the widget extensions' state.",
    )


def run(args) -> int:
    """Print :func:`report`."""
    print(report())
    return 0
