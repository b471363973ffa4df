"""Whole frames per stage: milliseconds split by pass, with and without the static shadow-map cache and the
dancer, the passes run and the GL calls made; and the issue's target check on Stonehenge.

The target check draws Stonehenge, the arrow track and the dancer as the game does (static map cached, moving
casters blitted in, frustum and back-face culling) and from scratch (every caster redrawn into the map each
frame, ``dynamic_update = "redraw"``, and no culling of items or faces); the ratio of their frame times is the
speed-up. Three more renderers each leave out one of the three (``TARGET_VARIANTS``): what each one buys.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from game.bench.scenes import offscreen_target, release_target
from game.bench.timers import FrameTimer, median_ms, pass_timing
from game.paths import BUNDLED_SONGS, UI_FONT

if TYPE_CHECKING:
    from game.chart.song import Chart
    from game.render.context import RenderContext
    from game.render.stage_renderer import StageRenderer
    from game.stages.stage import DancerDesc, StageDescriptor

# (name, shadow effect overrides, frustum culling, back-face culling) of the target check's renderers
REDRAW = {"dynamic_update": "redraw"}
TARGET_VARIANTS = (("game", {}, True, True), ("no_map_cache", REDRAW, True, True),
                   ("no_frustum_culling", {}, False, True), ("no_back_face_culling", {}, True, False),
                   ("from_scratch", REDRAW, False, False))
FRAME_STEP_S = 1.0 / 60.0
START_S = 12.0  # song time of the first timed frame: notes on screen, the dancer mid-song


def bench_chart(songs_dir: Path = BUNDLED_SONGS) -> Chart | None:
    """A chart of the first bundled song (Medium where there is one), or None without songs."""
    from game.chart.library import scan_songs

    songs, _ = scan_songs([songs_dir])
    for song in sorted(songs, key=lambda s: s.name):
        if song.charts:
            return next((c for c in song.charts if c.difficulty == "Medium"), song.charts[0])
    return None


class Extras:
    """The per-frame additions to a stage: the dancer (``game.dancer``) and the arrow track, either optional."""

    def __init__(self, ctx: RenderContext, chart: Chart | None, dancer: bool, track: bool,
                 placement: DancerDesc | None = None) -> None:
        self.ctx = ctx
        self.dancer = self.track = self.frame = self.session = None
        self.notes: list[str] = []
        if chart is None:
            self.notes.append("no bundled chart: no dancer and no track")
            return
        if dancer:
            try:
                from game.dancer.layout import placement_of
                from game.dancer.motion import DancerMotion
                from game.render.dancer_view import DancerView
            except ImportError as exc:
                self.notes.append(f"dancer not importable ({exc}); frames without it")
            else:  # placed by the stage's [dancer] table, as gameplay places it
                self.dancer = DancerView(ctx, DancerMotion.from_chart(chart),
                                         None if placement is None else placement_of(placement))
        if track:
            self._open_track(chart)

    def _open_track(self, chart: Chart) -> None:
        from game.play import PlaySession, TimingWindows
        from game.render.batch2d import Batch2D
        from game.render.text import TextRenderer
        from game.screens.base import Frame
        from game.screens.track_view import TrackView

        batch = Batch2D(self.ctx)
        text = TextRenderer(self.ctx, batch=batch, font_path=UI_FONT)
        self.frame = Frame(ctx=self.ctx, batch=batch, text=text, width=0, height=0)
        self.track = TrackView([chart])
        self.session = PlaySession(chart.notes, TimingWindows.stepmania())

    def items(self, t: float) -> list:
        """The dancer's draw items at song time ``t`` (none without a dancer)."""
        return self.dancer.items(t) if self.dancer is not None else []

    def draw_track(self, t: float, size: tuple[int, int]) -> None:
        """The track over the bound framebuffer, as gameplay draws it."""
        if self.track is None:
            return
        self.frame.width, self.frame.height = size
        self.session.advance(t)
        self.track.draw(self.frame, self.session.snapshot(t), t)

    def release(self) -> None:
        """Free the dancer's meshes and the track's batch and text."""
        if self.dancer is not None:
            self.dancer.release()
        if self.frame is not None:
            self.frame.text.release()
            self.frame.batch.release()


def _drawer(renderer: StageRenderer, extras: Extras, target: Any, size: tuple[int, int],
            fresh_map: bool, split: dict[str, list[float]] | None = None) -> Callable[[int], None]:
    """One frame's drawing at frame index k; ``split`` collects the CPU seconds of its parts."""
    def draw(k: int) -> None:
        t = START_S + k * FRAME_STEP_S
        if fresh_map and renderer.effect is not None:
            renderer.effect.invalidate_static()
        target.use()
        start = time.perf_counter()
        items = extras.items(t)
        posed = time.perf_counter()
        renderer.render(t, size, items)
        staged = time.perf_counter()
        extras.draw_track(t, size)
        if split is not None:
            for part, seconds in (("dancer", posed - start), ("stage", staged - posed),
                                  ("track", time.perf_counter() - staged)):
                split.setdefault(part, []).append(seconds)
    return draw


def stage_frames(ctx: RenderContext, descriptor: StageDescriptor, size: tuple[int, int], frames: int,
                 timer: FrameTimer, chart: Chart | None, gpu: bool,
                 shadow_params: dict | None = None) -> dict[str, Any]:
    """Frame figures of one stage for each of: cache on/off (shadow stages) x dancer on/off.

    ``shadow_params`` override the effect's parameters of shadow stages (e.g. map size and filter).
    """
    from game.render.stage_renderer import StageRenderer

    renderer = StageRenderer(ctx, descriptor, None, shadow_params if descriptor.effect == "shadow" else None)
    target = offscreen_target(ctx, size, "bench:frames")
    extras = {flag: Extras(ctx, chart, dancer=flag, track=False, placement=descriptor.dancer)
              for flag in (False, True)}
    shadowed = any("shadow" in name for name in renderer.effect.passes)
    runs = []
    try:
        for fresh in ((False, True) if shadowed else (False,)):
            for with_dancer in (False, True):
                draw = _drawer(renderer, extras[with_dancer], target, size, fresh)
                record = {"static_cache": not fresh, "dancer": with_dancer and extras[True].dancer is not None}
                record.update(timer.measure(draw, frames))
                record["passes"] = list(renderer.last_passes)
                with pass_timing(renderer, gpu) as spent:
                    for k in range(max(1, frames // 2)):
                        draw(k)
                record["pass_ms"] = {name: median_ms(values) for name, values in spent.items()}
                runs.append(record)
    finally:
        for extra in extras.values():
            extra.release()
        release_target(target)
        renderer.release()
    return {"stage": descriptor.name, "effect": renderer.effect_name, "size": list(size),
            "passes": runs[0]["passes"], "may_run": list(_may_run(descriptor)), "runs": runs,
            "notes": extras[True].notes}


def _may_run(descriptor: StageDescriptor) -> Sequence[str]:
    from game.render.effects import effect_class

    return effect_class(descriptor.effect).passes


def target_check(ctx: RenderContext, descriptor: StageDescriptor, size: tuple[int, int], frames: int,
                 timer: FrameTimer, chart: Chart | None, shadow_params: dict | None = None) -> dict[str, Any]:
    """Stonehenge + track + dancer as the game draws it against from scratch; ratio of frame rates; and the
    frame without each saving alone (``TARGET_VARIANTS``).

    The renderers take turns frame by frame, each frame in a rotated order, so a load that comes and goes on the
    machine, and the pose cache's refills, hit all alike.
    """
    from game.render.stage_renderer import StageRenderer

    extras = Extras(ctx, chart, dancer=True, track=True, placement=descriptor.dancer)
    target = offscreen_target(ctx, size, "bench:target")
    renderers: dict[str, StageRenderer] = {}
    samples: dict[str, list[dict[str, Any]]] = {}
    split: dict[str, list[float]] = {}  # the game frame's CPU time by part
    try:
        for name, update, frustum, back_faces in TARGET_VARIANTS:
            renderers[name] = StageRenderer(ctx, descriptor, None, {**(shadow_params or {}), **update}, frustum,
                                            back_faces)
        draws = {name: _drawer(renderer, extras, target, size, False, split if name == "game" else None)
                 for name, renderer in renderers.items()}
        names = list(draws)
        for k in range(frames + 1):
            # the first to draw frame k pays for what all share (the dancer's pose cache refill): take turns
            for name in names[k % len(names):] + names[:k % len(names)]:
                figures = timer.measure(lambda _, _draw=draws[name], _k=k: _draw(_k), 1, warmup=0)
                if k:  # the first frame of each renders the static map and compiles: not timed
                    samples.setdefault(name, []).append(figures)
            if not k:
                split.clear()
        results = {name: _medians(rows) | {"passes": list(renderers[name].last_passes),
                                           "culled": len(renderers[name].last_culled)}
                   for name, rows in samples.items()}
        results["game"]["cpu_split_ms"] = {part: median_ms(values) for part, values in split.items()}
    finally:
        for renderer in renderers.values():
            renderer.release()
        release_target(target)
        extras.release()
    game_ms = results["game"]["frame_ms"]
    ratio = results["from_scratch"]["frame_ms"] / game_ms
    return {"stage": descriptor.name, "size": list(size), "params": shadow_params or {},
            "dancer": extras.dancer is not None, "track": extras.track is not None, **results, "speedup": ratio,
            "target": 2.0, "met": ratio >= 2.0, "notes": extras.notes,
            "variants": [{"variant": name, **{k: results[name][k] for k in ("frame_ms", "cpu_ms", "gpu_ms",
                                                                             "gl_calls", "culled")},
                          "x_game": results[name]["frame_ms"] / game_ms} for name, *_ in TARGET_VARIANTS]}


def _medians(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Per key, the median of the rows' numbers (None where a row has none)."""
    out = {}
    for key in rows[0]:
        values = [row[key] for row in rows if row[key] is not None]
        out[key] = float(statistics.median(values)) if values else None
    return out
