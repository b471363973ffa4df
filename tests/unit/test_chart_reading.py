"""Issue 16, rule 9: charts read as StepMania 5 reads them, each adjustment one song warning, never a rejection.

StepMania's rules (NoteDataUtil::LoadFromSMNoteDataString, NotesLoaderSSC, NotesLoaderSM): a row wider than the
stepstype gives its first 4 characters; an unknown character is an empty column; a hold head without a tail is
removed; every row lies on the grid of 48 rows a beat; .ssc drops BPMs and stops that are not positive, .sm turns
negative ones into warps (to the end when a negative BPM never ends).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from game.chart.loader import load_song
from game.chart.notes import NoteKind
from tests.unit.simfile_factory import ChartSpec, sm_text, ssc_text, write_song

MEASURE = "1000\n0100\n0010\n0001"  # quarter notes on the four panels


def _load(tmp_path: Path, notes: str, suffix: str = ".sm", **tags: str):
    writer = sm_text if suffix == ".sm" else ssc_text
    return load_song(write_song(tmp_path, "s", writer([ChartSpec(notes)], **tags), suffix=suffix))


def _kinds(chart) -> list[str]:
    return [NoteKind(k).name for k in chart.notes.kind]


@pytest.mark.parametrize("suffix", [".sm", ".ssc"])
def test_a_row_wider_than_four_columns_gives_its_first_four(tmp_path: Path, suffix: str) -> None:
    song = _load(tmp_path, "10001\n01000000\n0010\n00011", suffix)
    chart = song.charts[0]
    assert chart.notes.panel.tolist() == [0, 1, 2, 3] and chart.notes.beat.tolist() == [0.0, 1.0, 2.0, 3.0]
    assert song.warnings == ("Hard chart: 3 row(s) wider than 4 columns: their first 4 characters are read "
                             "(as StepMania does)",)


def test_a_keysound_index_is_not_a_column(tmp_path: Path) -> None:
    song = _load(tmp_path, "1[3]000\n0K[12]00\n0010\n0001")
    assert song.charts[0].notes.panel.tolist() == [0, 2, 3] and song.warnings == ()
    assert song.charts[0].unsupported == ("keysound x1",)


def test_unknown_note_characters_are_empty_columns(tmp_path: Path) -> None:
    song = _load(tmp_path, "1x00\n0?00\n00A1\n0001")
    chart = song.charts[0]
    assert list(zip(chart.notes.beat.tolist(), chart.notes.panel.tolist(), strict=True)) == \
        [(0.0, 0), (2.0, 3), (3.0, 3)]
    assert song.warnings == ("Hard chart: 3 unknown note character(s) read as empty (as StepMania does)",)


def test_a_hold_head_without_a_tail_is_removed(tmp_path: Path) -> None:
    """Beat 0's head has no tail; beat 1's head meets a tap before its tail (NoteData::IsHoldNoteAtRow sees the
    tap first), so it is removed and that ``3`` is ignored; beat 4's hold is whole."""
    song = _load(tmp_path, "2000\n0200\n0100\n0300\n,\n0020\n0000\n0030\n0000")
    chart = song.charts[0]
    assert _kinds(chart) == ["TAP", "HOLD"]
    assert chart.notes.beat.tolist() == [2.0, 4.0] and chart.notes.end_beat.tolist() == [2.0, 6.0]
    assert song.warnings == ("Hard chart: 2 hold head(s) without a tail removed (as StepMania does)",)
    assert chart.unsupported == ("hold tail without head x1",)


def test_rows_snap_to_48_a_beat(tmp_path: Path) -> None:
    """A 7-row measure: line l lies at 4 l / 7 beats, which StepMania rounds to the nearest 1/48 beat
    (BeatToNoteRow); hand-computed rows 0, 27, 55, 82, 110, 137, 165."""
    song = _load(tmp_path, "1000\n0100\n0010\n0001\n1000\n0100\n0010\n,\n" + MEASURE)
    notes = song.charts[0].notes
    rows = [0, 27, 55, 82, 110, 137, 165]
    np.testing.assert_array_equal(notes.beat[:7], np.array(rows) / 48)
    np.testing.assert_allclose(notes.time[:7], np.array(rows) / 48 * 0.5, rtol=0, atol=1e-15)  # 120 BPM
    assert notes.beat[7:].tolist() == [4.0, 5.0, 6.0, 7.0]
    assert song.warnings == ("Hard chart: 6 note(s) off the 1/48-beat grid (measures of odd row counts) moved to "
                             "the nearest 1/48 beat (as StepMania does)",)


def test_a_tie_between_two_rows_rounds_to_even_as_stepmania(tmp_path: Path) -> None:
    """128 rows a measure put odd lines half a row apart: 1.5 rows rounds to 2 and 4.5 to 4 (lrintf)."""
    from game.chart.notedata import read_note_data

    read = read_note_data("\n".join("1000" if i in (1, 3) else "0000" for i in range(128)), 4)
    assert read.row.tolist() == [2, 4]


@pytest.mark.parametrize("suffix", [".sm", ".ssc"])
def test_a_measure_of_standard_rows_is_not_moved(tmp_path: Path, suffix: str) -> None:
    song = _load(tmp_path, "\n".join(["1000", "0000", "0100"] * 64), suffix)  # 192 rows
    assert song.charts[0].notes.beat[:2].tolist() == [0.0, 1 / 24] and song.warnings == ()


def test_negative_bpms_and_stops_in_ssc_are_dropped_not_warped(tmp_path: Path) -> None:
    """SSCLoader::ProcessBPMs/ProcessStops keep only positive values: the chart plays at 120 BPM throughout,
    every note hittable (the .sm reading of the same tags warps over beats 8 to 10 and 2 to 4)."""
    notes = ",\n".join([MEASURE] * 4)
    ssc = _load(tmp_path / "a", notes, ".ssc", BPMS="0=120,8=-120,9=120", STOPS="2=-1,3=0.5")
    chart = ssc.charts[0]
    assert (chart.notes.kind == NoteKind.TAP).all()
    expected = chart.notes.beat * 0.5 + np.where(chart.notes.beat > 3, 0.5, 0.0)
    np.testing.assert_allclose(chart.notes.time, expected, rtol=0, atol=1e-12)
    assert chart.timing.bpms == ((0.0, 120.0), (9.0, 120.0)) and chart.timing.stops == ((3.0, 0.5),)
    assert ssc.warnings == (
        "#BPMS: 1 BPM(s) not positive or before beat 0 ignored (as StepMania does in .ssc files; it warps over "
        "negative ones only in .sm files)",
        "#STOPS: 1 stop(s) not positive ignored (as StepMania does in .ssc files; it warps over negative ones "
        "only in .sm files)")
    sm = _load(tmp_path / "b", notes, ".sm", BPMS="0=120,8=-120,9=120", STOPS="2=-1,3=0.5")
    assert (sm.charts[0].notes.kind == NoteKind.FAKE).sum() > 0 and sm.warnings == ()


def test_an_ssc_chart_of_only_negative_bpms_plays_at_60(tmp_path: Path) -> None:
    """All dropped: TimingData::TidyUpData gives 60 BPM."""
    song = _load(tmp_path, MEASURE, ".ssc", BPMS="0=-120")
    np.testing.assert_allclose(song.charts[0].notes.time, [0.0, 1.0, 2.0, 3.0])
    assert song.warnings[-1] == "#BPMS: no BPM left, so 60 BPM (as StepMania does)"


def test_an_ssc_chart_negative_bpm_names_the_chart(tmp_path: Path) -> None:
    chart = ChartSpec(MEASURE, "Hard", timing={"BPMS": "0=150,2=-150"})
    song = load_song(write_song(tmp_path, "s", ssc_text([chart]), suffix=".ssc"))
    assert song.charts[0].timing.bpms == ((0.0, 150.0),)
    assert song.warnings[0].startswith("Hard chart: #BPMS: 1 BPM(s) not positive")


def test_a_sm_negative_bpm_to_the_end_warps_to_the_end(tmp_path: Path) -> None:
    """NotesLoaderSM: "Will this warp ever end? No, so it ends the entire chart" (warpend = 99999999); this used
    to refuse the song."""
    song = _load(tmp_path, ",\n".join([MEASURE] * 3), ".sm", BPMS="0=120,6=-120")
    chart = song.charts[0]
    assert chart.notes.beat[chart.notes.kind != NoteKind.FAKE].tolist() == [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]
    assert (chart.notes.time[chart.notes.beat >= 6] == 3.0).all()
    assert song.warnings == ("#BPMS: the negative BPM at beat 6 lasts to the end of the chart, so the rest is "
                             "warped over (as StepMania does)",)


def test_measures_as_stepmania_splits_them(tmp_path: Path) -> None:
    """Blank lines are no rows and comments are stripped; an empty text between two commas is no measure."""
    song = _load(tmp_path, "1000\n\n0100 // two\n0010\n\n0001\n,,\n1000\n0000\n0000\n0000")
    assert song.charts[0].notes.beat.tolist() == [0.0, 1.0, 2.0, 3.0, 4.0] and song.warnings == ()


def test_a_short_row_is_still_refused_as_cut_off(tmp_path: Path) -> None:
    from game.chart.loader import SongLoadError

    with pytest.raises(SongLoadError, match="truncated note data: row '000' in measure 1 has 3 columns"):
        _load(tmp_path, "1000\n000\n0010\n0001")
