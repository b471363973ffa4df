"""The game under missing devices and folders: one clear message, the best game still possible, no traceback.

Each case runs the real game in a fresh headless process (``run_game.py``) with one thing taken away.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from tests.e2e.conftest import HEADLESS_ENV, ROOT

SOLO = ("solo", "--headless", "--max-frames", "30")
DEMO = ("demo", "--headless", "--autoplay", "--size", "160x90", "--fps", "4", "--song", "NightCircuit")
# Loaded at start-up through PYTHONPATH: pygame's default font goes missing (no freesansbold.ttf).
NO_FONT = '''import pygame.font
_Font = pygame.font.Font
def _font(name=None, size=12, *args, **kwargs):
    if name is not None and "DejaVuSansCondensed-Bold" in str(name):  # the game's bundled font, gone
        raise FileNotFoundError(2, "No such file or directory", str(name))
    return _Font(name, size, *args, **kwargs)
pygame.font.Font = _font
'''


def run(tmp_path: Path, *args: str, **env: str) -> tuple[int, str]:
    """Run the game headless with user folders in ``tmp_path`` and ``env`` on top; (exit code, all output)."""
    home = tmp_path / "home"
    full = {**os.environ, **HEADLESS_ENV, "HOME": str(home), "XDG_CONFIG_HOME": str(home / "config"),
            "XDG_DATA_HOME": str(home / "data"), **env}
    result = subprocess.run([sys.executable, str(ROOT / "run_game.py"), *args], cwd=ROOT, env=full,
                            capture_output=True, text=True, timeout=180)
    output = result.stdout + result.stderr
    assert "Traceback" not in output, output
    return result.returncode, output


def lines_with(output: str, *needles: str) -> list[str]:
    return [line for line in output.splitlines() if any(n in line for n in needles)]


def test_no_sound_device_plays_silent(tmp_path: Path) -> None:
    code, output = run(tmp_path, *SOLO, SDL_AUDIODRIVER="nonexistent")
    assert code == 0, output
    assert len(lines_with(output, "audio")) == 1 and "the game runs silent" in output
    code, output = run(tmp_path, *DEMO, SDL_AUDIODRIVER="nonexistent")  # the manual clock needs no device
    assert code == 0 and "100.00%" in output, output


def test_no_opengl_33_demo(tmp_path: Path) -> None:
    code, output = run(tmp_path, *DEMO, MESA_GL_VERSION_OVERRIDE="3.0")
    assert code != 0
    assert lines_with(output, "OpenGL", "EGL", "vsync") == [line for line in output.splitlines() if line.strip()]
    assert len(lines_with(output, "OpenGL 3.3 core is needed, but the graphics driver offers OpenGL 3.0")) == 1, output


def test_no_opengl_33_solo(tmp_path: Path) -> None:
    code, output = run(tmp_path, *SOLO, MESA_GL_VERSION_OVERRIDE="3.0")
    assert len(lines_with(output, "OpenGL", "EGL", "vsync")) == 1, output


def test_missing_font(tmp_path: Path) -> None:
    inject = tmp_path / "inject"
    inject.mkdir()
    (inject / "sitecustomize.py").write_text(NO_FONT)
    code, output = run(tmp_path, *SOLO, PYTHONPATH=str(inject))
    assert code == 0 and len(lines_with(output, "font")) == 1, output


def test_config_and_data_folders_that_cannot_be_made(tmp_path: Path) -> None:
    """A file stands where the folders should be (chmod would not stop root): defaults in memory, play on."""
    (tmp_path / "blocker").write_text("not a folder")
    folders = {"XDG_CONFIG_HOME": str(tmp_path / "blocker" / "config"),
               "XDG_DATA_HOME": str(tmp_path / "blocker" / "data")}
    code, output = run(tmp_path, *SOLO, **folders)
    assert code == 0, output
    code, output = run(tmp_path, *DEMO, **folders)
    assert code == 0 and "100.00%" in output, output


def test_unreadable_settings_file(tmp_path: Path) -> None:
    """settings.toml is unreadable (here: a folder of that name): one warning naming it, defaults in memory."""
    settings = tmp_path / "home" / "config" / "cam2dance" / "settings.toml"
    settings.mkdir(parents=True)
    code, output = run(tmp_path, *SOLO)
    assert code == 0, output
    assert len(lines_with(output, "settings")) == 1 and str(settings) in output, output
