"""docs/RULES.md rule 8: the global offset -- our default, its sign against StepMania's, what the options say."""

from __future__ import annotations

import pytest

from game.audio.clock import AudioClock
from game.config import Settings
from game.play.sync_offset import audio_offset_ms, stepmania_global_offset_s
from game.screens.option_rows import option_rows


def test_stepmania_global_offset_is_the_same_shift_with_the_opposite_sign() -> None:
    # StepMania's TimingData adds GlobalOffsetSeconds to the music time before finding the beat: its
    # default -0.008 s puts every note 8 ms later in the music, which is +8 ms here.
    assert stepmania_global_offset_s(8.0) == -0.008
    assert audio_offset_ms(-0.008) == 8.0
    assert stepmania_global_offset_s(0.0) == 0.0 and str(stepmania_global_offset_s(0.0)) == "0.0"
    for ms in (-37.0, 0.0, 12.5):
        assert audio_offset_ms(stepmania_global_offset_s(ms)) == pytest.approx(ms)


def test_an_offset_shifts_notes_as_stepmanias_does() -> None:
    """StepMania's -0.008 s: the beat at music time m is the chart's beat at m - 0.008, so a note at chart time
    T is due when the music is at T + 0.008. Here, +8 ms: song time = music - 0.008, due at the same moment."""
    clock = AudioClock(user_offset_ms=audio_offset_ms(-0.008))
    clock.reset(100.0, 5.008)  # the music is at 5.008 s
    assert clock.now(100.0) == pytest.approx(5.0)  # the note at 5.0 s is due now, as in StepMania


def test_the_default_is_zero_and_the_options_say_what_it_is_in_stepmania() -> None:
    assert Settings().audio_offset_ms == 0.0
    row = next(r for r in option_rows(lambda: ("simple",)) if getattr(r, "attr", None) == "audio_offset_ms")
    settings = Settings()
    assert row.value(settings) == "+0 ms  (StepMania GlobalOffset +0.000 s)"
    row.adjust(settings, 1, True)  # ten steps right: +10 ms
    assert row.value(settings) == "+10 ms  (StepMania GlobalOffset -0.010 s)"
