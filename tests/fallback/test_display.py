"""The window's commands on a machine without a usable display, or with too old an OpenGL: one line, exit 1,
no traceback, at once (issue 23). Each case runs the real ``run_game.py`` in a fresh process."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from game.render.errors import check_gl_version as check_version
from tests.e2e.conftest import ROOT

# what tells SDL (and PyOpenGL) where a display is; all of it goes, as over SSH, in a container, on a console
DISPLAY_ENV = ("DISPLAY", "WAYLAND_DISPLAY", "XDG_RUNTIME_DIR", "SDL_VIDEODRIVER", "PYOPENGL_PLATFORM",
               "XDG_SESSION_TYPE", "SDL_AUDIODRIVER", "XDG_CONFIG_HOME", "XDG_DATA_HOME")
WINDOW_COMMANDS = [(), ("solo",), ("demo", "--autoplay")]  # `run_game.py` alone is `play`


def run_bare(tmp_path: Path, *args: str, **env: str) -> tuple[int, list[str], float]:
    """``run_game.py args`` with no display in its environment and its user folders under ``tmp_path``: (exit code,
    every non-empty line of stdout and stderr, seconds to exit). Killed (SIGKILL) after 10 s."""
    full = {k: v for k, v in os.environ.items() if k not in DISPLAY_ENV}
    full.update(HOME=str(tmp_path / "home"), **env)
    started = time.perf_counter()
    result = subprocess.run([sys.executable, str(ROOT / "run_game.py"), *args], cwd=ROOT, env=full,
                            capture_output=True, text=True, timeout=10)
    elapsed = time.perf_counter() - started
    lines = [line for line in (result.stdout + result.stderr).splitlines() if line.strip()]
    assert not any("Traceback" in line for line in lines), lines
    return result.returncode, lines, elapsed


@pytest.mark.parametrize("args", WINDOW_COMMANDS, ids=lambda a: " ".join(a) or "play")
def test_no_display_is_one_line_and_exit_1(tmp_path: Path, args: tuple[str, ...]) -> None:
    code, lines, elapsed = run_bare(tmp_path, *args)
    assert code == 1 and len(lines) == 1, lines
    assert lines[0].startswith("no display for the game window (DISPLAY and WAYLAND_DISPLAY are unset)"), lines
    assert "demo --headless" in lines[0] and elapsed < 10


def test_a_display_that_cannot_be_opened_is_named(tmp_path: Path) -> None:
    code, lines, _ = run_bare(tmp_path, DISPLAY=":93", WAYLAND_DISPLAY="wayland-93")
    assert code == 1 and len(lines) == 1, lines
    assert ("(X display ':93' cannot be opened, Wayland display 'wayland-93' cannot be reached without "
            "XDG_RUNTIME_DIR)") in lines[0], lines


def test_opengl_older_than_33_is_one_line_naming_both(tmp_path: Path) -> None:
    """Mesa made to offer OpenGL 3.0 only: the check before the window finds it and names both versions."""
    code, lines, _ = run_bare(tmp_path, "solo", "--max-frames", "1", SDL_VIDEODRIVER="offscreen",
                              SDL_AUDIODRIVER="dummy", MESA_GL_VERSION_OVERRIDE="3.0")
    if code == 0:
        pytest.skip("this OpenGL driver ignores MESA_GL_VERSION_OVERRIDE")
    assert code == 1 and len(lines) == 1, lines
    assert lines[0].startswith("OpenGL 3.3 core is needed, but the graphics driver offers OpenGL 3.0 ("), lines


PROBE = "from game.render.display import check_display; c = check_display(); print(c.driver, c.platform, c.version)"


def test_the_check_picks_the_platform_of_the_driver_not_of_the_environment(tmp_path: Path) -> None:
    """SDL's offscreen driver makes EGL contexts: the check talks EGL even when the environment says GLX (where
    PyOpenGL alone would look for the context through GLX, the crash of issue 23), and the context it made is 3.3+."""
    env = {k: v for k, v in os.environ.items() if k not in DISPLAY_ENV}
    env.update(HOME=str(tmp_path), SDL_VIDEODRIVER="offscreen", PYOPENGL_PLATFORM="glx", PYGAME_HIDE_SUPPORT_PROMPT="1")
    result = subprocess.run([sys.executable, "-c", PROBE], cwd=ROOT, env=env, capture_output=True, text=True,
                            timeout=10)
    assert result.returncode == 0 and result.stderr == "", result.stderr
    driver, platform, version = result.stdout.split(maxsplit=2)
    assert (driver, platform) == ("offscreen", "egl") and check_version(version) is None
