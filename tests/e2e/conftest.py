"""End-to-end helpers: run the real game command in a fresh headless process."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
HEADLESS_ENV = {"SDL_VIDEODRIVER": "offscreen", "PYOPENGL_PLATFORM": "egl", "SDL_AUDIODRIVER": "dummy",
                "PYGAME_HIDE_SUPPORT_PROMPT": "1"}


def run_game(*args: str, tmp_home: Path, timeout: float = 300.0) -> subprocess.CompletedProcess:
    """Run ``run_game.py`` with ``args`` headless, with user folders inside ``tmp_home``."""
    env = {**os.environ, **HEADLESS_ENV, "HOME": str(tmp_home), "XDG_CONFIG_HOME": str(tmp_home / "config"),
           "XDG_DATA_HOME": str(tmp_home / "data")}
    return subprocess.run([sys.executable, str(ROOT / "run_game.py"), *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=timeout)


@pytest.fixture
def game(tmp_path: Path):
    """A function running the game in a subprocess; fails the test with its output when it fails."""

    def run(*args: str, expect: int = 0, timeout: float = 300.0) -> subprocess.CompletedProcess:
        result = run_game(*args, tmp_home=tmp_path / "home", timeout=timeout)
        assert result.returncode == expect, f"exit {result.returncode}\n{result.stdout}\n{result.stderr}"
        return result

    return run


def read_report(path: Path) -> dict:
    return json.loads(path.read_text())
