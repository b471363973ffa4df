"""A chart's (or song's) timing tags as StepMania's loaders read them, each number through ``game.chart.fields``.

``.ssc`` and ``.sm`` differ on negative numbers: StepMania's SSC loader drops a BPM or a stop that is not positive
(``SSCLoader::ProcessBPMs``/``ProcessStops`` keep only ``beat >= 0 && value > 0``), while its SM loader turns
negative BPMs and stops into warps (``SMLoader::ProcessBPMsAndStops``, which :class:`TimingMap` follows; a negative
BPM that lasts to the end warps to the end). Each difference from a plain reading is one warning line.
"""

from __future__ import annotations

from simfile.types import Chart as SimfileChart
from simfile.types import Simfile

from game.chart.fields import MAX_BEAT, MAX_BPM, MAX_SECONDS, FieldError, beat_rows, beat_values, tag_number
from game.chart.scroll import ChartScroll
from game.chart.timing import TimingMap

__all__ = ["TimingTagError", "chart_scroll", "fake_ranges", "timing_map"]

DEFAULT_BPM = 60.0  # TimingData::TidyUpData: "has no BPM segments, default provided"
Owner = Simfile | SimfileChart


class TimingTagError(ValueError):
    """Timing tags that cannot be used; the message names the tag (the caller adds the file and chart)."""


def timing_map(owner: Owner, where: str, ssc: bool, warnings: list[str]) -> TimingMap:
    """The TimingMap of a chart (``where`` names it, ending in ": ") or of the song (``where`` empty)."""
    try:
        bpms = beat_values(owner.bpms, "BPMS", (-MAX_BPM, MAX_BPM), "BPM")
        stops = beat_values(owner.stops, "STOPS", (-MAX_SECONDS, MAX_SECONDS), "length in seconds")
        delays = beat_values(owner.delays, "DELAYS", (-MAX_SECONDS, MAX_SECONDS), "length in seconds")
        warps = beat_values(owner.get("WARPS"), "WARPS", (-MAX_BEAT, MAX_BEAT), "length in beats",
                            tick_values=True)
        offset = tag_number(owner.offset, "OFFSET", -MAX_SECONDS, MAX_SECONDS)
    except FieldError as exc:
        raise TimingTagError(f"{where}{exc}") from None
    if not bpms:
        raise TimingTagError(f"{where}no #BPMS")
    if ssc:
        bpms, stops = _ssc_positive(bpms, stops, where, warnings)
    try:
        timing = TimingMap(offset, bpms, stops, delays, warps)
    except ValueError as exc:
        raise TimingTagError(f"{where}bad timing: {exc}") from None
    last_beat, last_bpm = timing.bpms[-1]
    if last_bpm < 0 and timing.endless_warp_from is not None:
        warnings.append(f"{where}#BPMS: the negative BPM at beat {last_beat:g} lasts to the end of the chart, "
                        "so the rest is warped over (as StepMania does)")
    return timing


def _ssc_positive(bpms: list[tuple[float, float]], stops: list[tuple[float, float]], where: str,
                  warnings: list[str]) -> tuple[list[tuple[float, float]], list[tuple[float, float]]]:
    """StepMania's SSC loader keeps a BPM or a stop only at a beat >= 0 and with a value > 0."""
    kept_bpms = [(b, v) for b, v in bpms if b >= 0 and v > 0]
    kept_stops = [(b, v) for b, v in stops if b < 0 or v > 0]  # stops before beat 0 are ignored anyway
    if len(kept_bpms) < len(bpms):
        warnings.append(f"{where}#BPMS: {len(bpms) - len(kept_bpms)} BPM(s) not positive or before beat 0 "
                        "ignored (as StepMania does in .ssc files; it warps over negative ones only in .sm files)")
    if not kept_bpms:
        warnings.append(f"{where}#BPMS: no BPM left, so {DEFAULT_BPM:g} BPM (as StepMania does)")
        kept_bpms = [(0.0, DEFAULT_BPM)]
    if len(kept_stops) < len(stops):
        warnings.append(f"{where}#STOPS: {len(stops) - len(kept_stops)} stop(s) not positive ignored "
                        "(as StepMania does in .ssc files; it warps over negative ones only in .sm files)")
    return kept_bpms, kept_stops


def fake_ranges(text: str | None, where: str) -> list[tuple[float, float]]:
    """#FAKES as (start beat, length) pairs; lengths <= 0 are ignored (as StepMania does)."""
    try:
        pairs = beat_values(text, "FAKES", (-MAX_BEAT, MAX_BEAT), "length in beats")
    except FieldError as exc:
        raise TimingTagError(f"{where}{exc}") from None
    return [(beat, length) for beat, length in pairs if length > 0]


def chart_scroll(owner: Owner, timing: TimingMap, where: str, warnings: list[str]) -> ChartScroll:
    """#SCROLLS (``beat=ratio``) and #SPEEDS (``beat=ratio=length=unit``, the unit 0 for beats, else seconds;
    ``beat=ratio=length`` means beats) as StepMania's loaders read them: an entry with too few fields, a beat before
    0 or a negative length is skipped (``SSCLoader::ProcessScrolls``, ``SMLoader::ProcessSpeeds``)."""
    scrolls, bad_scrolls = beat_rows(owner.get("SCROLLS"), 2, 2)
    speed_rows, bad_speeds = beat_rows(owner.get("SPEEDS"), 3, 4)
    before = len(scrolls) + len(speed_rows)
    kept_scrolls = [(b, r) for b, r in scrolls if b >= 0]
    speeds = [(b, r, d, bool(int(u[0])) if u else False) for b, r, d, *u in speed_rows if b >= 0 and d >= 0]
    skipped = before - len(kept_scrolls) - len(speeds)
    for tag, bad in (("SCROLLS", bad_scrolls), ("SPEEDS", bad_speeds)):
        if bad:
            warnings.append(f"{where}#{tag}: {len(bad)} entr(ies) that are not numbers enough ignored, "
                            f"e.g. {bad[0]} (as StepMania does)")
    if skipped:
        warnings.append(f"{where}#SCROLLS/#SPEEDS: {skipped} entr(ies) before beat 0 or of a negative length "
                        "ignored (as StepMania does)")
    return ChartScroll(timing, kept_scrolls, speeds)
