"""Render errors that must be importable before OpenGL is (the window chooses PyOpenGL's platform first)."""

from __future__ import annotations

__all__ = ["GLUnavailableError"]


class GLUnavailableError(RuntimeError):
    """No OpenGL 3.3 core context could be made (no display, no EGL, too old a driver)."""
