"""Which display the window opens on and whether OpenGL 3.3 core runs there, found out before the window is made.

SDL picks its video driver when its video starts: x11, wayland, kmsdrm, ... and, when none of them can open a
display, its ``offscreen`` driver, which shows nothing. Each driver makes its OpenGL contexts through one API
(GLX on X11, EGL on Wayland, KMS/DRM and offscreen), and PyOpenGL must talk that same one: it picks its
platform once, when OpenGL is first imported, from the environment alone (``WAYLAND_DISPLAY`` set means EGL,
even where SDL took X11 through XWayland; neither set means GLX, even on the offscreen driver), and with the
wrong one every GL call that asks for the current context fails ("Attempt to retrieve context when no valid
context"). So the platform is chosen here, from the driver SDL took, before anything imports OpenGL.

The C libraries' chatter while the display starts (libwayland's XDG_RUNTIME_DIR line, Mesa's warnings) is
kept off the console (``game.quiet``); what went wrong is said in one line by the errors of
``game.render.errors``.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Mapping
from dataclasses import dataclass

import pygame

from game.quiet import c_stderr_kept
from game.render.errors import GLUnavailableError, NoDisplayError, check_gl_version

__all__ = ["DisplayCheck", "check_display", "current_gl", "gl_platform", "open_gl_surface",
           "prepare_headless_environment", "start_video", "use_gl_platform"]

# SDL video driver -> the PyOpenGL platform of its contexts (a driver not named: PyOpenGL's own choice is right,
# e.g. WGL on Windows, CGL on macOS)
GL_PLATFORMS = {"x11": "glx", "wayland": "egl", "offscreen": "egl", "kmsdrm": "egl"}
FORCE_EGL_HINTS = ("SDL_VIDEO_X11_FORCE_EGL", "SDL_VIDEO_FORCE_EGL")  # SDL hints that make X11 use EGL
NO_WINDOW_DRIVERS = frozenset({"offscreen", "dummy"})  # they show nothing
NO_GL_DRIVERS = frozenset({"dummy"})  # it makes no OpenGL context at all


@dataclass(frozen=True)
class DisplayCheck:
    """What the check found: SDL's driver, PyOpenGL's platform, and the probe context's GL strings."""

    driver: str
    platform: str | None
    version: str
    renderer: str


def gl_platform(driver: str, env: Mapping[str, str]) -> str | None:
    """The PyOpenGL platform that talks to the contexts SDL's ``driver`` makes (None: leave PyOpenGL's)."""
    if driver == "x11" and any(env.get(hint, "").strip().lower() in ("1", "true") for hint in FORCE_EGL_HINTS):
        return "egl"
    return GL_PLATFORMS.get(driver)


def use_gl_platform(driver: str) -> str | None:
    """Make PyOpenGL talk the API of SDL's ``driver``: set ``PYOPENGL_PLATFORM`` before OpenGL's first import,
    or check the platform it already loaded (GLUnavailableError naming both when they differ)."""
    wanted = gl_platform(driver, os.environ)
    if wanted is None:
        return None
    loaded_module = sys.modules.get("OpenGL.platform")
    if loaded_module is None:
        os.environ["PYOPENGL_PLATFORM"] = wanted
        return wanted
    loaded = type(getattr(loaded_module, "PLATFORM", None)).__name__
    if wanted.upper() not in loaded.upper():
        raise GLUnavailableError(
            f"SDL's {driver} video driver makes {wanted.upper()} contexts, but OpenGL was already imported with "
            f"{loaded}; set PYOPENGL_PLATFORM={wanted} before anything imports OpenGL (e.g. in the environment)")
    return wanted


def prepare_headless_environment() -> None:
    """Select SDL's offscreen driver and PyOpenGL's EGL platform, or fail if OpenGL chose another one."""
    os.environ["SDL_VIDEODRIVER"] = "offscreen"
    use_gl_platform("offscreen")


def _requested(env: Mapping[str, str]) -> list[str]:
    return [name.strip().lower() for name in env.get("SDL_VIDEODRIVER", "").split(",") if name.strip()]


def no_display_reason(env: Mapping[str, str], error: str = "") -> str:
    """Why no window can be shown, from the environment SDL looked at (and SDL's error, if it gave one)."""
    if _requested(env):
        return f"SDL_VIDEODRIVER={env['SDL_VIDEODRIVER']}: {error or 'that driver shows no OpenGL window'}"
    x11, wayland = env.get("DISPLAY", ""), env.get("WAYLAND_DISPLAY", "")
    if not x11 and not wayland:
        return "DISPLAY and WAYLAND_DISPLAY are unset"
    tried = [f"X display {x11!r} cannot be opened"] if x11 else []
    if wayland:
        runtime = "" if env.get("XDG_RUNTIME_DIR") else " without XDG_RUNTIME_DIR"
        tried.append(f"Wayland display {wayland!r} cannot be reached{runtime}")
    return ", ".join(tried)


def start_video(headless: bool) -> str:
    """Start SDL's video (its libraries' chatter kept off the console) and return its driver's name.

    NoDisplayError when a window cannot be shown: SDL found no display (it fell back to ``offscreen``, not asked
    for) or only its ``dummy`` driver. Headless runs need the ``offscreen`` driver they asked for.
    """
    with c_stderr_kept("SDL video"):
        try:
            pygame.display.init()
            error = ""
        except pygame.error as exc:
            error = str(exc) or "no video device"
    if error and headless:
        raise GLUnavailableError(f"SDL's offscreen video driver did not start: {error}")
    if error:
        raise NoDisplayError(no_display_reason(os.environ, error))
    driver = pygame.display.get_driver()
    if headless and driver != "offscreen":
        raise GLUnavailableError(f"headless needs SDL's offscreen driver but the display already runs on {driver!r}")
    if driver in NO_GL_DRIVERS or (not headless and driver in NO_WINDOW_DRIVERS
                                   and driver not in _requested(os.environ)):
        pygame.display.quit()
        raise NoDisplayError(no_display_reason(os.environ))
    return driver


def _set_gl_attributes(samples: int, core: bool = True) -> None:
    """The context SDL makes next: 3.3 core, forward-compatible (``core``), or SDL's default one."""
    version = {pygame.GL_CONTEXT_MAJOR_VERSION: 3, pygame.GL_CONTEXT_MINOR_VERSION: 3,
               pygame.GL_CONTEXT_PROFILE_MASK: pygame.GL_CONTEXT_PROFILE_CORE,
               pygame.GL_CONTEXT_FLAGS: pygame.GL_CONTEXT_FORWARD_COMPATIBLE_FLAG} if core else {
               pygame.GL_CONTEXT_MAJOR_VERSION: 2, pygame.GL_CONTEXT_MINOR_VERSION: 1,
               pygame.GL_CONTEXT_PROFILE_MASK: 0, pygame.GL_CONTEXT_FLAGS: 0}
    attributes = {
        **version,
        pygame.GL_DOUBLEBUFFER: 1,
        pygame.GL_DEPTH_SIZE: 24,
        pygame.GL_STENCIL_SIZE: 8,
        pygame.GL_MULTISAMPLEBUFFERS: 1 if samples else 0,
        pygame.GL_MULTISAMPLESAMPLES: samples,
    }
    for attribute, value in attributes.items():
        pygame.display.gl_set_attribute(attribute, value)


def _gl_strings() -> tuple[str, str]:
    """GL_VERSION and GL_RENDERER of the current context ("" where the driver gives none)."""
    from OpenGL import GL  # first OpenGL import on the window's path: after use_gl_platform

    for _ in range(16):  # errors SDL left behind (its own queries of an old context) would be raised as ours
        if GL.glGetError() == GL.GL_NO_ERROR:
            break
    return tuple((GL.glGetString(name) or b"").decode(errors="replace") for name in (GL.GL_VERSION, GL.GL_RENDERER))


def open_gl_surface(driver: str, size: tuple[int, int], flags: int, vsync: bool, samples: int) -> str | None:
    """``pygame.display.set_mode`` with an OpenGL 3.3 core context, quietly; returns why vsync was refused (None
    when it was not). When no 3.3 core context can be made, SDL's default context tells what the driver offers:
    GLVersionError naming both versions when that is older, else GLUnavailableError with SDL's reason."""
    _set_gl_attributes(samples)
    vsync_refused = None
    with c_stderr_kept(f"SDL {driver} set_mode"):
        try:
            try:
                pygame.display.set_mode(size, flags, vsync=int(vsync))
            except pygame.error as exc:
                if not vsync:
                    raise
                vsync_refused = str(exc)
                pygame.display.set_mode(size, flags)
            return vsync_refused
        except pygame.error as exc:
            failure = str(exc)
        _set_gl_attributes(0, core=False)
        try:
            pygame.display.set_mode((1, 1), pygame.OPENGL | pygame.HIDDEN)
            offered, renderer = _gl_strings()
        except Exception:  # noqa: BLE001 - no context of any kind: SDL's first reason is the one to give
            offered, renderer = "", ""
    if offered:
        check_gl_version(offered, renderer)  # GLVersionError when the driver's OpenGL is older than 3.3
    raise GLUnavailableError(f"could not create an OpenGL 3.3 core context on SDL's {driver} video driver: "
                             f"{failure}")


def _sees_context() -> bool:
    """Whether PyOpenGL's platform finds a current context (it asks GLX, EGL, WGL or CGL for it)."""
    from OpenGL import platform

    return bool(platform.PLATFORM.GetCurrentContext())


def current_gl(driver: str) -> tuple[str, str]:
    """Check the context just made: PyOpenGL sees it current (its platform talks SDL's API), else every GL call
    that needs the context would fail later, and it is OpenGL 3.3 or newer. Returns GL_VERSION and GL_RENDERER."""
    if not _sees_context():
        loaded = type(getattr(sys.modules.get("OpenGL.platform"), "PLATFORM", None)).__name__
        raise GLUnavailableError(
            f"PyOpenGL ({loaded}) sees no current OpenGL context on SDL's {driver} video driver; set "
            f"PYOPENGL_PLATFORM to that driver's API (glx or egl) before anything imports OpenGL")
    version, renderer = _gl_strings()
    check_gl_version(version, renderer)
    return version, renderer


def check_display(headless: bool = False) -> DisplayCheck:
    """Before the window: start SDL's video, pick PyOpenGL's platform for its driver, make a hidden 1x1 window with
    an OpenGL 3.3 core context, check it, and close the display again for the real window.

    Raises NoDisplayError, GLVersionError or GLUnavailableError, each with a one-line message.
    """
    if headless:
        prepare_headless_environment()
    try:
        driver = start_video(headless)
        platform = use_gl_platform(driver)
        open_gl_surface(driver, (1, 1), pygame.OPENGL | pygame.DOUBLEBUF | pygame.HIDDEN, vsync=False, samples=0)
        version, renderer = current_gl(driver)
    except GLUnavailableError:
        raise
    except Exception as exc:  # a missing libGL/libEGL, a PyOpenGL error: one line, never a traceback
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
        raise GLUnavailableError(f"could not create an OpenGL 3.3 core context: {type(exc).__name__}: {first}") from exc
    finally:
        pygame.display.quit()
    return DisplayCheck(driver, platform, version, renderer)
