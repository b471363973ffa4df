"""Every fallback of a play, forced: the part that fails is left out with one line naming the song or file,
and the song plays to its end (100 % on autoplay), no traceback.

Each case runs the real ``demo`` command in a fresh headless process in which one function is made to fail:
a ``sitecustomize`` injected through PYTHONPATH replaces it as soon as its module is imported.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from game.chart.library import scan_songs
from tests.fallback.test_fallbacks import run

ROOT = Path(__file__).resolve().parents[2]
TINY = ("#TITLE:Tiny;\n#MUSIC:song.ogg;\n#OFFSET:0;\n#BPMS:0=120;\n#CAM2DANCESTAGE:simple;\n"
        "#NOTES:\n     dance-single:\n     :\n     Easy:\n     2:\n     0,0,0,0,0:\n"
        "1000\n0100\n0010\n0001\n,\n1000\n0000\n0001\n0000\n;\n")
# Loaded at start-up: makes FORCE_FAIL ("module:Class.method") raise as soon as its module is imported.
INJECT = '''import importlib.abc, os, sys

MODULE, _, ATTR = os.environ["FORCE_FAIL"].partition(":")


def _broken(*args, **kwargs):
    raise RuntimeError("forced failure of " + ATTR + "\\nsecond line of detail")


class _Finder(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path, target=None):
        if name != MODULE:
            return None
        for finder in sys.meta_path:
            spec = None if finder is self else finder.find_spec(name, path, target)
            if spec is not None:
                break
        run_module = spec.loader.exec_module

        def exec_module(module):
            run_module(module)
            owner, _, method = ATTR.rpartition(".")
            setattr(getattr(module, owner) if owner else module, method, _broken)

        spec.loader.exec_module = exec_module
        return spec


sys.meta_path.insert(0, _Finder())
'''


@pytest.fixture
def tiny(tmp_path: Path) -> Path:
    """A songs folder with one 4-second chart on the simple stage, and the injector."""
    songs, _ = scan_songs([ROOT / "assets" / "songs"])
    folder = tmp_path / "Songs" / "Pack" / "Tiny"
    folder.mkdir(parents=True)
    (folder / "tiny.sm").write_text(TINY)
    shutil.copy(songs[0].music_path, folder / "song.ogg")
    (tmp_path / "inject").mkdir()
    (tmp_path / "inject" / "sitecustomize.py").write_text(INJECT)
    return tmp_path / "Songs"


def _forced(tmp_path: Path, songs: Path, target: str, *extra: str) -> tuple[list[str], dict]:
    import json

    report = tmp_path / "report.json"
    code, output = run(tmp_path, "demo", "--autoplay", "--songs-dir", str(songs), "--song", "Tiny",
                       "--size", "160x90", "--fps", "20", "--report", str(report), *extra,
                       FORCE_FAIL=target, PYTHONPATH=str(tmp_path / "inject"))
    assert code == 0, output
    lines = [line for line in output.splitlines() if "forced failure" in line]
    assert len(lines) == 1 and "second line" not in output, output
    data = json.loads(report.read_text())
    assert data["score_percent"] == 100.0, "the song plays to its end"
    return lines, data


def test_no_dancer(tmp_path: Path, tiny: Path) -> None:
    lines, data = _forced(tmp_path, tiny, "game.render.dancer_view:DancerView.__init__", "--headless")
    assert "tiny.sm" in lines[0] and "no dancer" in lines[0]
    assert data["stage"]["name"] == "simple", "the stage stays, without its dancer"


def test_dancer_failing_mid_song(tmp_path: Path, tiny: Path) -> None:
    lines, data = _forced(tmp_path, tiny, "game.render.dancer_view:DancerView.items", "--headless")
    assert "tiny.sm" in lines[0] and "dancer" in lines[0]
    assert data["stage"]["name"] == "simple", "the stage stays, without its dancer"


def test_no_stage_renderer(tmp_path: Path, tiny: Path) -> None:
    lines, data = _forced(tmp_path, tiny, "game.render.stage_renderer:StageRenderer.__init__", "--headless")
    assert "simple.toml" in lines[0] and "plain background" in lines[0]
    assert data["stage"] is None


def test_stage_failing_mid_song(tmp_path: Path, tiny: Path) -> None:
    lines, data = _forced(tmp_path, tiny, "game.render.stage_renderer:StageRenderer.render", "--headless")
    assert "simple.toml" in lines[0] and "plain background" in lines[0]
    assert data["stage"] is None


def test_music_that_cannot_be_played(tmp_path: Path, tiny: Path) -> None:
    """A demo in real time (not headless) whose music fails to load plays on silent."""
    lines, _ = _forced(tmp_path, tiny, "game.audio.music:MusicPlayer.load")
    assert "song.ogg" in lines[0] and "silent" in lines[0]
