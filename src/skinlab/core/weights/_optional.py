"""The optional libraries core loads on first use: those of the weight methods that follow the
body, and trimesh for :meth:`skinlab.Mesh.to_trimesh`."""

from __future__ import annotations

import importlib

OPTIONAL_PACKAGES = {"embreex": "embreex", "robust_laplacian": "robust-laplacian", "trimesh": "trimesh"}
"""Module name -> the pip package that installs it."""


def optional_module(name: str, user: str):
    """Import the optional module ``name`` for ``user``, or say how to install it.

    Parameters
    ----------
    name : str
        A module of a key of :data:`OPTIONAL_PACKAGES`, e.g. ``"embreex.rtcore_scene"``.
    user : str
        What needs it, named in the error, e.g. ``'bind(method="heat")'``.

    Returns
    -------
    module

    Raises
    ------
    ImportError
        The module is not installed; the message names ``user`` and the pip package.
    """
    try:
        return importlib.import_module(name)
    except ImportError as error:
        package = OPTIONAL_PACKAGES[name.split(".")[0]]
        raise ImportError(f"{user} needs the {package} package: pip install {package}") from error
