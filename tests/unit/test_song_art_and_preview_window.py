"""StepMania's choices a song folder leaves to the game: where the preview starts (#SAMPLESTART missing, or
running past the music) and which images are the banner and the background (#BANNER/#BACKGROUND, else the
folder's images by name, then by size); and a song chosen as ``pack/song`` when two packs hold its name."""

from __future__ import annotations

from pathlib import Path

import pytest
from PIL import Image

from game.chart.library import find_song, same_name, scan_songs
from game.chart.loader import load_song
from game.chart.preview_window import DEFAULT_SAMPLE_LENGTH, sample_window
from game.chart.song_images import song_images
from game.chart.timing import TimingMap
from tests.unit.simfile_factory import ChartSpec, note_rows, sm_text, stream, write_song

TIMING = TimingMap(0.0, [(0.0, 120.0)])  # 2 beats a second: beat 100 is at 50 s


@pytest.mark.parametrize(("start", "length", "music", "expected"), [
    (20.0, 10.0, 180.0, (20.0, 10.0)),  # given and inside the music: kept
    (0.0, 12.0, 180.0, (50.0, 12.0)),  # missing (0): beat 100
    (175.0, 12.0, 180.0, (50.0, 12.0)),  # running past the end: beat 100
    (5.0, 0.0, 180.0, (50.0, DEFAULT_SAMPLE_LENGTH)),  # a length of 0: beat 100, for 12 s
    (0.0, -3.0, 180.0, (50.0, DEFAULT_SAMPLE_LENGTH)),
])
def test_the_preview_window_as_stepmania_places_it(start, length, music, expected) -> None:
    assert sample_window(start, length, music, TIMING, 170.0) == pytest.approx(expected)


def test_a_song_too_short_for_beat_100_previews_from_half_its_last_beat_back_to_a_measure() -> None:
    # The last note at 41 s is beat 82: half is 41, back to its measure: beat 40, at 20 s.
    assert sample_window(0.0, 12.0, 45.0, TIMING, 41.0) == pytest.approx((20.0, 12.0))
    assert sample_window(0.0, 12.0, 10.0, TIMING, 9.0) == pytest.approx((4.0, 12.0))  # beat 18 -> 9 -> 8


def test_the_loader_places_a_missing_sample_start(tmp_path: Path) -> None:
    text = sm_text([ChartSpec(note_rows(stream(40, step=2)))])  # the last note on beat 78, at 39 s (120 BPM)
    song = load_song(write_song(tmp_path, "s", text, audio_seconds=45.0))
    # Beat 100 (50 s) is past the 45 s of music: half of beat 78 is 39, back to its measure: beat 36, at 18 s.
    assert (song.sample_start, song.sample_length) == pytest.approx((18.0, 12.0))


def _image(path: Path, size: tuple[int, int]) -> Path:
    Image.new("RGB", size, (200, 40, 90)).save(path)
    return path


def test_tags_first_then_names_then_sizes(tmp_path: Path) -> None:
    files = [_image(tmp_path / name, size) for name, size in (
        ("abnormal.png", (640, 480)), ("cover bn.png", (300, 100)), ("jacket.png", (640, 640)),
        ("nightbg.jpg", (1280, 720)), ("title.png", (800, 200)), ("wide.png", (900, 200)))]
    tagged = {"banner": files[5]}
    assert song_images(sorted(files), tagged) == (files[5], files[3])  # #BANNER; background by its name
    assert song_images(sorted(files), {}) == (files[1], files[3])  # " bn": the banner, not "abnormal"
    # No name says which: by size, in folder order; the jacket (by its name) is never taken.
    plain = [_image(tmp_path / name, size) for name, size in (
        ("a jacket.png", (1024, 1024)), ("b.png", (1920, 1080)), ("c.png", (256, 80)), ("d.png", (100, 40)))]
    assert song_images(plain, {}) == (plain[2], plain[1])
    wide = _image(tmp_path / "e.png", (1000, 300))  # 320x240 or more: the background, if there is none yet
    assert song_images([wide], {}) == (None, wide)
    named = _image(tmp_path / "f-background.png", (1280, 720))  # there is one: over twice as wide, the banner
    assert song_images([wide, named], {}) == (wide, named)
    assert song_images([], {}) == (None, None)


def test_an_unreadable_image_is_passed_over_and_a_huge_one_is_classified_by_its_header(tmp_path: Path) -> None:
    broken = tmp_path / "a.png"
    broken.write_bytes(b"\x89PNG\r\n\x1a\nnot an image")
    big = _image(tmp_path / "b.png", (640, 480))
    assert song_images([broken, big], {}) == (None, big)


def test_the_loader_finds_the_folder_images_and_the_record_keeps_them(tmp_path: Path) -> None:
    text = sm_text([ChartSpec(note_rows(stream(8)))], BANNER="missing.png")
    folder = write_song(tmp_path / "Pack", "s", text, audio_seconds=2.0)
    _image(folder / "s-bg.png", (640, 480))
    _image(folder / "s banner.png", (512, 160))
    song = load_song(folder)
    assert (song.banner, song.background) == (folder / "s banner.png", folder / "s-bg.png")  # #BANNER not there
    listed = scan_songs([tmp_path], tmp_path / "cache.sqlite3")[0]
    cached = scan_songs([tmp_path], tmp_path / "cache.sqlite3")[0]  # listed from the song cache's record
    assert [(s.banner, s.background) for s in listed + cached] == [(song.banner, song.background)] * 2


def test_a_song_of_a_bundled_name_in_its_own_pack_is_found_as_pack_slash_song(tmp_path: Path) -> None:
    text = sm_text([ChartSpec(note_rows(stream(8)))])
    bundled = write_song(tmp_path / "Cam2Dance", "NightCircuit", text.replace("Test Song", "Night Circuit"))
    charted = write_song(tmp_path / "Autochart", "NightCircuit", text.replace("Test Song", "Night Circuit"))
    songs = scan_songs([tmp_path])[0]
    assert [s.folder for s in songs] == [charted, bundled]  # each in its own pack, packs in order
    assert find_song(songs, "Autochart/NightCircuit").folder == charted
    assert find_song(songs, "cam2dance/nightcircuit").folder == bundled
    assert find_song(songs, "Cam2Dance/Night").folder == bundled  # part of a name, inside the pack
    assert find_song(songs, "Cam2Dance\\Night Circuit").folder == bundled
    assert find_song(songs, "NightCircuit").folder == charted  # a bare name: the first, as before
    assert find_song(songs, "Nowhere/NightCircuit") is None  # no such pack: the whole name is tried, in vain
    assert find_song(songs, "AC/DC") is None
    assert [s.folder for s in same_name(songs, songs[1])] == [bundled, charted]
