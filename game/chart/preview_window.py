"""Where a song's music preview starts and how long it plays, as StepMania picks them.

StepMania (src/Song.cpp, ``Song::TidyUpData``): a #SAMPLESTART that is missing or 0, a #SAMPLELENGTH of 0, or a
sample that runs past the end of the music starts the sample at beat 100 of the song's timing; if that too runs
past the end, at half the beat of the last note, rounded and moved back to the start of its measure (a multiple
of 4 beats). A #SAMPLELENGTH missing or not above 0 is ``DEFAULT_MUSIC_SAMPLE_LENGTH``, 12 seconds.
"""

from __future__ import annotations

from typing import Protocol

__all__ = ["DEFAULT_SAMPLE_LENGTH", "FALLBACK_BEAT", "sample_window"]

DEFAULT_SAMPLE_LENGTH = 12.0  # StepMania's DEFAULT_MUSIC_SAMPLE_LENGTH
FALLBACK_BEAT = 100.0


class BeatTime(Protocol):
    """Beat <-> seconds (``game.chart.timing.TimingMap``)."""

    def seconds_at(self, beats: float) -> float: ...

    def beat_at(self, seconds: float) -> float: ...


def sample_window(start: float, length: float, music_s: float, timing: BeatTime,
                  last_note_s: float) -> tuple[float, float]:
    """(start, length) in seconds of the preview: ``start`` and ``length`` as the simfile gives them (0 when
    missing), ``music_s`` the music's length, ``last_note_s`` when the last note of any chart ends."""
    if start <= 0.0 or length == 0.0 or start + length > music_s:
        start = float(timing.seconds_at(FALLBACK_BEAT))
        if start + length > music_s:
            beat = max(0, round(float(timing.beat_at(last_note_s)) / 2))
            start = float(timing.seconds_at(float(beat - beat % 4)))
    if length <= 0.0:
        length = DEFAULT_SAMPLE_LENGTH
    return max(0.0, start), length
