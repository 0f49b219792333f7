"""Notebook 00, start here: the set-up check and the two warm-up exercises.

:func:`check_setup` reports whether the package, the widgets and the OpenGL renderer work
on this machine; ``check_radians`` and ``check_normalize`` are the first exercise checkers
(how they work: :mod:`skinlab.course._checking`). The notebook's bone-chain figure is
:func:`skinlab.course.bone_chains.chain_2d`.
"""

from __future__ import annotations

import importlib
import math
import platform
from importlib import metadata

import numpy as np

from skinlab._version import __version__
from skinlab.core import quaternion as quat
from skinlab.course._checking import agree, exercise, make_cases, run


def _radians_reference(degrees):
    """Degrees to radians: ``degrees * π / 180``."""
    return degrees * np.pi / 180.0


def _normalize_reference(v):
    """``v / |v|``, the unit vector in the direction of ``v``."""
    return v / np.sqrt(np.sum(v * v))


@exercise(
    "radians",
    "00",
    "convert an angle from degrees to radians",
    _radians_reference,
    forbidden=(np.radians, np.deg2rad, math.radians),
)
def check_radians(radians, n_cases: int = 20, seed: int = 10, verbose: bool = True) -> bool:
    """Check ``radians(degrees) -> float``, the warm-up exercise of the first notebook.

    Parameters
    ----------
    radians : callable
        Your function: an angle in degrees in, the same angle in radians out.
    n_cases, seed, verbose
        As in :func:`check_complex_product`.

    Returns
    -------
    bool
    """
    cases = make_cases(n_cases, seed, [(180.0,), (90.0,), (-45.0,)], lambda rng: (float(rng.uniform(-720, 720)),))

    def upside_down(args, expected, got):
        return "you multiplied by 180/π; radians = degrees · π / 180" if agree(got, args[0] * 180 / np.pi) else None

    return run("radians", radians, cases, _radians_reference, ("degrees",), (upside_down,), verbose)


@exercise(
    "normalize", "00", "scale a vector to length 1", _normalize_reference, forbidden=(np.linalg.norm, quat.normalize)
)
def check_normalize(normalize, n_cases: int = 20, seed: int = 11, verbose: bool = True) -> bool:
    """Check ``normalize(v) -> v / |v|`` for vectors of 2, 3 and 4 components.

    Parameters
    ----------
    normalize : callable
        Your function: a non-zero array of shape (n,) in, the unit vector of shape (n,) out.
    n_cases, seed, verbose
        As in :func:`check_complex_product`.

    Returns
    -------
    bool
    """
    cases = make_cases(
        n_cases,
        seed,
        [(np.array([3.0, 4.0]),), (np.array([0.0, 0.0, 2.0]),)],
        lambda rng: (rng.normal(size=int(rng.integers(2, 5))),),
    )

    def squared(args, expected, got):
        v = args[0]
        return "divide by the length sqrt(v·v), not by v·v" if agree(got, v / (v @ v)) else None

    def by_sum(args, expected, got):
        v = args[0]
        if agree(got, v / np.sum(v)) or agree(got, v / np.sum(np.abs(v))):
            return "the length is sqrt(x² + y² + ...), not the sum of the components"
        return None

    return run("normalize", normalize, cases, _normalize_reference, ("v",), (squared, by_sum), verbose)


def check_setup(verbose: bool = True) -> dict:
    """Report what works on this machine: versions, widgets, and the OpenGL renderer.

    Never raises: a missing piece is reported, so the course's first notebook always runs.

    Parameters
    ----------
    verbose : bool
        Print the report.

    Returns
    -------
    dict
        ``{"skinlab": version, "python": ..., "numpy": ..., "matplotlib": ..., "ipywidgets": ...,
        "rendering": "ok: <GL renderer> <GL version>" or the reason it is unavailable}``, the
        OpenGL part from :func:`skinlab.render.probe.probe`, the context the renderer makes.
    """
    report = {"skinlab": __version__, "python": platform.python_version()}
    for module in ("numpy", "matplotlib", "ipywidgets", "pythreejs", "moderngl"):
        try:
            importlib.import_module(module)
            report[module] = metadata.version(module)
        except Exception as exc:  # report any import failure, keep going
            report[module] = f"missing ({type(exc).__name__}: {exc})"
    report["rendering"] = _rendering_status()
    if verbose:
        for key, value in report.items():
            print(f"{key:>11}: {value}")
    return report


def _rendering_status() -> str:
    try:
        probe = importlib.import_module("skinlab.render.probe")
    except Exception as exc:  # moderngl may be missing or broken: say why
        return f"unavailable: skinlab.render.probe cannot be imported ({type(exc).__name__}: {exc})"
    status = probe.probe()
    if not status["ok"]:
        return f"unavailable: no OpenGL context ({status['error']}). {status['help']}"
    return f"ok: {status['renderer']} {status['version']}".strip()
