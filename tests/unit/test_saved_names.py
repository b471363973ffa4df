"""Song folders named in Shift-JIS bytes (old packs unzipped on Linux) and saved text with lone surrogates: the
names shown are printable, the files and score keys keep the real bytes."""

from __future__ import annotations

import io
import json
import os
from pathlib import Path

import numpy as np
import pytest
import soundfile

from game.chart.library import find_song, scan_songs
from game.config import Settings
from game.input import AutoplaySource, load_replay
from game.names import printable
from game.scores import SCORES_FILE, ScoreBook
from game.services import UserDirs
from tests.unit.simfile_factory import ChartSpec, note_rows, sm_text, stream

NAME = "テスト曲"
RAW = NAME.encode("cp932")  # b'\x83e\x83X\x83g\x8b\xc8': not UTF-8
BROKEN = "壊れた".encode("cp932")


def bytes_folder(parent: Path, raw: bytes) -> Path:
    """A real folder whose name is ``raw`` (bytes that are not UTF-8), as Python names it."""
    os.mkdir(os.fsencode(parent) + b"/" + raw)
    return Path(os.fsdecode(os.fsencode(parent) + b"/" + raw))


def put_silence(folder: Path, name: str = "song.ogg") -> None:
    """Two seconds of silent OGG inside ``folder`` (through an open file: soundfile encodes str paths strictly)."""
    with open(folder / name, "wb") as f:
        soundfile.write(f, np.zeros(16000, dtype=np.float32), 8000, format="OGG", subtype="VORBIS")


@pytest.fixture
def library(tmp_path: Path) -> Path:
    """``songs/Pack/<Shift-JIS name>/`` with a simfile without #TITLE, and a broken one in a Shift-JIS folder."""
    pack = tmp_path / "songs" / "Pack"
    pack.mkdir(parents=True)
    good = bytes_folder(pack, RAW)
    (good / "chart.sm").write_text(sm_text([ChartSpec(note_rows(stream(8)), "Hard", 7)], TITLE=None))
    put_silence(good)
    broken = bytes_folder(pack, BROKEN)
    (broken / "chart.sm").write_text("#TITLE:x;\n#NOTES:\n dance-single:\n")
    return tmp_path / "songs"


def utf8(text: str) -> str:
    """``text`` written through a strict UTF-8 stream, as a terminal's stdout would (raises if it cannot)."""
    stream = io.TextIOWrapper(io.BytesIO(), encoding="utf-8", errors="strict")
    stream.write(text)
    stream.flush()
    return text


def test_names_are_shown_printable_and_files_keep_their_bytes(library: Path) -> None:
    songs, broken = scan_songs([library])
    assert len(songs) == 1 and len(broken) == 1
    song = songs[0]
    assert os.fsencode(song.folder.name) == RAW and song.simfile_path.is_file()  # the real folder
    assert song.title == song.display_name == NAME  # shown as the Shift-JIS it is (no #TITLE: the folder)
    for line in (song.title, song.artist, song.display_name, *song.warnings, broken[0].reason,
                 broken[0].display_name):
        utf8(line)
    assert broken[0].display_name == "壊れた" and "壊れた" in broken[0].reason
    assert find_song(songs, NAME) is song and find_song(songs, song.name) is song


def test_music_of_a_shift_jis_folder_is_read_and_played(library: Path) -> None:
    from game.audio.music import MusicPlayer

    song = scan_songs([library])[0][0]
    assert not [w for w in song.warnings if "length" in w], song.warnings  # soundfile read the real path
    assert song.length_s >= 2.0
    player = MusicPlayer.open()
    try:
        if player.available:
            player.load(song.music_path)  # SDL opens the real bytes
    finally:
        player.close()


class _App:
    """What ``load_song_music`` uses of the app: the music player, the settings and the message line."""

    def __init__(self, music: object) -> None:
        self.music, self.settings, self.lines = music, Settings(), []

    def notify(self, message: str) -> None:
        self.lines.append(utf8(message))


def test_cannot_play_the_music_message_is_printable(library: Path) -> None:
    from game.audio.music import MusicPlayer
    from game.plays import demo_command, load_song_music

    song = scan_songs([library])[0][0]
    song.music_path.write_bytes(b"not audio at all " * 64)  # a real file the decoder refuses
    player = MusicPlayer.open()
    try:
        if not player.available:
            pytest.skip("no audio driver")
        app = _App(player)
        load_song_music(app, song)
    finally:
        player.close()
    assert len(app.lines) == 1 and "cannot play the music" in app.lines[0] and NAME in app.lines[0]
    utf8(demo_command(Path("r.jsonl"), song, song.charts[0]))


def test_scores_of_a_shift_jis_folder_are_kept_and_reload(library: Path, tmp_path: Path) -> None:
    song = scan_songs([library])[0][0]
    chart = song.charts[0]
    dirs = UserDirs(tmp_path / "config", tmp_path / "data")
    book = ScoreBook.load(dirs)
    report = {"grade": "A", "score_percent": 90.0, "max_combo": 8, "judgments": {"W1": 8}}
    assert book.add(song, chart, report, AutoplaySource(chart.notes).poll(1e9)) == 1
    assert not book.warnings, book.warnings
    (dirs.data / SCORES_FILE).read_bytes().decode("utf-8")  # strict UTF-8 on disk
    again = ScoreBook.load(dirs)
    assert not again.warnings and again.top(song, chart) == book.top(song, chart)
    replay = load_replay(again.replay_path(again.top(song, chart)[0]))
    assert os.fsencode(replay.header.song) == RAW  # the header names the real folder, byte for byte


def test_a_scores_file_with_lone_surrogates_loads_and_saves(tmp_path: Path) -> None:
    """Valid JSON may hold "\\ud800": it is text to show made printable, a key kept as it is."""
    dirs = UserDirs(tmp_path / "config", tmp_path / "data")
    dirs.data.mkdir(parents=True)
    entry = {"grade": "\ud800A", "percent": 50.0, "judgments": {"W\udc831": 3}, "max_combo": 3,
             "date": "2024-01-01T00:00:00+00:00", "replay": "r.jsonl"}
    key = "Pack/\udc83e\ud800|Hard||0123456789abcdef"
    document = {"format": "cam2dance-scores", "version": 1, "charts": {key: [entry]}}
    (dirs.data / SCORES_FILE).write_text(json.dumps(document), encoding="ascii")  # \\u escapes: valid JSON
    book = ScoreBook.load(dirs)
    assert not book.warnings, book.warnings
    (kept,) = book.tables[key]
    assert kept.grade == printable("\ud800A") == "\ufffdA" and list(kept.judgments) == ["W\ufffd1"]
    book.save()
    (dirs.data / SCORES_FILE).read_bytes().decode("utf-8")
    assert list(ScoreBook.load(dirs).tables) == [key]
