"""One offscreen GL window for the whole test session; each test gets its context in a clean state.

The environment is set before anything imports OpenGL (PyOpenGL picks its platform on first import).
"""

from __future__ import annotations

import os

os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

from collections.abc import Iterator  # noqa: E402

import pytest  # noqa: E402

from game.render.window import Window  # noqa: E402

GL_TEST_SIZE = (256, 192)


@pytest.fixture(scope="session")
def gl_window() -> Iterator[Window]:
    """The session's hidden window (SDL offscreen + EGL); closed, with a leak report, at the end."""
    window = Window.create(size=GL_TEST_SIZE, title="cam2dance-tests", headless=True, vsync=False, debug=True)
    yield window
    window.close()


@pytest.fixture
def ctx(gl_window: Window):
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
