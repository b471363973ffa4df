"""The game window: a pygame display with an OpenGL 3.3 core, forward-compatible context.

Headless mode takes the same code path on SDL's ``offscreen`` driver (an EGL context). PyOpenGL must talk the
API of SDL's driver (GLX or EGL), which it decides once, when ``OpenGL`` first loads its platform, so this
module imports no OpenGL at import time: ``game.render.display`` starts SDL's video, picks the platform from
the driver it took and checks the context before the render context module is first imported.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pygame

from game.render.display import (
    current_gl,
    open_gl_surface,
    prepare_headless_environment,
    start_video,
    use_gl_platform,
)
from game.render.errors import GLUnavailableError

if TYPE_CHECKING:
    from game.render.context import RenderContext

__all__ = ["GLUnavailableError", "Window", "prepare_headless_environment"]

log = logging.getLogger(__name__)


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
            driver = start_video(headless)
            use_gl_platform(driver)
            flags = pygame.OPENGL | pygame.DOUBLEBUF
            flags |= pygame.HIDDEN if headless else (pygame.FULLSCREEN if fullscreen else 0)
            vsync_refused = open_gl_surface(driver, size, flags, vsync, samples)
            pygame.display.set_caption(title)
            current_gl(driver)  # PyOpenGL sees the context, and it is OpenGL 3.3 or newer
            from game.render.context import RenderContext  # first OpenGL import: after the platform is set

            ctx = RenderContext(shader_dir=shader_dir, debug=debug, screen_size=size)
        except GLUnavailableError:
            pygame.display.quit()
            raise
        except Exception as exc:  # pygame.error, PyOpenGL errors, missing libEGL: one clear message
            pygame.display.quit()
            mode = "headless (SDL offscreen + EGL)" if headless else "windowed"
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
            raise GLUnavailableError(f"could not create an OpenGL 3.3 core context ({mode}): "
                                     f"{type(exc).__name__}: {first}") from exc
        if vsync_refused is not None:
            log.warning("vsync unavailable (%s); continuing without it", vsync_refused)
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
