"""``skinlab doctor``: what a user needs to know when something does not work."""

from __future__ import annotations

import argparse
import importlib.metadata
import json
import platform
import sys
from pathlib import Path

__all__ = ["report", "gl_info", "widget_extensions", "optional_parts", "failures", "add_parser", "run"]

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
_REQUIRED = ("numpy", "scipy", "matplotlib", "moderngl", "pillow", "ipywidgets", "pythreejs")
"""The packages of :data:`_PACKAGES` without which skinlab cannot work: a missing one is a failure."""
_OPTIONAL = {"embreex": "embreex", "robust_laplacian": "robust-laplacian", "DracoPy": "DracoPy", "numba": "numba"}
"""Optional module -> its pip package, for :func:`optional_parts`."""
_OPTIONAL_USERS = {
    "DracoPy": "Draco-compressed glTF files (pip install skinlab[draco])",
    "numba": "compiled forward kinematics and skinning (without it numpy's, about a third as fast)",
}
_EXTENSIONS = {"@jupyter-widgets/jupyterlab-manager": "ipywidgets", "jupyter-threejs": "pythreejs"}


def _version(name: str) -> str:
    if name == "skinlab":  # the code running, whatever the installed metadata says
        from skinlab._version import __version__

        return __version__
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


def optional_parts() -> dict:
    """Which optional parts are here, and what needs each.

    Returns
    -------
    dict
        Part -> ``(present, text)``: embreex, robust-laplacian (the weight methods whose
        ``requires`` name them, :data:`skinlab.core.weights.WEIGHT_METHODS`), DracoPy (Draco
        glTF files), numba (the compiled frame loop) with their versions, and ``MP4 encoder``
        (:func:`skinlab.render.media.encoder_status`).
    """
    import importlib.util

    from skinlab.core.weights import WEIGHT_METHODS
    from skinlab.render.media import encoder_status, mp4_encoder

    parts = {}
    for module, package in _OPTIONAL.items():
        methods = [f'bind(method="{m.name}")' for m in WEIGHT_METHODS.values() if module in m.requires]
        users = _OPTIONAL_USERS.get(module) or ", ".join(methods) or "nothing"
        present = importlib.util.find_spec(module) is not None
        state = _version(package) if present else "not installed"
        parts[package] = (present, f"{state}: for {users}")
    parts["MP4 encoder"] = (mp4_encoder() is not None, encoder_status())
    return parts


def failures(gl: dict, versions: dict) -> list:
    """What fails: OpenGL (``gl``, :func:`gl_info`) and the required packages missing from ``versions``."""
    found = [] if gl["ok"] else [f"OpenGL: {gl['error']}"]
    return found + [f"{name} is not installed" for name in _REQUIRED if versions[name] == "not installed"]


def _report(gl: dict, versions: dict) -> str:
    lines = ["skinlab doctor", "", f"python      {sys.version.split()[0]} ({platform.platform()})"]
    lines += [f"{name:<11} {version}" for name, version in versions.items()]
    lines.append("")
    if gl["ok"]:
        lines.append(f"OpenGL      ok: {gl['renderer']} | {gl['version']}")
    else:
        lines += [f"OpenGL      FAILED: {gl['error']}", f"            fix: {gl['help']}"]
    lines.append("")
    for name, (present, text) in optional_parts().items():
        lines.append(f"optional    {name}: {'present' if present else 'absent'}, {text}")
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
    problems = failures(gl, versions)
    lines += ["", f"FAILED: {'; '.join(problems)}" if problems else "All required parts work."]
    return "\n".join(lines)


def report() -> str:
    """The full doctor report as text, ending with what failed (or that nothing did)."""
    return _report(gl_info(), {name: _version(name) for name in _PACKAGES})


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``doctor`` with ``subparsers``; return its parser."""
    return subparsers.add_parser(
        "doctor",
        help="check the installation (versions, OpenGL, optional parts, widget extensions)",
        description="Print versions, the OpenGL renderer, the optional parts (embreex, robust-laplacian, the MP4 "
        "encoder, DracoPy) and the widget extensions' state. Exit status 1 when OpenGL or a required package fails.",
    )


def run(args) -> int:
    """Print the report; exit status 1 when OpenGL or a required package fails (:func:`failures`)."""
    gl, versions = gl_info(), {name: _version(name) for name in _PACKAGES}
    print(_report(gl, versions))
    return 1 if failures(gl, versions) else 0
