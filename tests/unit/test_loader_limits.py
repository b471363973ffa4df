"""load_song against hostile numbers, sizes and links (issue 14): one SongLoadError line naming the file and
the field, note times finite, monotone and judgeable, and bounded time and message length."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest

from game.chart.library import scan_songs
from game.chart.loader import SongLoadError, load_song
from game.chart.notes import NoteKind
from tests.unit.simfile_factory import ChartSpec, note_rows, sm_text, ssc_text, stream, write_silence, write_song

HUGE = "1" * 400  # an integer float() of which overflows


def _sm(notes: int = 16, **tags: object) -> str:
    return sm_text([ChartSpec(note_rows(stream(notes)))], **tags)


def _error(folder: Path) -> str:
    with pytest.raises(SongLoadError) as info:
        load_song(folder)
    message = str(info.value)
    simfile = next(p for p in folder.iterdir() if p.suffix in (".sm", ".ssc"))
    assert message.startswith(f"{simfile}: ") and "\n" not in message, message
    assert len(message) - len(str(simfile)) <= 260, f"message of {len(message)} characters"
    return message


# -- item 3: every number from the simfile is checked, huge ones included ------------------------------------

NUMBERS = {
    "beat 1e309": ({"BPMS": "0=150,1e309=150"}, "#BPMS"),
    "bpm 1e309": ({"BPMS": "0=150,4=1e309"}, "#BPMS"),
    "huge int beat": ({"BPMS": f"0=150,{HUGE}=150"}, "#BPMS"),
    "huge int bpm": ({"BPMS": f"0={HUGE}"}, "#BPMS"),
    "nan bpm": ({"BPMS": "0=nan"}, "#BPMS"),
    "inf stop": ({"STOPS": "2=inf"}, "#STOPS"),
    "huge stop beat": ({"STOPS": f"{HUGE}=1"}, "#STOPS"),
    "huge stop": ({"STOPS": "2=-1e308"}, "#STOPS"),
    "huge delay": ({"DELAYS": "2=1e300"}, "#DELAYS"),
    "nan warp": ({"WARPS": "2=nan"}, "#WARPS"),
    "huge warp beat": ({"WARPS": "1e309=1"}, "#WARPS"),
    "huge offset": ({"OFFSET": "1e309"}, "#OFFSET"),
    "huge int offset": ({"OFFSET": HUGE}, "#OFFSET"),
    "nan fakes": ({"FAKES": "2=nan"}, "#FAKES"),
}


@pytest.mark.parametrize(("tags", "field"), NUMBERS.values(), ids=NUMBERS.keys())
def test_huge_and_non_finite_timing_numbers_name_the_field(tmp_path: Path, tags: dict, field: str) -> None:
    message = _error(write_song(tmp_path, "s", _sm(**tags)))
    assert field in message, message


def test_split_timing_numbers_name_the_chart_and_field(tmp_path: Path) -> None:
    charts = [ChartSpec(note_rows(stream(8)), "Hard", timing={"BPMS": "0=150", "STOPS": f"2={HUGE}"})]
    message = _error(write_song(tmp_path, "s", ssc_text(charts), suffix=".ssc"))
    assert "Hard chart: #STOPS" in message, message


@pytest.mark.parametrize("beat", ["1e-9999999", "1e-99999999"])
def test_a_beat_written_with_a_huge_exponent_loads_at_once(tmp_path: Path, beat: str) -> None:
    """simfile's Beat parses text into an exact Fraction: 1e-99999999 takes minutes and gigabytes there."""
    start = time.perf_counter()
    song = load_song(write_song(tmp_path, "s", _sm(BPMS=f"0=120,{beat}=150")))
    assert time.perf_counter() - start < 2.0
    assert song.charts[0].timing.bpms == ((0.0, 120.0), (0.0, 150.0))


def test_soft_numbers_warn_and_fall_back(tmp_path: Path) -> None:
    song = load_song(write_song(tmp_path, "s", _sm(SAMPLESTART=HUGE, SAMPLELENGTH="1e309", DISPLAYBPM=HUGE)))
    plain = load_song(write_song(tmp_path, "plain", _sm()))  # no sample tags: StepMania's own preview window
    assert (song.sample_start, song.sample_length) == (plain.sample_start, plain.sample_length)
    assert song.sample_length == 12.0 and song.bpm_range == (120.0, 120.0)
    assert len(song.warnings) == 2 and all(len(w) < 200 for w in song.warnings), song.warnings
    assert any("#SAMPLESTART" in w for w in song.warnings) and any("#SAMPLELENGTH" in w for w in song.warnings)


@pytest.mark.parametrize("meter", [HUGE, "1e309", "nan", "-4"])
def test_a_meter_that_is_not_a_sane_number_is_zero(tmp_path: Path, meter: str) -> None:
    text = sm_text([ChartSpec(note_rows(stream(8)), meter=meter)])  # type: ignore[arg-type]
    assert load_song(write_song(tmp_path, "s", text)).charts[0].meter == 0


# -- item 9: negative stops the way StepMania reads them; note times stay monotone and judgeable -------------

def _judged(song) -> np.ndarray:
    return song.charts[0].notes.kind != NoteKind.FAKE


def test_a_negative_stop_is_a_warp_of_its_length(tmp_path: Path) -> None:
    """StepMania: a stop of -1 s at 120 BPM warps over the 2 beats it owes; the rest plays on time."""
    song = load_song(write_song(tmp_path, "s", _sm(notes=16, STOPS="2=-1")))
    notes = song.charts[0].notes
    assert (np.diff(notes.time) >= 0).all()
    warped = notes.beat[notes.kind == NoteKind.FAKE]
    assert warped.tolist() == [2.0, 2.5, 3.0, 3.5]
    later = notes.beat >= 4
    np.testing.assert_allclose(notes.time[later], (notes.beat[later] - 2.0) * 0.5)


def test_a_negative_stop_longer_than_the_chart_warps_the_rest(tmp_path: Path) -> None:
    """-1e4 s at 120 BPM owes 20000 beats: as in StepMania every later note is warped over, none is left
    judgeable at one instant."""
    song = load_song(write_song(tmp_path, "s", _sm(notes=64, STOPS="2=-10000")))
    notes = song.charts[0].notes
    assert np.isfinite(notes.time).all() and (np.diff(notes.time) >= 0).all()
    assert notes.beat[_judged(song)].tolist() == [0.0, 0.5, 1.0, 1.5]


def test_a_chart_left_with_nothing_to_hit_is_skipped(tmp_path: Path) -> None:
    text = sm_text([ChartSpec(note_rows(stream(16)), "Hard"), ChartSpec(note_rows(stream(16, start_beat=4)), "Easy")],
                   STOPS="2=-10000")
    song = load_song(write_song(tmp_path, "s", text))
    assert [c.difficulty for c in song.charts] == ["Hard"]
    assert any("Easy chart" in w and "nothing" in w for w in song.warnings), song.warnings


def test_notes_more_than_a_day_into_the_song_are_refused(tmp_path: Path) -> None:
    message = _error(write_song(tmp_path, "s", _sm(BPMS="0=120,4=0.0001")))
    assert "more than a day" in message, message


def test_negative_delays_are_ignored_as_in_stepmania(tmp_path: Path) -> None:
    plain = load_song(write_song(tmp_path, "a", _sm()))
    negative = load_song(write_song(tmp_path, "b", _sm(DELAYS="2=-1,3=-1000")))
    np.testing.assert_array_equal(plain.charts[0].notes.time, negative.charts[0].notes.time)
    assert _judged(negative).all()


# -- item 9: one rule for files through links; #MUSIC refusals say why ----------------------------------------

def test_a_simfile_linked_from_outside_the_song_folder_is_refused(tmp_path: Path) -> None:
    elsewhere = write_song(tmp_path / "elsewhere", "Real", _sm())
    folder = tmp_path / "songs" / "Linked"
    folder.mkdir(parents=True)
    write_silence(folder / "song.ogg")
    (folder / "Linked.sm").symlink_to(elsewhere / "Real.sm")
    assert "outside the song folder" in _error(folder)
    (folder / "Linked.sm").unlink()
    (folder / "inside.sm").write_text(_sm())
    (folder / "Linked.sm").symlink_to(folder / "inside.sm")  # a link inside the folder is fine
    assert load_song(folder).charts


@pytest.mark.parametrize("music", ["../../elsewhere.ogg", "../song.ogg"])
def test_a_refused_music_path_says_it_points_outside(tmp_path: Path, music: str) -> None:
    write_silence(tmp_path / "elsewhere.ogg")
    write_silence(tmp_path / "songs" / "song.ogg") if (tmp_path / "songs").exists() else None
    folder = write_song(tmp_path / "songs", "Song", _sm(MUSIC=music), audio=None)
    song = load_song(folder)
    assert song.music_path is None
    assert not any("not found" in w for w in song.warnings), song.warnings
    _, broken = scan_songs([tmp_path / "songs"])
    assert len(broken) == 1 and "outside the song folder" in broken[0].reason, broken[0].reason


def test_a_refused_music_path_with_one_audio_file_uses_it_and_says_why(tmp_path: Path) -> None:
    folder = write_song(tmp_path, "Song", _sm(MUSIC="../../etc/passwd"))
    song = load_song(folder)
    assert song.music_path == folder / "song.ogg"
    assert song.warnings == ("#MUSIC '../../etc/passwd' leads outside the song folder; using song.ogg",)


# -- item 10: bounded time and message length ----------------------------------------------------------------

@pytest.mark.parametrize("tag", [b"#:;", b"#A:;\n"])
def test_two_hundred_thousand_empty_tags_are_refused_at_once(tmp_path: Path, tag: bytes) -> None:
    folder = write_song(tmp_path, "s", _sm().encode() + tag * 200_000)
    start = time.perf_counter()
    message = _error(folder)
    assert time.perf_counter() - start < 1.0
    assert "tags and separators" in message, message


def test_a_dense_line_is_refused_before_the_parser_spends_seconds_on_it(tmp_path: Path) -> None:
    """msdparser copies the rest of a line for every token: 30,000 separators on one long line is quadratic."""
    folder = write_song(tmp_path, "s", _sm().encode() + b"#ATTACKS:" + b"TIME=1.000:" * 30_000 + b";\n")
    start = time.perf_counter()
    message = _error(folder)
    assert time.perf_counter() - start < 1.0
    assert "line" in message and "separators" in message, message


def test_a_simfile_over_the_size_budget_is_refused_unread(tmp_path: Path) -> None:
    folder = write_song(tmp_path, "s", _sm().encode() + b"// padding\n" * 500_000)
    start = time.perf_counter()
    message = _error(folder)
    assert time.perf_counter() - start < 1.0
    assert "MB" in message and "limit" in message, message


def test_three_thousand_tags_on_lines_of_their_own_still_load(tmp_path: Path) -> None:
    """Dense but inside the budgets (9,000 separators, over four times a 50-chart pack's): loads."""
    folder = write_song(tmp_path, "s", _sm().encode() + b"#A:;\n" * 3_000)
    assert load_song(folder).charts


def test_a_file_at_the_tag_budget_costs_about_what_a_real_song_does(tmp_path: Path) -> None:
    """Issue 19: the worst file the budget lets through reads in the time of a few real songs, not seconds."""
    plain = write_song(tmp_path / "a", "s", _sm())
    dense = write_song(tmp_path / "b", "s", _sm().encode() + b"#A:;\n" * 3_900)  # 11,700 separators
    def best(folder: Path) -> float:
        times = []
        for _ in range(5):
            start = time.perf_counter()
            load_song(folder)
            times.append(time.perf_counter() - start)
        return min(times)
    assert best(dense) < max(0.02, 5 * best(plain))


def test_a_long_line_with_few_separators_still_loads(tmp_path: Path) -> None:
    """Old files write #BPMS on one line: 5,000 changes (100 kB, three separators) are a real simfile."""
    bpms = ",".join(f"{beat}.000={120 + beat % 7}.000" for beat in range(5000))
    song = load_song(write_song(tmp_path, "s", _sm(BPMS=bpms)))
    assert len(song.charts[0].timing.bpms) == 5000


def test_a_huge_empty_row_is_read_as_its_first_four_columns(tmp_path: Path) -> None:
    """Issue 16: a 3 MB row of zeros is a row wider than the stepstype: StepMania reads its first 4 characters,
    so the song loads, with one short warning that does not echo the row."""
    song = load_song(write_song(tmp_path, "s", sm_text([ChartSpec(f"1000\n{'0' * 3_000_000}\n0000\n0000")])))
    assert len(song.charts[0].notes) == 1
    assert song.warnings == ("Hard chart: 1 row(s) wider than 4 columns: their first 4 characters are read "
                             "(as StepMania does)",)


@pytest.mark.parametrize(("row", "reason"), [("1" * 3_000_000, "notes"), ("1" * 10_000_000, "MB")])
def test_a_huge_note_row_is_not_echoed(tmp_path: Path, row: str, reason: str) -> None:
    """A 3 MB row full of notes is past the note budget; at 10 MB it is refused by the size budget, unread."""
    folder = write_song(tmp_path, "s", sm_text([ChartSpec(f"1000\n{row}\n0000\n0000")]))
    message = _error(folder)
    assert reason in message, message[:300]
    _, broken = scan_songs([tmp_path])
    assert len(broken[0].reason) < 400


def test_a_long_field_value_is_cut_in_the_message(tmp_path: Path) -> None:
    message = _error(write_song(tmp_path, "s", _sm(BPMS="0=" + "x" * 100_000)))
    assert "#BPMS" in message, message


def test_more_notes_than_any_real_simfile_are_refused_before_they_are_read(tmp_path: Path) -> None:
    """Grouping notes costs ~15 us a note: 780,000 notes fit in 4 MB and took 13 s. The note budget refuses
    them at once; a chart of 20,000 notes (a long marathon) still loads."""
    rows = "\n,\n".join(["1000\n0100\n0010\n0001"] * 55_000)  # 220,000 notes in 1.2 MB
    folder = write_song(tmp_path, "s", sm_text([ChartSpec(rows)], BPMS="0=600"))
    start = time.perf_counter()
    message = _error(folder)
    assert time.perf_counter() - start < 1.0
    assert "220,000 notes" in message and "limit" in message, message
