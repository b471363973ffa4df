"""The bench's target check on the real Stonehenge stage (tiny frames): the game against from scratch and each
saving left out alone, with what each renderer skipped (timings are the bench's business, not asserted here)."""

from __future__ import annotations

from game.bench.frames import TARGET_VARIANTS, bench_chart, target_check
from game.bench.report import markdown
from game.bench.timers import FrameTimer
from game.render.context import RenderContext
from game.stages import find_stage


def test_target_check_measures_every_variant(ctx: RenderContext) -> None:
    timer = FrameTimer(ctx)
    try:
        result = target_check(ctx, find_stage("stonehenge"), (64, 36), 1, timer, bench_chart())
    finally:
        timer.release()
    names = [name for name, *_ in TARGET_VARIANTS]
    assert [row["variant"] for row in result["variants"]] == names
    assert result["dancer"] and result["track"] and result["variants"][0]["x_game"] == 1.0
    assert result["speedup"] == result["from_scratch"]["frame_ms"] / result["game"]["frame_ms"]
    rows = {row["variant"]: row for row in result["variants"]}
    # the dancer moves: every renderer updates the map each frame; the game blits the static map back,
    # the redrawing ones draw every static caster again, which takes more calls
    assert all("shadow_dynamic" in result[name]["passes"] for name in names)
    assert rows["from_scratch"]["gl_calls"] > rows["game"]["gl_calls"]
    assert rows["no_map_cache"]["gl_calls"] > rows["game"]["gl_calls"]
    assert rows["no_frustum_culling"]["culled"] == rows["from_scratch"]["culled"] == 0
    meta = {"date": "now", "renderer": {"renderer": "r", "vendor": "v", "version": "4.5"}, "python": "3.11",
            "machine": "x86_64", "notes": []}
    report = markdown({"meta": meta, "target": result})
    assert "**" in report and all(f"| {name} |" in report for name in names)
