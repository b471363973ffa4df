"""Render errors that must be importable before OpenGL is (the window chooses PyOpenGL's platform first)."""

from __future__ import annotations

import re

__all__ = ["GL_NEEDED", "GLUnavailableError", "GLVersionError", "NoDisplayError", "check_gl_version", "gl_version"]

GL_NEEDED = (3, 3)  # the core profile the renderer is written for
HEADLESS_HINT = '"python run_game.py demo --headless --autoplay" plays a song offscreen'


class GLUnavailableError(RuntimeError):
    """No OpenGL 3.3 core context could be made (no display, no EGL, too old a driver)."""


class NoDisplayError(GLUnavailableError):
    """No display to show a window on; the message says why and what works without one."""

    def __init__(self, reason: str):
        self.reason = reason
        super().__init__(f"no display for the game window ({reason}): it needs an X11 or Wayland desktop "
                         f"session (DISPLAY or WAYLAND_DISPLAY); without one, {HEADLESS_HINT}")


class GLVersionError(GLUnavailableError):
    """The driver's OpenGL is older than the renderer needs; the message names both versions."""

    def __init__(self, found: str, renderer: str = ""):
        self.found = found
        parsed = gl_version(found)
        kind = "OpenGL ES" if found.startswith("OpenGL ES") else "OpenGL"
        shown = f"{kind} {parsed[0]}.{parsed[1]}" if parsed else "an OpenGL of no known version"
        where = ", ".join(part for part in (repr(found), renderer) if part)
        needed = ".".join(map(str, GL_NEEDED))
        super().__init__(f"OpenGL {needed} core is needed, but the graphics driver offers {shown} ({where}): "
                         f"update the graphics driver (Mesa 17 or newer, or the GPU vendor's)")


def gl_version(text: str) -> tuple[int, int] | None:
    """(major, minor) of a ``GL_VERSION`` string ("4.5 (Core Profile) Mesa 22.3.6", "OpenGL ES 3.2 ..."), else
    None."""
    found = re.search(r"(\d+)\.(\d+)", text)
    return (int(found[1]), int(found[2])) if found else None


def check_gl_version(text: str, renderer: str = "") -> None:
    """Raise GLVersionError unless ``text`` names desktop OpenGL 3.3 or newer."""
    parsed = gl_version(text)
    if parsed is None or parsed < GL_NEEDED or text.startswith("OpenGL ES"):
        raise GLVersionError(text, renderer)
