"""Issue 16, rule 10: arrows scroll as StepMania's ArrowEffects::GetYOffset puts them (hand-computed offsets).

An offset is in spacings: StepMania's ArrowSpacing, 64 pixels of its 480-pixel-high screen."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from game.chart.loader import load_song
from game.chart.notes import NoteKind, NoteTrack
from game.chart.scroll import ArrowScroller, ChartScroll, SpeedMod, pixels_per_spacing, read_bpm
from game.chart.timing import TimingMap
from game.config import Settings, settings_from_dict, speed_mods
from game.screens.option_rows import SpeedRow, option_rows
from tests.unit.simfile_factory import ChartSpec, sm_text, ssc_text, write_song


def _track(beats: list[float], timing: TimingMap) -> NoteTrack:
    b = np.array(beats, dtype=np.float64)
    t = np.asarray(timing.seconds_at(b))
    n = len(b)
    return NoteTrack(t, b, t, b, np.zeros(n, np.int8), np.full(n, NoteKind.TAP, np.int8), np.arange(n, dtype=np.int32))


def _offsets(scroller: ArrowScroller, beat: float, seconds: float) -> list[float]:
    idx, off = scroller.visible(beat, seconds, 1e9, 1e9)
    assert idx.tolist() == list(range(len(scroller.notes)))
    return off.tolist()


def test_stepmania_pixel_scale() -> None:
    """64 pixels a beat at 1x on StepMania's 480-pixel screen: 96 at 720, 192 for 2x; 2x at 1080 is 288."""
    assert pixels_per_spacing(480) == 64.0 and pixels_per_spacing(720) == 96.0
    assert 2 * pixels_per_spacing(1080) == 288.0


def test_xmod_counts_beats_through_bpm_changes_and_stops() -> None:
    timing = TimingMap(0.0, [(0.0, 120.0), (4.0, 60.0)], stops=[(2.0, 1.0)])
    scroller = ArrowScroller(_track([1.0, 2.0, 4.0, 6.0], timing), ChartScroll(timing), SpeedMod("x", 2.0), 120.0)
    assert _offsets(scroller, 0.0, 0.0) == [2.0, 4.0, 8.0, 12.0]
    # In the stop at beat 2 (1 s to 2 s) the arrows stand still.
    assert _offsets(scroller, 2.0, 1.5) == [-2.0, 0.0, 4.0, 8.0]


def test_cmod_counts_seconds_blind_to_bpm_changes_and_stops() -> None:
    """C240 is 4 spacings a second: beat 1 at 0.5 s, beat 2 at 1 s, the 1 s stop, beat 4 at 3 s, beat 6 at
    3 + 2 s (60 BPM)."""
    timing = TimingMap(0.0, [(0.0, 120.0), (4.0, 60.0)], stops=[(2.0, 1.0)])
    scroller = ArrowScroller(_track([1.0, 2.0, 4.0, 6.0], timing), ChartScroll(timing), SpeedMod("c", 240.0), 120.0)
    assert _offsets(scroller, 0.0, 0.0) == [2.0, 4.0, 12.0, 20.0]
    assert _offsets(scroller, 2.0, 1.5) == [-4.0, -2.0, 6.0, 14.0]  # moving through the stop


def test_cmod_ignores_scrolls_and_speeds() -> None:
    timing = TimingMap(0.0, [(0.0, 120.0)])
    scroll = ChartScroll(timing, [(0.0, 0.5)], [(0.0, 3.0, 0.0, False)])
    notes = _track([2.0, 4.0], timing)
    assert _offsets(ArrowScroller(notes, scroll, SpeedMod("c", 120.0), 120.0), 0.0, 0.0) == [2.0, 4.0]
    assert _offsets(ArrowScroller(notes, scroll, SpeedMod("x", 1.0), 120.0), 0.0, 0.0) == [3.0, 6.0]


def test_mmod_reads_the_songs_top_bpm_capped_at_600() -> None:
    """M600 on a song shown as 150-300 BPM is 2x; on one shown up to 1000, read at MModHighCap 600, 1x."""
    assert read_bpm(300.0) == 300.0 and read_bpm(1000.0) == 600.0 and read_bpm(0.0) == 60.0
    timing = TimingMap(0.0, [(0.0, 150.0)])
    notes = _track([1.0], timing)
    assert _offsets(ArrowScroller(notes, ChartScroll(timing), SpeedMod("m", 600.0), read_bpm(300.0)), 0, 0) == [2.0]
    assert _offsets(ArrowScroller(notes, ChartScroll(timing), SpeedMod("m", 600.0), read_bpm(1e3)), 0, 0) == [1.0]


def test_scrolls_give_displayed_beats() -> None:
    """#SCROLLS 0=1,4=0.5,8=2: beat 6 shows at 5, 8 at 6, 9 at 8; a first scroll at beat 2 reaches back."""
    scroll = ChartScroll(None, [(0.0, 1.0), (4.0, 0.5), (8.0, 2.0)])
    np.testing.assert_array_equal(scroll.displayed_beat(np.array([0.0, 4.0, 6.0, 8.0, 9.0])), [0, 4, 5, 6, 8])
    late = ChartScroll(None, [(2.0, 0.5)])
    assert late.displayed_beat(0.0) == 1.0 and late.displayed_beat(2.0) == 2.0 and late.displayed_beat(4.0) == 3.0
    assert ChartScroll(None, [(0.0, 1.0), (4.0, 3.0), (4.0, 0.5)]).displayed_beat(6.0) == 5.0  # the later wins


def test_speeds_ease_over_their_length_in_beats_or_seconds() -> None:
    """At 120 BPM beat 4 comes at 2 s and beat 6 at 3 s: a speed of 2 over 2 beats (or 1 s) is 1.5 halfway."""
    timing = TimingMap(0.0, [(0.0, 120.0)])
    for speeds in ([(0.0, 1.0, 0.0, False), (4.0, 2.0, 2.0, False)], [(0.0, 1.0, 0.0, False), (4.0, 2.0, 1.0, True)],
                   [(4.0, 2.0, 2.0, False)]):
        scroll = ChartScroll(timing, (), speeds)
        assert [scroll.speed_percent(b, b / 2) for b in (2.0, 4.0, 5.0, 6.0, 8.0)] == [1.0, 1.0, 1.5, 2.0, 2.0]
    assert ChartScroll(timing, (), [(4.0, 0.5, 0.0, False)]).speed_percent(0.0, 0.0) == 0.5  # no easing: at once


def test_a_speed_starts_when_its_beat_is_reached_before_a_delay_on_it() -> None:
    timing = TimingMap(0.0, [(0.0, 120.0)], delays=[(4.0, 1.0)])
    scroll = ChartScroll(timing, (), [(0.0, 1.0, 0.0, False), (4.0, 2.0, 1.0, True)])
    assert scroll.speed_percent(4.0, 2.5) == 1.5  # the delay runs 2 s to 3 s, the speed eases over 2 s to 3 s


def test_xmod_applies_scrolls_and_the_speed_at_the_song_position() -> None:
    timing = TimingMap(0.0, [(0.0, 120.0)])
    scroll = ChartScroll(timing, [(0.0, 1.0), (4.0, 0.5)], [(0.0, 2.0, 0.0, False)])
    scroller = ArrowScroller(_track([2.0, 6.0], timing), scroll, SpeedMod("x", 1.5), 120.0)
    assert _offsets(scroller, 0.0, 0.0) == [6.0, 15.0]  # (2, 5 displayed) x 2 (speed) x 1.5


def test_only_the_notes_near_the_receptors_are_placed() -> None:
    timing = TimingMap(0.0, [(0.0, 150.0)])
    notes = _track(list(np.arange(0.0, 2000.0, 0.25)), timing)
    for mod in (SpeedMod("x", 2.0), SpeedMod("c", 300.0)):
        scroller = ArrowScroller(notes, ChartScroll(timing), mod, 150.0)
        idx, off = scroller.visible(400.0, 160.0, 1.0, 6.0)
        origin, scale = scroller.factor(400.0, 160.0)
        key = notes.time if mod.kind == "c" else notes.beat
        every = (key - origin) * scale
        np.testing.assert_array_equal(idx, np.flatnonzero((every >= -1.0) & (every <= 6.0)))
        np.testing.assert_allclose(off, every[idx])
        assert 0 < len(idx) < 30


@pytest.mark.parametrize(("text", "shown"), [("2x", "2x"), ("1.5X", "1.5x"), (" c450 ", "C450"), ("M600", "M600"),
                                             ("0.25x", "0.25x")])
def test_speed_mods_are_written_as_stepmania_writes_them(text: str, shown: str) -> None:
    assert str(SpeedMod.parse(text)) == shown


@pytest.mark.parametrize("text", ["fast", "2", "0x", "C5", "nanx", "1e400x", "x2", "C" + "9" * 400, "-2x"])
def test_a_bad_speed_mod_is_one_clear_error(text: str) -> None:
    with pytest.raises(ValueError, match="speed mod"):
        SpeedMod.parse(text)


def test_speed_mods_are_per_player_settings_checked_when_read() -> None:
    settings, warnings = settings_from_dict({"speed_p1": "c300", "speed_p2": "M650"})
    assert warnings == [] and [str(m) for m in speed_mods(settings)] == ["C300", "M650"]
    settings, warnings = settings_from_dict({"speed_p1": "warp 9", "speed_p2": 3})
    assert (settings.speed_p1, settings.speed_p2) == ("2x", "2x") and len(warnings) == 2
    assert "'speed_p1'" in warnings[0] and "speed mod" in warnings[0]
    legacy, warnings = settings_from_dict({"scroll_speed": 3.5})  # a settings file from before speed mods
    assert warnings == [] and (legacy.speed_p1, legacy.speed_p2) == ("3.5x", "3.5x")
    assert settings_from_dict({"scroll_speed": 3.5, "speed_p2": "C400"})[0].speed_p2 == "C400"
    assert "scroll_speed" in settings_from_dict({"scroll_speed": "fast"})[1][0]


def test_the_options_rows_step_each_players_mod() -> None:
    rows = [r for r in option_rows(lambda: ()) if isinstance(r, SpeedRow)]
    assert [r.label for r in rows] == ["P1 speed", "P2 speed"]
    settings = Settings()
    rows[0].adjust(settings, 1, False)
    rows[1].next_kind(settings)
    assert (settings.speed_p1, settings.speed_p2) == ("2.25x", "C400")
    rows[1].adjust(settings, -1, True)
    rows[1].next_kind(settings)
    assert settings.speed_p2 == "M300" and rows[1].value(settings) == "M300 (MMod, top BPM)"
    rows[1].next_kind(settings)
    assert settings.speed_p2 == "1.5x"


def test_ssc_scrolls_and_speeds_reach_the_chart(tmp_path: Path) -> None:
    notes = "1000\n0100\n0010\n0001"
    own = {"BPMS": "0=120", "SCROLLS": "0=1,2=0.5,-1=3,bad", "SPEEDS": "0=1=0=0,2=2=1=1,3=4,1=2=-1=0"}
    song = load_song(write_song(tmp_path / "a", "s", ssc_text([ChartSpec(notes, timing=own)]), suffix=".ssc"))
    scroll = song.charts[0].scroll
    assert scroll.displayed_beat(4.0) == 3.0 and scroll.speeds == ((0.0, 1.0, 0.0, False), (2.0, 2.0, 1.0, True))
    assert scroll.speed_percent(2.0, 1.5) == 1.5
    assert song.warnings == (
        "Hard chart: #SCROLLS: 1 entr(ies) that are not numbers enough ignored, e.g. 'bad' (as StepMania does)",
        "Hard chart: #SPEEDS: 1 entr(ies) that are not numbers enough ignored, e.g. '3=4' (as StepMania does)",
        "Hard chart: #SCROLLS/#SPEEDS: 2 entr(ies) before beat 0 or of a negative length ignored (as StepMania does)")
    sm = load_song(write_song(tmp_path / "b", "s", sm_text([ChartSpec(notes)], SCROLLS="0=0.5")))
    assert not sm.charts[0].scroll.changes  # StepMania's .sm loader has no #SCROLLS
    assert sm.charts[0].unsupported == ("SCROLLS ignored (StepMania reads it from .ssc files only)",)
