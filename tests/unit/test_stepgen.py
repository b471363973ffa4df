"""Generated charts: exactly on the music's events, playable by the foot model, harder by difficulty."""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import pytest
from simfile.notes import NoteData, NoteType
from simfile.ssc import SSCSimfile
from simfile.timing import TimingData
from simfile.timing.engine import TimingEngine

from game.audio import compose as C
from game.chart.notes import PANELS, NoteKind
from game.chart.stepgen import DIFFICULTIES, METER_RANGES, Foot, StepChart, generate, generate_all
from game.content.songs import ARTIST, DEFAULT_OUT_DIR, build_song, make_simfile

LEFT, RIGHT = 0, PANELS - 1


@pytest.fixture(scope="module")
def songs() -> dict[str, tuple[C.Composition, tuple[StepChart, ...]]]:
    return {spec.folder: (c := C.compose(spec), generate_all(c)) for spec in C.SONGS}


def _steps(chart: StepChart) -> list:
    return [n for n in chart.notes if n.kind != NoteKind.MINE]


def _rows(chart: StepChart) -> dict[Fraction, list]:
    rows: dict[Fraction, list] = {}
    for n in _steps(chart):
        rows.setdefault(n.beat, []).append(n)
    return rows


def test_charts_are_deterministic_and_ordered(songs: dict) -> None:
    comp, charts = songs["NeonArcade"]
    assert generate_all(comp) == charts
    for chart in charts:
        keys = [(n.beat, n.panel) for n in chart.notes]
        assert keys == sorted(set(keys)), "sorted, at most one note per panel and beat"
    with pytest.raises(ValueError, match="unknown difficulty"):
        generate(comp, "Impossible")


def test_meters_in_range_and_density_rises(songs: dict) -> None:
    for comp, charts in songs.values():
        assert [c.difficulty for c in charts] == list(DIFFICULTIES)
        for c in charts:
            lo, hi = METER_RANGES[c.difficulty]
            assert lo <= c.meter <= hi
        counts = [len(_rows(c)) for c in charts]
        assert counts == sorted(counts) and len(set(counts)) == 4, f"{comp.spec.folder}: {counts}"


def test_low_difficulties_alternate_feet_without_crossovers(songs: dict) -> None:
    for _, charts in songs.values():
        for chart in charts[:2]:  # Beginner, Easy
            rows = _rows(chart)
            assert all(len(r) == 1 for r in rows.values()), "no jumps"
            assert len(rows) == len(chart.notes), "no mines"
            feet = [r[0].foot for _, r in sorted(rows.items())]
            assert all(a != b for a, b in zip(feet, feet[1:], strict=False)), "feet alternate"
            for n in chart.notes:
                assert not (n.foot == Foot.LEFT and n.panel == RIGHT), "left foot on the right panel"
                assert not (n.foot == Foot.RIGHT and n.panel == LEFT), "right foot on the left panel"


def test_feet_never_share_a_panel_and_alternate_outside_holds(songs: dict) -> None:
    for _, charts in songs.values():
        for chart in charts:
            on = {Foot.LEFT: -1, Foot.RIGHT: -1}
            last = None
            holds = [n for n in chart.notes if n.kind == NoteKind.HOLD]
            for beat, row in sorted(_rows(chart).items()):
                if len(row) == 2:  # a jump: one foot each
                    assert {n.foot for n in row} == {Foot.LEFT, Foot.RIGHT}
                    on = {n.foot: n.panel for n in row}
                    last = None
                    continue
                (n,) = row
                other = Foot.RIGHT if n.foot == Foot.LEFT else Foot.LEFT
                assert n.panel != on[other], f"{chart.difficulty} beat {beat}: both feet on panel {n.panel}"
                during_hold = any(h.beat < beat <= h.end_beat for h in holds)
                assert during_hold or n.foot != last, f"{chart.difficulty} beat {beat}: same foot twice"
                on[n.foot], last = n.panel, n.foot


def test_holds_follow_sustained_notes_and_keep_their_panel(songs: dict) -> None:
    for comp, charts in songs.values():
        ends = {(e.beat, e.end_beat) for e in comp.events if e.part in ("lead", "bass")}
        for chart in charts:
            holds = [n for n in chart.notes if n.kind == NoteKind.HOLD]
            assert holds, f"{chart.difficulty} has holds"
            for h in holds:
                assert (h.beat, h.end_beat) in ends and h.end_beat > h.beat
                # No other note (tap, mine or another hold's head) on the panel while it is held,
                # so holds on one panel never overlap either.
                clash = [n for n in chart.notes
                         if n is not h and n.panel == h.panel and h.beat <= n.beat <= h.end_beat]
                assert not clash, f"{chart.difficulty}: panel {h.panel} used in hold {h.beat}-{h.end_beat}"
                assert not any(o is not h and o.panel == h.panel and o.beat < h.beat <= o.end_beat
                               for o in holds)


def test_jumps_on_accents_and_mines_only_in_hard(songs: dict) -> None:
    for comp, charts in songs.values():
        crashes = {e.beat for e in comp.events if e.part == "crash"}
        beginner, easy, medium, hard = charts
        jumps = {c.difficulty: [b for b, r in _rows(c).items() if len(r) == 2] for c in charts}
        assert jumps["Beginner"] == jumps["Easy"] == []
        assert 0 < len(jumps["Medium"]) <= len(jumps["Hard"])
        assert set(jumps["Hard"]) <= crashes and set(jumps["Medium"]) <= crashes
        mines = [n for n in hard.notes if n.kind == NoteKind.MINE]
        assert len(mines) >= 5 and all(n.foot == Foot.NONE for n in mines)
        assert not any(n.kind == NoteKind.MINE for c in (beginner, easy, medium) for n in c.notes)
        steps = _rows(hard)
        assert not any(m.beat in steps for m in mines), "a mine never shares a row with a step"


def _parsed(comp: C.Composition, charts: tuple[StepChart, ...]) -> SSCSimfile:
    return SSCSimfile(string=str(make_simfile(comp, charts, f"{comp.spec.folder}.ogg")))


def test_simfile_timing_puts_every_note_on_its_event(songs: dict) -> None:
    """The .ssc read back by the simfile library's TimingEngine agrees with the synth to 1 microsecond."""
    for comp, charts in songs.values():
        onsets = {e.beat: e.time for e in comp.events}
        ends = {e.end_beat: e.end_time for e in comp.events if e.part in ("lead", "bass")}
        sm = _parsed(comp, charts)
        assert len(sm.charts) == 4
        for ours, chart in zip(charts, sm.charts, strict=True):
            engine = TimingEngine(TimingData(sm, chart))
            notes = list(NoteData(chart))
            tails = [n for n in notes if n.note_type == NoteType.TAIL]
            assert len(notes) - len(tails) == len(ours.notes) and len(tails) == sum(
                n.kind == NoteKind.HOLD for n in ours.notes)
            for note in notes:
                beat = Fraction(note.beat)
                expected = ends[beat] if note.note_type == NoteType.TAIL else onsets[beat]
                assert abs(engine.time_at(note.beat) - expected) < 1e-6, f"{comp.spec.folder} beat {beat}"


def test_simfile_tags(songs: dict) -> None:
    comp, charts = songs["GearShift"]
    sm = _parsed(comp, charts)
    assert (sm.title, sm.artist, sm.music) == ("Gear Shift", ARTIST, "GearShift.ogg")
    assert sm["CAM2DANCESTAGE"] == "stonehenge"
    assert float(sm.offset) == -float(comp.spec.tempo.lead_in)
    assert sm.displaybpm == "120:160"
    timing = TimingData(sm)
    assert [(float(b), float(v)) for b, v in timing.bpms] == [(0.0, 120.0), (72.0, 160.0)]
    assert [(float(b), float(v)) for b, v in timing.stops] == [(70.0, 0.5), (118.0, 0.375)]
    assert 0.0 < float(sm.samplestart) < comp.length_s - float(sm.samplelength)
    assert [(c.difficulty, c.stepstype) for c in sm.charts] == [(d, "dance-single") for d in DIFFICULTIES]


def test_bundled_simfiles_are_current() -> None:
    """assets/ holds what the builder makes now (regenerate: python -m game.content.songs)."""
    for spec in C.SONGS:
        comp = C.compose(spec)
        ssc = DEFAULT_OUT_DIR / spec.folder / f"{spec.folder}.ssc"
        fresh = str(make_simfile(comp, generate_all(comp), f"{spec.folder}.ogg"))
        assert ssc.read_text(encoding="utf-8") == fresh
        ogg = ssc.with_suffix(".ogg")
        assert 0 < ogg.stat().st_size < 1_000_000


def test_build_song_is_byte_deterministic(tmp_path: Path) -> None:
    spec = C.song_spec("NightCircuit")
    messages: list[str] = []
    a = build_song(spec, tmp_path / "a", messages.append)
    b = build_song(spec, tmp_path / "b")
    assert a == tmp_path / "a" / "NightCircuit" / "NightCircuit.ssc" and messages
    for name in ("NightCircuit.ssc", "NightCircuit.ogg"):
        assert (a.parent / name).read_bytes() == (b.parent / name).read_bytes()
