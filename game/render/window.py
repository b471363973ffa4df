"""The game window: a pygame display with an OpenGL 3.3 core, forward-compatible context.

Headless mode takes the same code path on SDL's ``offscreen`` driver (an EGL context). PyOpenGL must then
talk EGL too, which it decides once, when ``OpenGL`` first loads its platform, so this module imports no
OpenGL at import time and sets ``PYOPENGL_PLATFORM=egl`` before the context module is first imported.
"""

from __future__ import annotations

import logging
import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pygame

from game.render.errors import GLUnavailableError

if TYPE_CHECKING:
    from game.render.context import RenderContext

__all__ = ["GLUnavailableError", "Window", "prepare_headless_environment"]

log = logging.getLogger(__name__)


def prepare_headless_environment() -> None:
    """Select SDL's offscreen driver and PyOpenGL's EGL platform, or fail if OpenGL chose another one."""
    os.environ["SDL_VIDEODRIVER"] = "offscreen"
    platform = sys.modules.get("OpenGL.platform")
    if platform is None:
        os.environ["PYOPENGL_PLATFORM"] = "egl"
        return
    loaded = type(getattr(platform, "PLATFORM", None)).__name__
    if "EGL" not in loaded:
        raise GLUnavailableError(
            f"headless rendering needs PyOpenGL's EGL platform, but OpenGL was already imported with "
            f"{loaded}; set PYOPENGL_PLATFORM=egl before anything imports OpenGL (e.g. in the environment)")


def _set_gl_attributes(samples: int) -> None:
    attributes = {
        pygame.GL_CONTEXT_MAJOR_VERSION: 3,
        pygame.GL_CONTEXT_MINOR_VERSION: 3,
        pygame.GL_CONTEXT_PROFILE_MASK: pygame.GL_CONTEXT_PROFILE_CORE,
        pygame.GL_CONTEXT_FLAGS: pygame.GL_CONTEXT_FORWARD_COMPATIBLE_FLAG,
        pygame.GL_DOUBLEBUFFER: 1,
        pygame.GL_DEPTH_SIZE: 24,
        pygame.GL_STENCIL_SIZE: 8,
        pygame.GL_MULTISAMPLEBUFFERS: 1 if samples else 0,
        pygame.GL_MULTISAMPLESAMPLES: samples,
    }
    for attribute, value in attributes.items():
        pygame.display.gl_set_attribute(attribute, value)


class Window:
    """A pygame OpenGL window (or offscreen surface) and the RenderContext that owns its GL objects."""

    def __init__(self, ctx: RenderContext, size: tuple[int, int], headless: bool):
        self.ctx = ctx
        self.size = size
        self.headless = headless
        self.closed = False

    @classmethod
    def create(cls, size: tuple[int, int] = (1280, 720), title: str = "Cam2Dance", headless: bool = False,
               vsync: bool = True, samples: int = 0, shader_dir: Path | str | None = None,
               debug: bool = False, fullscreen: bool = False) -> Window:
        """Open the window with a GL 3.3 core context; raises GLUnavailableError with the reason if not."""
        if headless:
            prepare_headless_environment()
        size = (int(size[0]), int(size[1]))
        try:
            pygame.display.init()
            driver = pygame.display.get_driver()
            if headless and driver != "offscreen":
                raise GLUnavailableError(f"headless needs SDL's offscreen driver but the display already "
                                         f"runs on {driver!r}")
            _set_gl_attributes(samples)
            flags = pygame.OPENGL | pygame.DOUBLEBUF
            flags |= pygame.HIDDEN if headless else (pygame.FULLSCREEN if fullscreen else 0)
            try:
                pygame.display.set_mode(size, flags, vsync=int(vsync))
            except pygame.error as exc:
                if not vsync:
                    raise
                pygame.display.set_mode(size, flags)  # a failure here is the real problem, reported below
                log.warning("vsync unavailable (%s); continuing without it", exc)
            pygame.display.set_caption(title)
            from game.render.context import RenderContext  # first OpenGL import: after the platform is set

            ctx = RenderContext(shader_dir=shader_dir, debug=debug, screen_size=size)
        except GLUnavailableError:
            pygame.display.quit()
            raise
        except Exception as exc:  # pygame.error, PyOpenGL errors, missing libEGL: one clear message
            pygame.display.quit()
            mode = "headless (SDL offscreen + EGL)" if headless else "windowed"
            raise GLUnavailableError(f"could not create an OpenGL 3.3 core context ({mode}): "
                                     f"{type(exc).__name__}: {exc}") from exc
        log.info("OpenGL %s on %s", ctx.info["version"], ctx.info["renderer"])
        return cls(ctx, size, headless)

    def events(self) -> list[pygame.event.Event]:
        """Pending pygame events (keyboard, quit, ...)."""
        return pygame.event.get()

    def swap(self) -> None:
        """Present the back buffer."""
        pygame.display.flip()

    def read_rgb(self) -> np.ndarray:
        """The back buffer as (h, w, 3) uint8, top row first; call after drawing, before ``swap``."""
        return self.ctx.screen.read_rgb()

    def close(self) -> list[str]:
        """Release every GL object still alive (logging them as leaks), then close the display.

        Returns the leaked objects' descriptions (empty when the game released everything itself).
        """
        if self.closed:
            return []
        leaks = [repr(obj) for obj in self.ctx.live_objects()]
        if leaks:
            log.warning("%d GL objects were still alive at close: %s", len(leaks), ", ".join(leaks))
        self.ctx.release_all()
        pygame.display.quit()
        self.closed = True
        return leaks

    def __enter__(self) -> Window:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
