"""Issue 19's fast reading: the MSD reader against msdparser, the numpy note reader against the line-by-line one,
and random charts through the loader against simfile's TimingEngine (the oracle)."""

from __future__ import annotations

import time
from fractions import Fraction
from pathlib import Path

import numpy as np
import simfile
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from msdparser import parse_msd
from simfile.ssc import SSCSimfile

from game.chart.loader import load_song
from game.chart.msd import parameter_components
from game.chart.notedata import _read_vectorised, read_lines, read_note_data
from game.chart.ogg import vorbis_seconds
from game.chart.reading import parse_simfile
from tests.unit.simfile_factory import ChartSpec, note_rows, sm_text, write_silence, write_song
from tests.unit.test_loader import _assert_matches_oracle, _check_track

ASSETS_SONGS = Path(__file__).resolve().parents[2] / "assets" / "songs"
MSD_PIECES = ["#", ":", ";", "\\", "/", "//", "\n", "\r", " ", "a", "KEY", "x y", "\ufeff", "0000\n", "#NOTES:",
              "#TITLE:t;\n"]
ROW_PIECES = ["0000\n"] * 6 + ["1000\n", "0100\n", "0020\n", "0003\n", "3000\n", "0M00\n", "K000\n", "00L0\n",
                               "000F\n", "4000\n", "0300\n", ",\n", ",", "\n", " ", "\t", "\r\n", "0x00\n", "2222\n",
                               "3333\n", "0 00\n", "10000\n", "100\n", "1[3]000\n", "// c\n", "é000\n"]


def _components(text: str) -> list | str:
    try:
        return [tuple(p.components) for p in parse_msd(string=text, ignore_stray_text=True)]
    except AssertionError:
        return "fails"


def _ours(text: str) -> list | str:
    try:
        return list(parameter_components(text))
    except AssertionError:
        return "fails"


@settings(max_examples=3000, deadline=None)
@given(st.lists(st.sampled_from(MSD_PIECES), max_size=40))
def test_the_msd_reader_gives_msdparsers_parameters(pieces: list[str]) -> None:
    text = "".join(pieces)
    assert _ours(text) == _components(text)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.sampled_from(["a" * 300, "#A:b;\n", "x:y;z" * 200, "\n", "//" + "c" * 5000 + "\n", "\\"]),
                max_size=60))
def test_the_msd_reader_agrees_across_msdparsers_4096_character_reads(pieces: list[str]) -> None:
    text = "".join(pieces)
    assert _ours(text) == _components(text)


def test_bundled_simfiles_parse_as_simfile_parses_them() -> None:
    for path in sorted(ASSETS_SONGS.rglob("*.ssc")):
        text = path.read_text(encoding="utf-8")
        ours, theirs = parse_simfile(text, SSCSimfile), SSCSimfile(string=text, strict=False)
        assert dict(ours) == dict(theirs)
        assert [dict(c) for c in ours.charts] == [dict(c) for c in theirs.charts]


def _same(a, b) -> bool:
    return (a.row.tolist() == b.row.tolist() and a.column.tolist() == b.column.tolist()
            and a.code.tolist() == b.code.tolist() and a.tail_row.tolist() == b.tail_row.tolist()
            and dict(a.adjusted) == dict(b.adjusted) and a.short_row == b.short_row)


@settings(max_examples=2000, deadline=None)
@given(st.lists(st.sampled_from(ROW_PIECES), max_size=120))
def test_the_numpy_note_reader_reads_as_the_line_reader(pieces: list[str]) -> None:
    text = "".join(pieces)
    fast = _read_vectorised(text, 4)
    if fast is not None:
        assert _same(fast, read_lines(text, 4))
    assert _same(read_note_data(text, 4), read_lines(text.replace("// c\n", "\n"), 4))


def test_standard_charts_take_the_numpy_reader() -> None:
    rows = "\n".join(["1000", "0200", "0030", "0000"] * 8)
    assert _read_vectorised(f"{rows}\n,\n{rows}\n", 4) is not None


NOTE = st.tuples(st.fractions(0, 64).map(lambda b: Fraction(round(b * 48), 48)), st.integers(0, 3),
                 st.sampled_from("1111ML2"))


@settings(max_examples=60, deadline=None)
@given(notes=st.lists(NOTE, min_size=1, max_size=80, unique_by=lambda n: (n[0], n[1])),
       bpms=st.lists(st.tuples(st.integers(1, 60), st.integers(40, 400)), max_size=6),
       stops=st.lists(st.tuples(st.integers(1, 60), st.sampled_from(["0.125", "0.5", "1.0"])), max_size=3),
       offset=st.sampled_from(["0.000", "-0.137", "0.25"]))
def test_random_charts_match_the_timing_engine(tmp_path_factory, notes, bpms, stops, offset) -> None:
    holds = [(b, c, "2") for b, c, k in notes if k == "2"]
    taken = {(b, c) for b, c, _ in notes}
    ends = [(b + 1, c, "3") for b, c, _ in holds if (b + 1, c) not in taken and all(
        not (c == c2 and b < b2 <= b + 1) for b2, c2, _ in notes)]
    keep = [n for n in notes if n[2] != "2" or (n[0] + 1, n[1], "3") in ends]
    assume(any(kind == "1" for _, _, kind in keep))
    bpm_text = ",".join([f"0={150}"] + [f"{b}={v}" for b, v in sorted(dict(bpms).items())])
    stop_text = ",".join(f"{b}={v}" for b, v in sorted(dict(stops).items()))
    text = sm_text([ChartSpec(note_rows(keep + ends))], BPMS=bpm_text, STOPS=stop_text, OFFSET=offset)
    folder = write_song(tmp_path_factory.mktemp("song"), "s", text)
    song = load_song(folder)
    sim = simfile.open(str(folder / "s.sm"))
    _assert_matches_oracle(song.charts[0].notes, sim, sim.charts[0])
    _check_track(song.charts[0].notes)


def test_vorbis_length_from_its_pages_is_libsndfiles(tmp_path: Path) -> None:
    import soundfile

    paths = [write_silence(tmp_path / f"{i}.ogg", seconds) for i, seconds in enumerate((0.01, 0.5, 3.3))]
    paths += sorted(ASSETS_SONGS.rglob("*.ogg"))
    for path in paths:
        assert vorbis_seconds(path) == soundfile.info(str(path)).duration
    (tmp_path / "not.ogg").write_bytes(b"RIFF....WAVE")
    assert vorbis_seconds(tmp_path / "not.ogg") is None


def test_a_thousand_note_chart_reads_its_notes_in_milliseconds(tmp_path: Path) -> None:
    """Issue 19's target: a listed 1,000-note chart's notes read for play in <= 50 ms (a shared machine: < 0.25 s
    asserted, the best of three printed)."""
    notes = [(Fraction(i, 4), i % 4, "1") for i in range(1000)]
    folder = write_song(tmp_path, "big", sm_text([ChartSpec(note_rows(notes))], BPMS="0=150,64=175,128=140",
                                                 STOPS="32=0.5,96=0.25"))
    load_song(folder)
    best = np.inf
    for _ in range(3):
        start = time.perf_counter()
        song = load_song(folder)
        best = min(best, time.perf_counter() - start)
    assert len(song.charts[0].notes) == 1000
    print(f"\n1000-note chart read in {best * 1e3:.1f} ms")
    assert best < 0.25
