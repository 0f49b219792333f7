"""The one OpenGL probe: the context every :class:`~skinlab.render.renderer.Renderer` makes.

:func:`create_context` is how the renderer gets its context; :func:`probe` makes the same one
and describes it, for ``skinlab doctor`` and the course's setup check, so neither can report
OpenGL as working where the renderer would fail.
"""

from __future__ import annotations

import sys

__all__ = ["GL_INSTALL_HINT", "REQUIRED_GL_VERSION", "create_context", "probe"]

REQUIRED_GL_VERSION = 330
"""The OpenGL version the shaders need (``#version 330 core``), as moderngl's ``require``."""

GL_INSTALL_HINT = (
    "On Debian/Ubuntu install the OpenGL libraries (Mesa works without a GPU): "
    "sudo apt-get install libegl1 libgl1 libegl-mesa0 libgl1-mesa-dri"
)
"""What to install when no OpenGL context can be made (written here only)."""


def _backend(backend: str | None) -> str | None:
    if backend is None and sys.platform.startswith("linux"):
        return "egl"
    return backend


def create_context(backend: str | None = None):
    """A standalone OpenGL 3.3 core context, as the renderer uses (call on the thread that will use it).

    Parameters
    ----------
    backend : str, optional
        moderngl standalone backend; default ``"egl"`` on Linux (no display needed), the
        platform default elsewhere.

    Returns
    -------
    moderngl.Context

    Raises
    ------
    RuntimeError
        moderngl is missing or no context of version :data:`REQUIRED_GL_VERSION` can be
        made; the message ends with :data:`GL_INSTALL_HINT`.
    """
    backend = _backend(backend)
    kwargs = {"require": REQUIRED_GL_VERSION}
    if backend is not None:
        kwargs["backend"] = backend
    try:
        import moderngl

        return moderngl.create_standalone_context(**kwargs)
    except Exception as exc:
        version = f"{REQUIRED_GL_VERSION // 100}.{REQUIRED_GL_VERSION % 100 // 10}"
        raise RuntimeError(
            f"skinlab could not create an OpenGL {version} context (backend {backend or 'default'!r}): "
            f"{type(exc).__name__}: {exc}. {GL_INSTALL_HINT}"
        ) from exc


def probe(backend: str | None = None) -> dict:
    """Try to create the renderer's OpenGL context (:func:`create_context`) and describe it.

    Parameters
    ----------
    backend : str, optional
        As in :func:`create_context`.

    Returns
    -------
    dict
        ``{"ok": True, "vendor", "renderer", "version", "max_samples"}`` (the GL strings and
        the most MSAA samples), or ``{"ok": False, "error": the failure, "help": GL_INSTALL_HINT}``.
    """
    try:
        ctx = create_context(backend)
    except RuntimeError as exc:
        cause = exc.__cause__ or exc
        return {"ok": False, "error": f"{type(cause).__name__}: {cause}", "help": GL_INSTALL_HINT}
    try:
        return {
            "ok": True,
            "vendor": ctx.info["GL_VENDOR"],
            "renderer": ctx.info["GL_RENDERER"],
            "version": ctx.info["GL_VERSION"],
            "max_samples": ctx.max_samples,
        }
    finally:
        ctx.release()
