"""Song paths (#MUSIC) stay inside the song folder: ``../``, absolute paths and links out are refused."""

from __future__ import annotations

from pathlib import Path

import pytest

from game.chart.library import scan_songs
from game.chart.loader import load_song
from tests.unit.simfile_factory import ChartSpec, note_rows, sm_text, stream, write_silence, write_song


def _song(root: Path, music: str) -> Path:
    return write_song(root / "songs", "Song", sm_text([ChartSpec(note_rows(stream(4)))], MUSIC=music), audio=None)


@pytest.fixture
def outside(tmp_path: Path) -> Path:
    return write_silence(tmp_path / "elsewhere.ogg")


@pytest.mark.parametrize("kind", ["dotdot", "absolute", "symlink"])
def test_music_outside_the_folder_is_refused(tmp_path: Path, outside: Path, kind: str) -> None:
    if kind == "symlink":
        folder = _song(tmp_path, "song.ogg")
        (folder / "song.ogg").symlink_to(outside)
    else:
        folder = _song(tmp_path, "../../elsewhere.ogg" if kind == "dotdot" else str(outside))
    song = load_song(folder)
    assert song.music_path is None
    assert any("outside the song folder" in w or "not found" in w for w in song.warnings), song.warnings
    _, broken = scan_songs([tmp_path / "songs"])
    assert len(broken) == 1 and str(folder) in broken[0].reason


def test_music_inside_the_folder_still_loads(tmp_path: Path) -> None:
    folder = _song(tmp_path, "sub/../song.ogg")
    write_silence(folder / "song.ogg")
    assert load_song(folder).music_path is not None


def test_music_name_too_long_is_a_warning(tmp_path: Path) -> None:
    folder = _song(tmp_path, "m" * 5000 + ".ogg")
    write_silence(folder / "song.ogg")
    song = load_song(folder)
    assert song.music_path == folder / "song.ogg"
