"""Issue 19's song cache: a warm start reads no simfile; an edit, a rename, a delete each change one song; a
damaged cache is set aside in one line; a scan killed mid-write leaves a cache that opens clean; a song that breaks
after it was listed is one line and the game goes on."""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from game.chart.library import LibraryScan, read_song, scan_songs
from game.chart.loader import SongLoadError, load_song
from game.chart.song import BrokenSong
from game.chart.song_cache import CACHE_FILE
from game.config import Settings
from game.services import Services, UserDirs
from tests.unit.simfile_factory import ChartSpec, note_rows, sm_text, stream, write_song

ROOT = Path(__file__).resolve().parents[2]


def _text(title: str, notes: int = 8) -> str:
    return sm_text([ChartSpec(note_rows(stream(notes))), ChartSpec(note_rows(stream(notes * 2)), "Easy", 3)],
                   TITLE=title)


def _library(tmp_path: Path, count: int = 4) -> Path:
    songs = tmp_path / "Songs"
    for i in range(count):
        write_song(songs / "Pack", f"song{i}", _text(f"Song {i}"))
    return songs


def _scan(songs: Path, cache: Path, **kwargs) -> LibraryScan:
    scan = LibraryScan([songs], cache, **kwargs)
    scan.run()
    return scan


def _titles(scan: LibraryScan) -> list[str]:
    return [song.title for song in scan.results()[0]]


def test_a_warm_start_lists_every_song_from_the_cache(tmp_path: Path) -> None:
    songs, cache = _library(tmp_path), tmp_path / CACHE_FILE
    cold = _scan(songs, cache)
    assert (cold.progress.read, cold.progress.cached) == (4, 0) and not cold.warnings
    warm = _scan(songs, cache)
    assert (warm.progress.read, warm.progress.cached, warm.progress.finished) == (0, 4, True)
    listed, _ = warm.results()
    assert [s.title for s in listed] == ["Song 0", "Song 1", "Song 2", "Song 3"]
    for song in listed:
        full = load_song(song.folder)
        assert (song.title, song.artist, song.bpm_range, song.length_s, song.music_path, song.simfile_path) == (
            full.title, full.artist, full.bpm_range, full.length_s, full.music_path, full.simfile_path)
        for chart, real in zip(song.charts, full.charts, strict=True):
            assert not chart.loaded and chart.counts == real.counts and chart.digest == real.digest
            assert (chart.difficulty, chart.meter, chart.description) == (real.difficulty, real.meter,
                                                                          real.description)
            assert np.array_equal(chart.notes.time, real.notes.time) and chart.loaded  # read on first use


def test_an_edited_simfile_is_read_again_alone(tmp_path: Path) -> None:
    songs, cache = _library(tmp_path), tmp_path / CACHE_FILE
    _scan(songs, cache)
    simfile = songs / "Pack" / "song2" / "song2.sm"
    simfile.write_text(_text("Edited Two"), encoding="utf-8")
    os.utime(simfile, ns=(time.time_ns(), time.time_ns() + 10**9))  # a later mtime even on a coarse clock
    warm = _scan(songs, cache)
    assert (warm.progress.read, warm.progress.cached) == (1, 3)
    assert _titles(warm) == ["Edited Two", "Song 0", "Song 1", "Song 3"]
    assert _scan(songs, cache).progress.read == 0


def test_replaced_audio_is_read_again(tmp_path: Path) -> None:
    songs, cache = _library(tmp_path), tmp_path / CACHE_FILE
    _scan(songs, cache)
    audio = songs / "Pack" / "song1" / "song.ogg"
    audio.write_bytes(audio.read_bytes() + b"\0" * 16)  # same name, new bytes: the folder's mtime stays
    assert _scan(songs, cache).progress.read == 1


def test_a_renamed_folder_is_read_under_its_new_name_and_the_old_row_dropped(tmp_path: Path) -> None:
    songs, cache = _library(tmp_path), tmp_path / CACHE_FILE
    _scan(songs, cache)
    (songs / "Pack" / "song1").rename(songs / "Pack" / "renamed")
    warm = _scan(songs, cache)
    assert (warm.progress.read, warm.progress.cached) == (1, 3)
    assert sorted(s.folder.name for s in warm.results()[0]) == ["renamed", "song0", "song2", "song3"]
    assert sorted(_rows(cache)) == sorted(os.fsencode(songs / "Pack" / n) for n in ("renamed", "song0", "song2",
                                                                                  "song3"))


def test_a_deleted_folder_leaves_the_list_and_the_cache(tmp_path: Path) -> None:
    songs, cache = _library(tmp_path), tmp_path / CACHE_FILE
    _scan(songs, cache)
    for path in (songs / "Pack" / "song3").iterdir():
        path.unlink()
    (songs / "Pack" / "song3").rmdir()
    warm = _scan(songs, cache)
    assert (warm.progress.read, warm.progress.cached) == (0, 3)
    assert _titles(warm) == ["Song 0", "Song 1", "Song 2"] and len(_rows(cache)) == 3


def test_songs_of_a_songs_folder_not_scanned_now_stay_cached(tmp_path: Path) -> None:
    songs, other, cache = _library(tmp_path), tmp_path / "Other", tmp_path / CACHE_FILE
    write_song(other, "x", _text("Other Song"))
    _scan(songs, cache)
    LibraryScan([other], cache).run()
    assert len(_rows(cache)) == 5 and _scan(songs, cache).progress.read == 0


def test_another_loader_version_reads_every_song_again(tmp_path: Path) -> None:
    songs, cache = _library(tmp_path), tmp_path / CACHE_FILE
    _scan(songs, cache)
    assert _scan(songs, cache, version="another").progress.read == 4


def test_broken_songs_are_cached_with_their_reason(tmp_path: Path) -> None:
    songs, cache = _library(tmp_path), tmp_path / CACHE_FILE
    write_song(songs / "Pack", "empty", b"")
    cold_songs, cold_broken = scan_songs([songs], cache)
    warm = _scan(songs, cache)
    warm_songs, warm_broken = warm.results()
    assert warm.progress.read == 0 and len(warm_songs) == len(cold_songs) == 4
    assert [b.reason for b in warm_broken] == [b.reason for b in cold_broken] and "empty file" in warm_broken[0].reason


@pytest.mark.parametrize("damage", [b"this is not a database" * 100, b"SQLite format 3\0" + b"\xff" * 5000])
def test_a_damaged_cache_is_set_aside_in_one_line_and_built_again(tmp_path: Path, damage: bytes) -> None:
    songs, cache = _library(tmp_path), tmp_path / CACHE_FILE
    cache.write_bytes(damage)
    scan = _scan(songs, cache)
    assert len(scan.warnings) == 1 and "\n" not in scan.warnings[0], scan.warnings
    assert str(cache) in scan.warnings[0] and "set aside" in scan.warnings[0]
    [aside] = tmp_path.glob(f"{CACHE_FILE}.corrupt-*")
    assert aside.read_bytes() == damage and aside.name in scan.warnings[0]
    assert scan.progress.read == 4 and len(scan.results()[0]) == 4
    again = _scan(songs, cache)
    assert again.progress.cached == 4 and not again.warnings


def test_a_row_that_does_not_read_is_read_from_its_simfile(tmp_path: Path) -> None:
    songs, cache = _library(tmp_path), tmp_path / CACHE_FILE
    _scan(songs, cache)
    with sqlite3.connect(cache) as db:
        db.execute("UPDATE songs SET data = '{not json' WHERE key = ?", (os.fsencode(songs / "Pack" / "song0"),))
        db.execute("UPDATE songs SET data = ? WHERE key = ?",
                   (json.dumps([[], {"title": 5}]), os.fsencode(songs / "Pack" / "song1")))
    warm = _scan(songs, cache)
    assert warm.progress.read == 1 and not warm.warnings  # the bad JSON is read again
    listed, broken = warm.results()
    assert len(listed) == 3 and len(broken) == 1 and "does not hold together" in broken[0].reason


def _rows(cache: Path) -> list[bytes]:
    with sqlite3.connect(cache) as db:
        return [key for (key,) in db.execute("SELECT key FROM songs")]


def test_a_scan_killed_mid_write_leaves_a_cache_that_opens_clean(tmp_path: Path) -> None:
    from game.bench.library import build_library

    songs, cache = tmp_path / "Songs", tmp_path / CACHE_FILE
    build_library(songs, 300)
    code = ("import sys; from pathlib import Path; from game.chart.library import LibraryScan; "
            "LibraryScan([Path(sys.argv[1])], Path(sys.argv[2]), workers=0).run()")
    child = subprocess.Popen([sys.executable, "-c", code, str(songs), str(cache)], cwd=ROOT,
                             env={**os.environ, "PYTHONPATH": str(ROOT)})
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and child.poll() is None:
        try:
            if cache.exists() and _rows(cache):
                break
        except sqlite3.Error:
            pass
        time.sleep(0.01)
    assert child.poll() is None, "the scan ended before it could be killed"
    os.kill(child.pid, signal.SIGKILL)
    child.wait()
    written = len(_rows(cache))
    assert 0 < written < 300
    scan = _scan(songs, cache)
    assert not scan.warnings, scan.warnings
    assert scan.progress.cached == written and scan.progress.read == 300 - written
    assert len(scan.results()[0]) == 300 and _scan(songs, cache).progress.read == 0


def test_worker_processes_list_what_this_process_lists(tmp_path: Path) -> None:
    songs = _library(tmp_path, 6)
    write_song(songs / "Pack", "empty", b"")
    here = _scan(songs, tmp_path / "a.sqlite3", workers=0).results()
    there = _scan(songs, tmp_path / "b.sqlite3", workers=2).results()
    assert [(s.folder, s.title, [c.digest for c in s.charts]) for s in here[0]] == [
        (s.folder, s.title, [c.digest for c in s.charts]) for s in there[0]]
    assert [b.reason for b in here[1]] == [b.reason for b in there[1]]


def _break_in_place(path: Path, text: bytes) -> None:
    """New bytes of the same length and the same mtime: the cache's stamp cannot see the change."""
    st = path.stat()
    path.write_bytes(text[: st.st_size].ljust(st.st_size, b" "))
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns))


def test_a_song_that_broke_after_it_was_listed_is_one_line_and_the_list_goes_on(tmp_path: Path) -> None:
    songs, cache = _library(tmp_path), tmp_path / CACHE_FILE
    _scan(songs, cache)
    services = Services(settings=Settings(), dirs=UserDirs(tmp_path / "config", tmp_path))
    services.load_songs([songs])
    song = services.songs[1]
    _break_in_place(song.simfile_path, b"\0\0 binary garbage")
    with pytest.raises(SongLoadError) as caught:
        song.charts[0].load()
    message = str(caught.value)
    assert message.startswith(str(song.simfile_path)) and "\n" not in message and "binary data" in message
    assert services.read_song(song.folder) is None
    assert [s.title for s in services.songs] == ["Song 0", "Song 2", "Song 3"]
    assert [b.folder for b in services.broken] == [song.folder]
    assert services.songs[0].charts[0].load().notes is not None  # the others still play


def test_a_chart_whose_steps_changed_since_it_was_listed_says_so(tmp_path: Path) -> None:
    songs, cache = _library(tmp_path), tmp_path / CACHE_FILE
    _scan(songs, cache)
    song = _scan(songs, cache).results()[0][0]
    original = song.simfile_path.read_bytes()
    _break_in_place(song.simfile_path, original.replace(b"1000\n0100", b"0100\n1000", 1))  # the Hard chart's
    hard = next(i for i, chart in enumerate(song.charts) if chart.difficulty == "Hard")
    with pytest.raises(SongLoadError, match="the steps changed since the song list was read"):
        song.charts[hard].load()
    again = read_song(song.folder, [songs], cache, [])
    assert not isinstance(again, BrokenSong) and again.charts[hard].load().digest != song.charts[hard].digest


def test_services_fill_the_song_list_in_the_background(tmp_path: Path) -> None:
    songs = _library(tmp_path, 6)
    services = Services(settings=Settings(), dirs=UserDirs(tmp_path / "config", tmp_path / "data"))
    services.load_songs([songs], background=True)
    deadline = time.monotonic() + 30
    while services.scan is not None and time.monotonic() < deadline:
        services.poll_songs()
        time.sleep(0.01)
    assert services.scan is None and services.generation >= 1
    assert [s.title for s in services.songs] == [f"Song {i}" for i in range(6)]
    assert (tmp_path / "data" / CACHE_FILE).is_file()


def test_a_background_scan_stopped_early_keeps_what_it_read(tmp_path: Path) -> None:
    from game.bench.library import build_library

    songs, cache = tmp_path / "Songs", tmp_path / CACHE_FILE
    build_library(songs, 200)
    scan = LibraryScan([songs], cache, workers=0).start()
    while scan.progress.read == 0:
        time.sleep(0.005)
    assert scan.stop() and scan.progress.finished
    read = scan.progress.read
    assert 0 < read < 200 and len(_rows(cache)) == read
    assert _scan(songs, cache).progress.read == 200 - read


def test_a_cache_that_cannot_be_written_is_one_line_and_the_songs_still_list(tmp_path: Path) -> None:
    songs = _library(tmp_path)
    (tmp_path / "a file").write_text("in the way")
    scan = _scan(songs, tmp_path / "a file" / CACHE_FILE)
    assert len(scan.warnings) == 1 and "cannot use the song cache" in scan.warnings[0]
    assert len(scan.results()[0]) == 4 and (tmp_path / "a file").read_text() == "in the way"


def test_a_cache_locked_by_another_game_is_left_alone(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from game.chart import song_cache

    songs, cache = _library(tmp_path), tmp_path / CACHE_FILE
    _scan(songs, cache)
    before = cache.read_bytes()

    def busy(path: Path, version: str) -> sqlite3.Connection:
        error = sqlite3.OperationalError("database is locked")
        error.sqlite_errorname = "SQLITE_BUSY"
        raise error

    monkeypatch.setattr(song_cache, "_connect", busy)
    scan = _scan(songs, cache)
    assert len(scan.warnings) == 1 and "database is locked" in scan.warnings[0]
    assert cache.read_bytes() == before and not list(tmp_path.glob("*.corrupt-*"))
    assert len(scan.results()[0]) == 4
