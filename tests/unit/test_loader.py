"""load_song: note times against simfile's TimingEngine, note kinds, metadata, and broken files."""

from __future__ import annotations

import time
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
import simfile
from simfile.notes import NoteData, NoteType
from simfile.notes.group import NoteWithTail, OrphanedNotes, group_notes
from simfile.timing import TimingData
from simfile.timing.engine import TimingEngine

from game.chart.loader import SongLoadError, load_song
from game.chart.notes import NoteKind, NoteTrack
from game.chart.song import Song
from tests.unit.simfile_factory import (
    ChartSpec,
    note_rows,
    sm_text,
    ssc_text,
    stream,
    write_silence,
    write_song,
)

ASSETS_SONGS = Path(__file__).resolve().parents[2] / "assets" / "songs"

# Notes on stop beats, delay beats, warp edges, 3rds and 16ths; a hold across a stop.
TRICKY = [(0, 0, "1"), (1, 1, "2"), (Fraction(9, 4), 1, "3"), (2, 2, "1"), (Fraction(10, 3), 3, "1"),
          (4, 0, "1"), (4, 3, "1"), (Fraction(9, 2), 2, "4"), (6, 2, "3"), (5, 1, "1"), (6, 0, "M"),
          (7, 3, "1"), (Fraction(31, 4), 0, "1"), (8, 1, "1"), (9, 2, "L"), (10, 3, "1"), (12, 0, "1"),
          (13, 1, "1"), (Fraction(27, 2), 2, "1"), (15, 3, "1"), (16, 0, "1")]
TIMINGS = {
    "bpm changes + offset": {"OFFSET": "0.137", "BPMS": "0=128,2=192.5,5.5=96,9=240,13=75"},
    "stops + delays": {"OFFSET": "-0.25", "BPMS": "0=150,8=120", "STOPS": "2=0.4,4=1.2,8=0.3,8.5=0.1",
                       "DELAYS": "4=0.25,7=0.5"},
    "warps": {"BPMS": "0=120,10=60", "WARPS": "5=2,12=1.5,13=0.25", "STOPS": "13=0.5"},
}


def _oracle(sim: simfile.types.Simfile, chart: simfile.types.Chart) -> dict[tuple[float, int], tuple]:
    """(beat, panel) -> (time, end time, hittable, note type) from simfile's own engine."""
    engine = TimingEngine(TimingData(sim, chart))
    out = {}
    grouped = group_notes(NoteData(chart), join_heads_to_tails=True, orphaned_head=OrphanedNotes.KEEP_ORPHAN)
    for group in grouped:
        for note in group:
            tail = note.tail_beat if isinstance(note, NoteWithTail) else note.beat
            out[(float(note.beat), note.column)] = (engine.time_at(note.beat), engine.time_at(tail),
                                                    engine.hittable(note.beat), note.note_type)
    return out


def _assert_matches_oracle(track: NoteTrack, sim: simfile.types.Simfile, chart: simfile.types.Chart) -> None:
    oracle = _oracle(sim, chart)
    dead_mines = [k for k, (_, _, hittable, kind) in oracle.items() if kind == NoteType.MINE and not hittable]
    assert len(track) == len(oracle) - len(dead_mines)  # mines that can never explode are dropped
    for i in range(len(track)):
        t, end, hittable, _ = oracle[(float(track.beat[i]), int(track.panel[i]))]
        assert abs(track.time[i] - t) < 1e-13 and abs(track.end_time[i] - end) < 1e-13
        assert (track.kind[i] == NoteKind.FAKE) == (not hittable)


def _check_track(track: NoteTrack) -> None:
    """Invariants every loaded chart must satisfy."""
    assert np.isfinite(track.time).all() and np.isfinite(track.end_time).all()
    assert (track.end_time >= track.time).all() and (track.end_beat >= track.beat).all()
    order = np.lexsort((track.panel, track.time))
    assert (order == np.arange(len(track))).all(), "not sorted by (time, panel)"
    assert ((track.panel >= 0) & (track.panel < 4)).all()
    same_row = track.row[1:] == track.row[:-1]
    assert (track.beat[1:][same_row] == track.beat[:-1][same_row]).all()
    assert (np.diff(track.row) >= 0).all()


@pytest.mark.parametrize(
    ("suffix", "tags"),
    [pytest.param(suffix, tags, id=f"{name} {suffix}") for name, tags in TIMINGS.items()
     for suffix in (".sm", ".ssc") if suffix == ".ssc" or "WARPS" not in tags],  # .sm has no #WARPS
)
def test_note_times_match_engine(tmp_path: Path, suffix: str, tags: dict) -> None:
    writer = sm_text if suffix == ".sm" else ssc_text
    folder = write_song(tmp_path, "song", writer([ChartSpec(note_rows(TRICKY))], **tags), suffix=suffix)
    song = load_song(folder)
    sim = simfile.open(str(song.simfile_path))
    _assert_matches_oracle(song.charts[0].notes, sim, sim.charts[0])
    _check_track(song.charts[0].notes)


def test_warped_notes_become_fakes(tmp_path: Path) -> None:
    folder = write_song(tmp_path, "song", ssc_text([ChartSpec(note_rows(TRICKY))], **TIMINGS["warps"]),
                        suffix=".ssc")
    track = load_song(folder).charts[0].notes
    kinds = {(float(b), int(p)): NoteKind(k)
             for b, p, k in zip(track.beat, track.panel, track.kind, strict=True)}
    assert kinds[(5.0, 1)] == NoteKind.FAKE  # inside the warp from beat 5 to 7
    assert kinds[(4.5, 2)] == NoteKind.ROLL  # its tail is in the warp, its head is not
    assert kinds[(7.0, 3)] == NoteKind.TAP  # the warp's end is hittable
    assert kinds[(13.0, 1)] == NoteKind.TAP  # a stop inside a warp makes its beat hittable
    assert (6.0, 0) not in kinds  # a mine in a warp is dropped, not turned into an arrow
    assert (12.0, 0) in kinds and kinds[(12.0, 0)] == NoteKind.FAKE


def test_per_chart_timing_in_ssc(tmp_path: Path) -> None:
    own = {"OFFSET": "0.5", "BPMS": "0=90,4=180", "STOPS": "3=1"}
    charts = [ChartSpec(note_rows(TRICKY), "Hard", timing=own), ChartSpec(note_rows(TRICKY), "Easy")]
    folder = write_song(tmp_path, "song", ssc_text(charts, BPMS="0=140", OFFSET="0.1"), suffix=".ssc")
    song = load_song(folder)
    sim = simfile.open(str(song.simfile_path))
    by_difficulty = {c.difficulty: c for c in song.charts}
    assert [c.difficulty for c in song.charts] == ["Easy", "Hard"]
    _assert_matches_oracle(by_difficulty["Hard"].notes, sim, sim.charts[0])
    _assert_matches_oracle(by_difficulty["Easy"].notes, sim, sim.charts[1])
    assert by_difficulty["Hard"].timing.bpms == ((0.0, 90.0), (4.0, 180.0))
    assert by_difficulty["Easy"].timing.bpms == ((0.0, 140.0),)
    assert song.bpm_range == (90.0, 180.0)


def test_negative_bpm_notes_are_faked_and_times_stay_sorted(tmp_path: Path) -> None:
    notes = note_rows([(7, 0, "1"), (8, 1, "1"), (9, 2, "1"), (10, 3, "1"), (11, 0, "1")])
    folder = write_song(tmp_path, "song", sm_text([ChartSpec(notes)], BPMS="0=120,8=-120,9=120"))
    track = load_song(folder).charts[0].notes
    assert track.kind.tolist() == [NoteKind.TAP, NoteKind.FAKE, NoteKind.FAKE, NoteKind.TAP, NoteKind.TAP]
    np.testing.assert_allclose(track.time, [3.5, 4.0, 4.0, 4.0, 4.5])
    _check_track(track)


def test_note_kinds_and_unsupported(tmp_path: Path) -> None:
    notes = note_rows([(0, 0, "1"), (0, 3, "1"), (1, 1, "2"), (3, 1, "3"), (2, 2, "4"),
                       (Fraction(5, 2), 2, "3"), (4, 0, "M"), (5, 3, "L"), (6, 1, "F"), (7, 2, "K"),
                       (8, 3, "2"), (9, 0, "3")])
    folder = write_song(tmp_path, "song", sm_text([ChartSpec(notes)]))
    chart = load_song(folder).charts[0]
    track = chart.notes
    kinds = [NoteKind(k).name for k in track.kind]
    assert kinds == ["TAP", "TAP", "HOLD", "ROLL", "MINE", "LIFT", "FAKE"]  # the lone head at beat 8 is removed
    assert track.row.tolist() == [0, 0, 1, 2, 3, 4, 5]  # the jump at beat 0 shares a row
    hold, roll = 2, 3
    assert (track.end_beat[hold], track.end_time[hold]) == (3.0, 1.5)
    assert (track.end_beat[roll], track.end_time[roll]) == (2.5, 1.25)
    assert chart.unsupported == ("hold tail without head x1", "keysound x1")
    assert track.judged_count() == 5
    _check_track(track)


def test_metadata(tmp_path: Path) -> None:
    text = sm_text([ChartSpec(note_rows(stream(8)), "hard", 9), ChartSpec(note_rows(stream(4)), "Maniac", 7),
                    ChartSpec(note_rows(stream(4)), "Easy", 2, stepstype="dance-double")],
                   TITLE="  ", ARTIST="Someone", DISPLAYBPM="100:200", SAMPLESTART="2.5", SAMPLELENGTH="6",
                   CAM2DANCESTAGE=" toon_club ")
    song = load_song(write_song(tmp_path, "My Folder", text, audio_seconds=9.0))
    assert song.title == "My Folder" and song.artist == "Someone" and song.name == "My Folder"
    assert song.bpm_range == (100.0, 200.0)
    assert (song.sample_start, song.sample_length) == (2.5, 6.0)  # inside the 9 s of music: kept
    assert song.stage == "toon_club"
    assert [(c.difficulty, c.meter) for c in song.charts] == [("Hard", 7), ("Hard", 9)]  # no dance-double
    assert song.length_s == pytest.approx(9.0, abs=0.01)  # the audio is longer than the notes
    assert song.music_path == song.folder / "song.ogg" and song.warnings == ()


def test_stage_tag_survives_a_simfile_rewrite(tmp_path: Path) -> None:
    """Tools built on the simfile library keep ``#CAM2DANCESTAGE`` when they edit and save a song."""
    folder = write_song(tmp_path, "s", ssc_text([ChartSpec(note_rows(stream(4)))], CAM2DANCESTAGE="campus"),
                        suffix=".ssc")
    path = folder / "s.ssc"
    sim = simfile.open(str(path))
    sim.title = "Renamed"
    path.write_text(str(sim), encoding="utf-8")
    song = load_song(folder)
    assert (song.title, song.stage) == ("Renamed", "campus")


def test_bundled_songs_name_their_stage() -> None:
    songs = [load_song(folder) for folder in sorted(ASSETS_SONGS.glob("*/*")) if folder.is_dir()]
    assert len(songs) >= 3 and {song.name: song.stage for song in songs} == {
        "GearShift": "stonehenge", "NeonArcade": "showcase", "NightCircuit": "campus"}


@pytest.mark.parametrize(("display", "expected"), [("150", (150.0, 150.0)), ("*", (90.0, 180.0)),
                                                   (None, (90.0, 180.0)), ("abc:def", (90.0, 180.0))])
def test_bpm_range(tmp_path: Path, display: str | None, expected: tuple) -> None:
    text = sm_text([ChartSpec(note_rows(stream(4)))], BPMS="0=90,4=180,6=-50,7=120", DISPLAYBPM=display)
    assert load_song(write_song(tmp_path, "s", text)).bpm_range == expected


def test_length_from_notes_without_stage_tag(tmp_path: Path) -> None:
    notes = note_rows([(0, 0, "1"), (30, 1, "2"), (40, 1, "3")])
    song = load_song(write_song(tmp_path, "s", sm_text([ChartSpec(notes)])))
    assert song.length_s == pytest.approx(20.0) and song.stage is None


def test_prefers_ssc_over_sm(tmp_path: Path) -> None:
    folder = write_song(tmp_path, "s", sm_text([ChartSpec(note_rows(stream(4)))], TITLE="From SM"))
    (folder / "s.ssc").write_text(ssc_text([ChartSpec(note_rows(stream(4)))], TITLE="From SSC"))
    song = load_song(folder)
    assert song.title == "From SSC" and song.simfile_path.suffix == ".ssc"


def test_music_resolution(tmp_path: Path) -> None:
    chart = [ChartSpec(note_rows(stream(4)))]
    by_case = load_song(write_song(tmp_path, "a", sm_text(chart, MUSIC="Song.OGG")))
    assert by_case.music_path is not None and by_case.music_path.name == "song.ogg"
    fallback = load_song(write_song(tmp_path, "b", sm_text(chart, MUSIC="gone.ogg"), audio="other.wav"))
    assert fallback.music_path is not None and fallback.music_path.name == "other.wav"
    assert fallback.warnings == ("#MUSIC 'gone.ogg' not found; using other.wav",)
    missing = load_song(write_song(tmp_path, "c", sm_text(chart, MUSIC="gone.ogg"), audio=None))
    assert missing.music_path is None and missing.warnings == ("audio file 'gone.ogg' not found",)
    folder = write_song(tmp_path, "d", sm_text(chart, MUSIC=""), audio="x.ogg")
    write_silence(folder / "y.ogg")
    assert load_song(folder).music_path is None  # two candidates and no #MUSIC: do not guess


@pytest.mark.parametrize("encoding", ["cp1252", "latin-1"])
def test_legacy_encodings_load(tmp_path: Path, encoding: str) -> None:
    title = "Café Señor – “Déjà vu”" if encoding == "cp1252" else "Café Señor Déjà vu"
    text = sm_text([ChartSpec(note_rows(stream(4)), description="Pié")], TITLE=title, ARTIST="Björk")
    song = load_song(write_song(tmp_path, "s", text, encoding=encoding))
    assert song.title == title and song.artist == "Björk" and song.charts[0].description == "Pié"


def test_undecodable_bytes_still_load(tmp_path: Path) -> None:
    raw = sm_text([ChartSpec(note_rows(stream(4)))], TITLE="X").encode()
    raw = raw.replace(b"#TITLE:X", b"#TITLE:\x81\x8d\xff")  # no encoding but latin-1 decodes this
    assert len(load_song(write_song(tmp_path, "s", raw)).charts) == 1


GOOD = sm_text([ChartSpec(note_rows(stream(16)))])


def _sm(**tags: object) -> bytes:
    return sm_text([ChartSpec(note_rows(stream(4)))], **tags).encode()


BROKEN = {
    "empty": (b"", "empty file"),
    "blank": (b"\n  \r\n", "empty file"),
    "binary": (bytes(range(256)) * 8, "binary data"),
    "no tags": (b"hello, this is a text file\n", "no #TAGS"),
    "garbage": (bytes(range(1, 256)) * 4, "no #TAGS"),
    "cut mid row": (GOOD[: GOOD.rindex("1000") + 2].encode(), "truncated note data: the file ends"),
    "cut at a line": (GOOD[: GOOD.rindex("0001") + 5].encode(), "truncated note data: the file ends"),
    "short row": (sm_text([ChartSpec("1000\n000\n0000\n0000")]).encode(),
                  "truncated note data: row '000' in measure 1 has 3 columns"),
    "cut in notes header": (GOOD[: GOOD.index("Hard:")].encode() + b";", "cannot parse simfile"),
    "negative bpm": (_sm(BPMS="0=-120"), "not positive"),
    "zero bpm": (_sm(BPMS="0=0"), "not positive"),
    "nan bpm": (_sm(BPMS="0=nan"), "not a finite number"),
    "text bpm": (_sm(BPMS="0=fast"), "#BPMS is not a list"),
    "bad offset": (_sm(OFFSET="soon"), "#OFFSET is not a number"),
    "no bpms": (_sm(BPMS=""), "no #BPMS"),
    "bad stops": (_sm(STOPS="1=2=3"), "#STOPS is not a list"),
    "no charts": (sm_text([]).encode(), "no dance-single charts"),
    "only doubles": (sm_text([ChartSpec(note_rows(stream(4)), stepstype="dance-double")]).encode(),
                     "no dance-single charts"),
    "empty chart": (sm_text([ChartSpec(note_rows([]))]).encode(), "no dance-single chart has any notes"),
}


@pytest.mark.parametrize(("raw", "reason"), BROKEN.values(), ids=BROKEN.keys())
def test_broken_files_raise_one_clear_error(tmp_path: Path, raw: bytes, reason: str) -> None:
    folder = write_song(tmp_path, "bad", raw)
    with pytest.raises(SongLoadError) as info:
        load_song(folder)
    message = str(info.value)
    assert message.startswith(f"{folder / 'bad.sm'}: ") and reason in message
    assert "\n" not in message


def test_fake_segments_and_ssc_scrolls(tmp_path: Path) -> None:
    own = {"BPMS": "0=120", "FAKES": "2=1", "SCROLLS": "0=1,4=0.5", "SPEEDS": "0=1=0=0"}
    notes = note_rows([(1, 0, "1"), (2, 1, "1"), (Fraction(5, 2), 2, "M"), (3, 3, "1")])
    charts = [ChartSpec(notes, "Hard", timing=own), ChartSpec(notes, "Easy", timing={"LABELS": "0=Start"})]
    song = load_song(write_song(tmp_path, "s", ssc_text(charts), suffix=".ssc"))
    easy, hard = song.charts
    assert [NoteKind(k).name for k in hard.notes.kind] == ["TAP", "FAKE", "TAP"]  # the fake mine is gone
    assert hard.unsupported == ("mine in a warp or fake segment x1",)  # #SCROLLS are read now (issue 16)
    assert hard.scroll.displayed_beat(6.0) == 5.0 and hard.scroll.changes and not easy.scroll.changes
    assert [NoteKind(k).name for k in easy.notes.kind] == ["TAP", "TAP", "MINE", "TAP"]
    assert song.warnings == ("Easy chart has its own timing but no #BPMS; using the song's timing",)


def test_several_simfiles_of_one_kind(tmp_path: Path) -> None:
    folder = write_song(tmp_path, "b", sm_text([ChartSpec(note_rows(stream(4)))], TITLE="B"))
    (folder / "a.sm").write_text(sm_text([ChartSpec(note_rows(stream(4)))], TITLE="A"))
    (folder / "._b.sm").write_bytes(b"\x00\x05macOS resource fork")
    song = load_song(folder)
    assert song.title == "A" and song.warnings == ("several .sm files; using a.sm",)


def test_per_chart_bad_timing_names_the_chart(tmp_path: Path) -> None:
    charts = [ChartSpec(note_rows(stream(4)), "Hard", timing={"BPMS": "0=120,1=1e-310,2=120"})]
    with pytest.raises(SongLoadError, match=r"s\.ssc: Hard chart: bad timing: .*overflows"):
        load_song(write_song(tmp_path, "s", ssc_text(charts), suffix=".ssc"))


def test_no_simfile_in_folder(tmp_path: Path) -> None:
    with pytest.raises(SongLoadError, match="no .ssc or .sm file"):
        load_song(tmp_path)


def test_thousand_note_chart_loads_in_milliseconds(tmp_path: Path) -> None:
    notes = [*stream(750, step=Fraction(1, 4)), *[(190 + i, i % 4, "M") for i in range(100)]]
    notes += [note for i in range(150) for note in ((300 + 2 * i, i % 4, "2"), (301 + 2 * i, i % 4, "3"))]
    text = sm_text([ChartSpec(note_rows(notes))], BPMS="0=150,64=175,128=140", STOPS="32=0.5,96=0.25")
    folder = write_song(tmp_path, "big", text)
    load_song(folder)  # warm caches and imports
    best = min(_timed(load_song, folder) for _ in range(3))
    song = load_song(folder)
    assert len(song.charts[0].notes) == 1000
    _check_track(song.charts[0].notes)
    print(f"\n1000-note chart: load_song best {best * 1e3:.1f} ms")
    assert best < 0.25


def _timed(fn, *args) -> float:
    start = time.perf_counter()
    fn(*args)
    return time.perf_counter() - start


def _bundled_song_folders() -> list:
    folders = sorted({p.parent for p in ASSETS_SONGS.rglob("*") if p.suffix.lower() in (".sm", ".ssc")})
    if not folders:
        return [pytest.param(None, marks=pytest.mark.skip(reason=f"no simfiles under {ASSETS_SONGS} yet"))]
    return [pytest.param(f, id=str(f.relative_to(ASSETS_SONGS))) for f in folders]


@pytest.mark.parametrize("folder", _bundled_song_folders())
def test_bundled_songs_load_cleanly(folder: Path) -> None:
    song: Song = load_song(folder)
    assert song.warnings == ()
    assert song.music_path is not None and song.music_path.is_file()
    assert song.charts and song.length_s > 0 and song.title
    for chart in song.charts:
        assert len(chart.notes) > 0
        _check_track(chart.notes)
        assert chart.notes.end_time.max() <= song.length_s + 1e-9
