"""Whether every required dependency installs on the common machines, asked of the package index with pip.

For each requirement of ``[project].dependencies`` in ``pyproject.toml`` (and the libraries in
:data:`ALSO` that a requirement needs compiled) and each platform of :data:`PLATFORMS` where its
environment marker holds, this runs::

    pip download --no-deps --only-binary=:all: --platform TAG ... --python-version V --implementation cp REQ

and, for a requirement that has no wheel on some platform, once::

    pip download --no-deps --no-binary=:all: REQ

(an sdist, which installs where a compiler and the library's build needs are at hand). It prints
a Markdown table, one row per requirement, one column per platform: ``wheel X.Y``, ``sdist X.Y``
(no wheel; builds from source), ``NONE`` (not installable there) or ``-`` (its marker leaves it
out there). docs/platforms.md keeps the table of the last run, and tests/test_platforms.py checks
that every ``NONE`` there is left out by a marker in pyproject.toml.

pip runs ``--isolated`` against ``--index-url`` (default PyPI), so that a local mirror or
``find-links`` folder does not answer for the index; ``--cert`` is passed on from ``PIP_CERT``.
The wheels are downloaded into a temporary folder and deleted. Exit status 1 when a requirement
is ``NONE`` on some platform.

Usage::

    python tools/check_platforms.py [--python 3.12] [--index-url URL] [--jobs 3]
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import tomllib
from packaging.markers import default_environment
from packaging.requirements import Requirement

ROOT = Path(__file__).resolve().parents[1]

_GLIBC = [f"manylinux_2_{minor}" for minor in range(28, 16, -1)] + ["manylinux2014"]

PLATFORMS = {
    "Linux x86_64": (
        [f"{tag}_x86_64" for tag in _GLIBC],
        {"sys_platform": "linux", "platform_system": "Linux", "platform_machine": "x86_64", "os_name": "posix"},
    ),
    "Linux aarch64": (
        [f"{tag}_aarch64" for tag in _GLIBC],
        {"sys_platform": "linux", "platform_system": "Linux", "platform_machine": "aarch64", "os_name": "posix"},
    ),
    "macOS arm64": (
        ["macosx_14_0_arm64"],
        {"sys_platform": "darwin", "platform_system": "Darwin", "platform_machine": "arm64", "os_name": "posix"},
    ),
    "macOS x86_64": (
        ["macosx_14_0_x86_64"],
        {"sys_platform": "darwin", "platform_system": "Darwin", "platform_machine": "x86_64", "os_name": "posix"},
    ),
    "Windows x86_64": (
        ["win_amd64"],
        {"sys_platform": "win32", "platform_system": "Windows", "platform_machine": "AMD64", "os_name": "nt"},
    ),
}
"""Platform -> (pip ``--platform`` tags: glibc 2.17 to 2.28 for Linux, macOS 14 and older, 64-bit
Windows; the marker environment of such a machine)."""

ALSO = {"glcontext": "moderngl", "llvmlite": "numba"}
"""Compiled libraries a requirement pulls in, checked as if required: name -> the requirement."""


def requirements(pyproject: Path = ROOT / "pyproject.toml") -> list:
    """The required dependencies, as :class:`packaging.requirements.Requirement`, then :data:`ALSO`."""
    project = tomllib.loads(pyproject.read_text(encoding="utf-8"))["project"]
    return [Requirement(line) for line in project["dependencies"]] + [Requirement(name) for name in ALSO]


def environment(platform: str, python: str = "3.12") -> dict:
    """The marker environment of ``platform`` (a key of :data:`PLATFORMS`) running CPython ``python``."""
    env = dict(default_environment())
    env.update(PLATFORMS[platform][1], python_version=python, python_full_version=f"{python}.0")
    env.update(implementation_name="cpython", platform_python_implementation="CPython")
    return env


def applies(requirement: Requirement, platform: str, python: str = "3.12") -> bool:
    """Whether ``requirement``'s marker holds on ``platform`` (no marker: everywhere)."""
    return requirement.marker is None or requirement.marker.evaluate(environment(platform, python))


def _pip(arguments: list, options) -> str | None:
    """The version pip downloaded with ``arguments``, or None if it found nothing."""
    with tempfile.TemporaryDirectory(prefix="skinlab-platforms-") as folder:
        command = [sys.executable, "-m", "pip", "download", "--isolated", "--no-deps", "--quiet", "--dest", folder]
        command += ["--index-url", options.index_url, *(["--cert", options.cert] if options.cert else []), *arguments]
        result = subprocess.run(command, capture_output=True, text=True, check=False)
        files = os.listdir(folder)
        if result.returncode != 0 or not files:
            return None
        match = re.match(r"[^-]+-([^-]+?)(?:\.tar\.gz|\.zip|-)", files[0])
        return match[1] if match else "?"


def wheel(requirement: Requirement, platform: str, options) -> str | None:
    """``pip download --only-binary=:all:`` of ``requirement`` for ``platform``: the version, or None."""
    tags = [argument for tag in PLATFORMS[platform][0] for argument in ("--platform", tag)]
    spec = f"{requirement.name}{requirement.specifier}"
    arguments = ["--only-binary=:all:", *tags, "--python-version", options.python, "--implementation", "cp", spec]
    return _pip(arguments, options)


def sdist(requirement: Requirement, options) -> str | None:
    """``pip download --no-binary=:all:`` of ``requirement``: the version of its sdist, or None."""
    return _pip(["--no-binary=:all:", f"{requirement.name}{requirement.specifier}"], options)


def table(options) -> tuple:
    """``(markdown, missing)``: the table of every requirement on every platform, and the ``NONE`` cells."""
    found = requirements()
    cells = {}
    with ThreadPoolExecutor(options.jobs) as pool:
        jobs = {
            (r.name, p): pool.submit(wheel, r, p, options) if applies(r, p, options.python) else None
            for r in found
            for p in PLATFORMS
        }
        cells = {key: (job.result() if job else False) for key, job in jobs.items()}
        without = [r for r in found if any(cells[r.name, p] is None for p in PLATFORMS)]
        sdists = dict(zip((r.name for r in without), pool.map(lambda r: sdist(r, options), without)))
    lines = ["| requirement | " + " | ".join(PLATFORMS) + " |", "|---" * (len(PLATFORMS) + 1) + "|"]
    missing = []
    for r in found:
        row = []
        for p in PLATFORMS:
            version = cells[r.name, p]
            if version is False:
                row.append("-")
            elif version:
                row.append(f"wheel {version}")
            elif sdists.get(r.name):
                row.append(f"sdist {sdists[r.name]}")
            else:
                row.append("NONE")
                missing.append((str(r), p))
        lines.append(f"| `{r}` | " + " | ".join(row) + " |")
    return "\n".join(lines), missing


def main(argv=None) -> int:
    """Print the table; exit status 1 if a requirement cannot be installed on some platform."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--python", default="3.12", help="the CPython version to ask wheels for (default 3.12)")
    parser.add_argument("--index-url", default="https://pypi.org/simple", help="the index (default PyPI)")
    parser.add_argument("--cert", default=os.environ.get("PIP_CERT"), help="CA bundle for pip (default $PIP_CERT)")
    parser.add_argument("--jobs", type=int, default=3, help="pip processes at a time (default 3)")
    options = parser.parse_args(argv)
    markdown, missing = table(options)
    print(f"CPython {options.python}, index {options.index_url}\n")
    print(markdown)
    for requirement, platform in missing:
        print(f"NOT INSTALLABLE: {requirement} on {platform}", file=sys.stderr)
    return 1 if missing else 0


if __name__ == "__main__":
    sys.exit(main())
