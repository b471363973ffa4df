"""The benchmark run: every section in turn on one offscreen GL context, collected into one dict.

The reliability sections run last: ``soak`` plays the demo songs back to back in the bench's window
(``game.bench.soak``), ``fuzz`` feeds damaged files to the loaders (``game.bench.fuzz``, needs hypothesis).
``autochart`` measures the step-chart maker on real music (``game.bench.autochart``; the real set is fetched
through apt when absent) and on the bundled songs.

A section that fails records its error (one line) and the run goes on; the report shows it. Stonehenge is
benchmarked when its stage file exists, else skipped with a note.
"""

from __future__ import annotations

import datetime
import platform
import tempfile
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from game.bench.shadow_sweep import SweepConfig

if TYPE_CHECKING:
    from game.render.context import RenderContext
    from game.render.window import Window

STONEHENGE = "stonehenge"


@dataclass(frozen=True)
class BenchConfig:
    """What one run measures, and how much."""

    synthetic: SweepConfig = SweepConfig()
    stage: SweepConfig = SweepConfig(mask_size=(192, 108))
    frame_size: tuple[int, int] = (1280, 720)
    frames: int = 5
    target_size: tuple[int, int] = (1280, 720)
    target_frames: int = 15  # the ratio's median over this many alternating frame pairs (the machine's load varies)
    gpu_timers: bool = False
    judgment_charts: int = 6
    clock_s: float = 600.0
    dynamic_sizes: tuple[int, ...] = (512, 1024, 2048, 4096)
    stages: tuple[str, ...] = ()  # empty: every bundled stage
    stage_params: dict = field(default_factory=dict)  # shadow effect overrides of the frame sections' stages
    soak_song_s: float = 600.0  # song time the soak plays back to back
    soak_play_cap_s: float | None = None  # each play cut here (None: whole songs)
    soak_fps: float = 10.0
    fuzz_cases: int | None = None  # per fuzz target; None: the test suite's counts (game.bench.fuzz.CASES)
    input_size: tuple[int, int] = (640, 360)  # the bench window's size when ``input`` runs (its render load)
    input_fps: tuple[int, ...] = (10, 30, 60, 144)
    input_seconds: float = 30.0  # of song past the first note, per source and frame rate
    library_sizes: tuple[int, ...] = (1000, 10000)  # song folders of each library the library section builds
    sections: tuple[str, ...] = field(default=("shadow", "bias", "shading", "dynamic_update", "sky", "frames",
                                               "target", "timing", "loading", "library", "input", "soak",
                                               "fuzz", "autochart"))


QUICK = BenchConfig(
    synthetic=SweepConfig(sizes=(256, 1024, 2048), mask_size=(128, 96), frame_size=(320, 180), frames=2),
    stage=SweepConfig(sizes=(1024, 2048), filters=("none", "gauss3", "pcss"), mask_size=(128, 72),
                      frame_size=(320, 180), frames=2),
    frame_size=(480, 270), frames=2, target_frames=3, judgment_charts=2, dynamic_sizes=(1024,),
    stages=("simple", "stonehenge"), soak_song_s=60.0, soak_play_cap_s=20.0, soak_fps=4.0, fuzz_cases=200,
    input_seconds=8.0, library_sizes=(300,))
GL_FREE_SECTIONS = frozenset({"library"})  # run without a GL context when only these are asked for


def _section(results: dict, name: str, log: Callable[[str], None], work: Callable[[], Any]) -> None:
    start = time.perf_counter()
    try:
        results[name] = work()
    except Exception as exc:  # noqa: BLE001 - one broken section must not lose the others' figures
        results[name] = {"error": f"{type(exc).__name__}: {str(exc).strip().splitlines()[0] if str(exc) else ''}"}
    results.setdefault("seconds", {})[name] = round(time.perf_counter() - start, 2)
    log(f"bench: {name} done in {results['seconds'][name]:.1f} s")


def _stage_descriptors(names: tuple[str, ...]) -> list:
    from game.stages import BUNDLED_STAGES, find_stage, scan_stages

    if names:
        found = []
        for name in names:
            if (BUNDLED_STAGES / f"{name}.toml").exists():
                found.append(find_stage(name))
        return found
    stages, _ = scan_stages([BUNDLED_STAGES])
    return stages


def run_bench(config: BenchConfig, log: Callable[[str], None] = print) -> dict[str, Any]:
    """Run the configured sections; returns the results (see bench.md for what each holds)."""
    if set(config.sections) <= GL_FREE_SECTIONS:
        return _run_gl_free(config, log)
    from game.render.window import Window

    # The frame sections draw offscreen; the input section plays in the window, so it is sized for a real load.
    size = config.input_size if "input" in config.sections else (64, 64)
    window = Window.create(size=size, title="cam2dance bench", headless=True, vsync=False)
    try:
        return _run(window, config, log)
    finally:
        window.close()


def _meta(config: BenchConfig, renderer: dict, gl_version: list, notes: list[str]) -> dict[str, Any]:
    return {"date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"), "renderer": renderer,
            "gl_version": gl_version, "python": platform.python_version(), "machine": platform.machine(),
            "processor": platform.processor(), "config": asdict(config), "notes": notes}


def _library(config: BenchConfig, log: Callable[[str], None]) -> list[dict]:
    from game.bench.library import library_bench

    return library_bench(config.library_sizes, log)


def _run_gl_free(config: BenchConfig, log: Callable[[str], None]) -> dict[str, Any]:
    """The GL-free sections alone, with no window (the library section)."""
    results: dict[str, Any] = {"meta": _meta(config, {"renderer": "none (GL-free sections only)", "vendor": "-",
                                                      "version": "-"}, [], [])}
    if "library" in config.sections:
        _section(results, "library", log, lambda: _library(config, log))
    return results


def _soak(window: Window, config: BenchConfig) -> dict[str, Any]:
    from game.bench.soak import run_soak

    with tempfile.TemporaryDirectory(prefix="cam2dance-soak-") as tmp:
        figures = run_soak(config.soak_song_s, Path(tmp), play_cap_s=config.soak_play_cap_s, fps=config.soak_fps,
                           window=window)
    return {**figures.record(), "fps": config.soak_fps, "play_cap_s": config.soak_play_cap_s,
            "window": list(window.size)}


def _input(window: Window, config: BenchConfig, results: dict[str, Any]) -> list[dict]:
    """The ``input`` records; the live-versus-replay check goes beside them, as ``input_replay``."""
    from game.bench.input_stamps import input_section

    out = input_section(window, config.input_fps, config.input_seconds)
    results["input_replay"] = out["live_vs_replay"]
    return out["records"]


def _fuzz(config: BenchConfig, log: Callable[[str], None], ctx: RenderContext) -> dict[str, Any]:
    from game.bench.fuzz import fuzz_all

    with tempfile.TemporaryDirectory(prefix="cam2dance-fuzz-") as tmp:
        return fuzz_all(Path(tmp), config.fuzz_cases, log, ctx)  # drawn text on the bench's own context


def _autochart(results: dict[str, Any], log: Callable[[str], None]) -> list[dict]:
    from game.bench.autochart import autochart_bench

    records, missing = autochart_bench(log)
    if missing:
        results["meta"]["notes"].append(f"autochart: real set not measured ({missing})")
    return records


def _run(window: Window, config: BenchConfig, log: Callable[[str], None]) -> dict[str, Any]:
    from game.bench.dynamic import measure as dynamic_measure
    from game.bench.frames import bench_chart, stage_frames, target_check
    from game.bench.loading import stage_loading
    from game.bench.scenes import stage_scene, synthetic_scene
    from game.bench.shading import phong_accuracy, toon_accuracy
    from game.bench.shadow_sweep import bias_sweep, sweep
    from game.bench.sky import sky_resolutions
    from game.bench.timers import FrameTimer
    from game.bench.timing import audio_clock, judgment_error
    from game.stages import BUNDLED_STAGES, find_stage

    ctx = window.ctx
    has_stonehenge = (BUNDLED_STAGES / f"{STONEHENGE}.toml").exists()
    results: dict[str, Any] = {"meta": _meta(config, ctx.info, list(ctx.version), [] if has_stonehenge else [
        f"{STONEHENGE}: assets/stages/{STONEHENGE}.toml is missing; skipped"])}
    timer = FrameTimer(ctx, gpu=config.gpu_timers)
    chart = bench_chart()
    sections = set(config.sections)

    def sweep_all() -> list[dict]:
        records = []
        scene = synthetic_scene(ctx, config.synthetic.mask_size)
        try:
            records += sweep(ctx, scene, config.synthetic, timer)
        finally:
            scene.release()
        if has_stonehenge:
            scene = stage_scene(ctx, find_stage(STONEHENGE), config.stage.mask_size)
            try:
                records += sweep(ctx, scene, config.stage, timer)
            finally:
                scene.release()
        return records

    def bias() -> list[dict]:
        scene = synthetic_scene(ctx, config.synthetic.mask_size)
        try:
            return bias_sweep(ctx, scene, config.synthetic)
        finally:
            scene.release()

    def dynamic_update() -> list[dict]:
        measured = dynamic_measure(ctx, config.dynamic_sizes, frames=max(3, config.frames))
        return [{"update": update, "size": size, "ms": ms} for (update, size), ms in sorted(measured.items())]

    descriptors = _stage_descriptors(config.stages)
    work = {
        "shadow": sweep_all,
        "bias": bias,
        "shading": lambda: [phong_accuracy(ctx), toon_accuracy(ctx)],
        "dynamic_update": dynamic_update,
        "sky": lambda: [record for d in descriptors
                        for record in sky_resolutions(ctx, d, config.frame_size, config.frames, timer)],
        "frames": lambda: [stage_frames(ctx, d, config.frame_size, config.frames, timer, chart,
                                               config.gpu_timers, config.stage_params) for d in descriptors],
        "target": lambda: target_check(ctx, find_stage(STONEHENGE), config.target_size,
                                              config.target_frames, timer, chart, config.stage_params)
        if has_stonehenge else
        {"skipped": f"assets/stages/{STONEHENGE}.toml is missing"},
        "timing": lambda: {"judgment": judgment_error(limit=config.judgment_charts),
                           "audio_clock": audio_clock(config.clock_s)},
        "loading": lambda: [stage_loading(ctx, d, config.frame_size) for d in descriptors],
        "input": lambda: _input(window, config, results),
        "library": lambda: _library(config, log),
        "soak": lambda: _soak(window, config),
        "fuzz": lambda: _fuzz(config, log, ctx),
        "autochart": lambda: _autochart(results, log),
    }
    try:
        for name, job in work.items():
            if name in sections:
                _section(results, name, log, job)
    finally:
        timer.release()
    return results
