"""Headless defaults for every test: set before anything imports pygame's video or OpenGL; and the one
offscreen GL window of the session, shared by the GL tests (tests/gl) and the drawn-text fuzz campaign."""

import os
from collections.abc import Iterator

import pytest

os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

GL_TEST_SIZE = (256, 192)


@pytest.fixture(scope="session")
def gl_window() -> Iterator[object]:
    """The session's hidden window (SDL offscreen + EGL); closed, with a leak report, at the end."""
    from game.render.window import Window  # imported here: PyOpenGL picks its platform on first import

    window = Window.create(size=GL_TEST_SIZE, title="cam2dance-tests", headless=True, vsync=False, debug=True)
    yield window
    window.close()


@pytest.fixture
def ctx(gl_window):
    """The shared RenderContext, reset to its default state; objects a test leaves alive are released.

    Session- and module-scoped fixtures are set up before this one, so their objects survive.
    """
    context = gl_window.ctx
    context.reset_state()
    context.errors()  # drop anything a previous test left pending
    before = set(context.live_objects())
    yield context
    leftovers = [obj for obj in context.live_objects() if obj not in before]
    for obj in reversed(leftovers):
        obj.release()
    errors = context.errors()
    context.reset_state()
    assert not errors, f"GL errors left pending by the test: {[hex(e) for e in errors]}"
