"""Song select's wheel: packs as sections in the library's order, the other sorts and their sections, the search,
section jumps, and the score book's latest play of each song."""

from __future__ import annotations

import dataclasses
from datetime import UTC, datetime
from pathlib import Path

import pytest

from game.chart.library import library_key, scan_songs
from game.chart.song import Song
from game.paths import BUNDLED_SONGS
from game.scores import ScoreBook, ScoreEntry, chart_key
from game.screens.song_wheel import NO_PACK, SORTS, build_wheel, haystacks, song_key, top_meter


@pytest.fixture(scope="module")
def bundled() -> list[Song]:
    return scan_songs([BUNDLED_SONGS])[0]


def _library(bundled: list[Song]) -> tuple[list[Song], list]:
    """Nine songs in three packs (one song lying right in the songs folder), in library order."""
    specs = [("", "Loose", "zed", 90.0), ("Beta", "alpha", "Mia", 180.0), ("Beta", "Echo", "", 128.0),
             ("Beta", "11 Steps", "Ann", 140.0), ("Alpha Pack", "Night", "Zoe", 150.0),
             ("Alpha Pack", "Dawn", "ann", 128.0), ("Alpha Pack", "Zulu", "Bob", 0.0),
             ("Cam2Dance", "Night", "Ann", 150.0), ("Cam2Dance", "Ümlaut", "Émile", 200.0)]
    songs, keys = [], []
    for i, (pack, title, artist, bpm) in enumerate(specs):
        folder = Path("/songs") / pack / f"f{i}" if pack else Path("/songs") / f"f{i}"
        song = dataclasses.replace(bundled[i % 3], title=title, artist=artist, folder=folder, bpm_range=(bpm, bpm))
        songs.append(song)
        keys.append(library_key(song, pack))
    order = sorted(range(len(songs)), key=lambda i: keys[i])
    return [songs[i] for i in order], [keys[i] for i in order]


def _titles(wheel) -> list[str]:
    return [song.title for song in wheel.songs]


def test_the_pack_sort_keeps_the_library_order_with_a_header_row_per_pack(bundled) -> None:
    songs, keys = _library(bundled)
    wheel = build_wheel(songs, keys, "pack")
    assert wheel.songs == songs
    assert wheel.labels == [NO_PACK, "Alpha Pack", "Beta", "Cam2Dance"]
    assert wheel.starts == [0, 1, 4, 7]
    assert wheel.rows == [-1, 0, -2, 1, 2, 3, -3, 4, 5, 6, -4, 7, 8]
    assert [wheel.row_of(i) for i in range(len(songs))] == [1, 3, 4, 5, 7, 8, 9, 11, 12]
    assert [wheel.size_of(k) for k in range(4)] == [1, 3, 3, 2]
    assert [wheel.section_of(i) for i in range(len(songs))] == [0, 1, 1, 1, 2, 2, 2, 3, 3]


def test_section_jumps_go_to_the_next_pack_and_back_to_this_one_first_wrapping(bundled) -> None:
    wheel = build_wheel(*_library(bundled), "pack")
    assert [wheel.next_section(i, 1) for i in (0, 1, 2, 7, 8)] == [1, 4, 4, 0, 0]
    assert [wheel.next_section(i, -1) for i in (0, 1, 2, 4, 8)] == [7, 0, 1, 1, 7]


def test_each_sort_orders_the_songs_and_names_its_sections(bundled) -> None:
    songs, keys = _library(bundled)
    title = build_wheel(songs, keys, "title")
    # case-folded code points, as the library sorts titles (accented letters after "z")
    assert _titles(title) == ["11 Steps", "alpha", "Dawn", "Echo", "Loose", "Night", "Night", "Zulu", "Ümlaut"]
    assert title.labels == ["0-9", "A", "D", "E", "L", "N", "Z", "Ü"]
    artist = build_wheel(songs, keys, "artist")
    assert [s.artist for s in artist.songs] == ["Ann", "ann", "Ann", "Bob", "Mia", "zed", "Zoe", "Émile", ""]
    assert artist.labels == ["A", "B", "M", "Z", "É", "Unknown artist"]
    bpm = build_wheel(songs, keys, "bpm")
    assert [s.bpm_range[1] for s in bpm.songs] == [0.0, 90.0, 128.0, 128.0, 140.0, 150.0, 150.0, 180.0, 200.0]
    assert bpm.labels == ["BPM unknown", "90-99 BPM", "120-129 BPM", "140-149 BPM", "150-159 BPM", "180-189 BPM",
                          "200-209 BPM"]
    level = build_wheel(songs, keys, "level")
    meters = [top_meter(s) for s in level.songs]
    assert meters == sorted(meters) and level.labels == [f"Level {m}" for m in sorted(set(meters))]
    for sort in SORTS:  # every sort shows every song once, each section's songs after its header
        wheel = build_wheel(songs, keys, sort)
        assert sorted(map(id, wheel.songs)) == sorted(map(id, songs))
        assert len(wheel.rows) == len(songs) + len(wheel.labels)


def test_recently_played_puts_the_latest_play_first_and_the_unplayed_after(bundled, tmp_path: Path) -> None:
    songs, keys = _library(bundled)
    book = ScoreBook(tmp_path)
    for song, chart, date in ((songs[5], 0, "2024-03-01T10:00:00+00:00"), (songs[2], 0, "2025-01-02T10:00:00+00:00"),
                              (songs[5], 1, "2023-01-01T00:00:00")):  # an old play without a zone: read as UTC
        key = chart_key(song, song.charts[chart])
        book.tables.setdefault(key, []).append(ScoreEntry("A", 90.0, {}, 10, date, "r.jsonl"))
    played = book.last_played()
    assert played == {song_key(songs[5]): datetime(2024, 3, 1, 10, tzinfo=UTC),
                      song_key(songs[2]): datetime(2025, 1, 2, 10, tzinfo=UTC)}
    wheel = build_wheel(songs, keys, "recent", played=played)
    assert wheel.songs[:2] == [songs[2], songs[5]]
    assert wheel.songs[2:] == [s for i, s in enumerate(songs) if i not in (2, 5)], "the rest keep the library order"
    assert wheel.labels[-1] == "Not played yet" and all(label.startswith("Played 20") for label in wheel.labels[:-1])
    assert build_wheel(songs, keys, "recent").labels == ["Not played yet"]


def test_the_search_keeps_songs_whose_title_or_artist_holds_every_word(bundled) -> None:
    songs, keys = _library(bundled)
    hay = haystacks(songs)
    assert _titles(build_wheel(songs, keys, "pack", "night", hay)) == ["Night", "Night"]
    assert build_wheel(songs, keys, "pack", "night", hay).labels == ["Alpha Pack", "Cam2Dance"]
    assert _titles(build_wheel(songs, keys, "title", "ANN", hay)) == ["11 Steps", "Dawn", "Night"]  # artists
    assert _titles(build_wheel(songs, keys, "pack", "night  zoe", hay)) == ["Night"]  # every word, any order
    assert _titles(build_wheel(songs, keys, "pack", "ümla", hay)) == ["Ümlaut"]
    assert _titles(build_wheel(songs, keys, "pack", "émile ÜMLAUT", None)) == ["Ümlaut"]
    empty = build_wheel(songs, keys, "pack", "nothing like it", hay)
    assert empty.songs == [] and empty.rows == [] and empty.next_section(0, 1) == 0
    assert build_wheel(songs, keys, "pack", "   ", hay).songs == songs, "spaces alone search nothing"
