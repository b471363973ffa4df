"""bench.json and bench.md from a run's results, and the summaries both carry (passes per stage, Pareto)."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from game.atomic import write_text_atomic
from game.bench.shadow_sweep import default_setting, pareto_front, recommend


def summarise(results: dict[str, Any]) -> dict[str, Any]:
    """Add ``"passes"`` (stage -> passes run) and ``"pareto"`` (scene -> front, knee, default) to results."""
    frames = results.get("frames")
    if isinstance(frames, list):
        results["passes"] = {stage["stage"]: stage["passes"] for stage in frames}
    shadow = results.get("shadow")
    if isinstance(shadow, list) and shadow:
        pareto = {}
        for scene in sorted({r["scene"] for r in shadow}):
            rows = [r for r in shadow if r["scene"] == scene]
            front = pareto_front(rows)
            knee = recommend(front)
            default = default_setting(scene)
            on_front = any((r["filter"], r["size"]) == default for r in front)
            pareto[scene] = {"front": [[r["filter"], r["size"]] for r in front], "knee": [knee["filter"], knee["size"]],
                             "default": list(default), "default_on_front": on_front}
        results["pareto"] = pareto
    return results


GPU_TARGET_CPU_MS = 2.0  # the H100 targets for the target check's game frame (1920x1080, 2048, gauss3)
GPU_TARGET_GPU_MS = 1.0


def _fmt(value: Any, digits: int = 2) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.{digits}f}"
    return str(value)


def _table(rows: Sequence[dict[str, Any]], columns: Sequence[str]) -> list[str]:
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(_fmt(row.get(c)) for c in columns) + " |" for row in rows]
    return lines


def _error_or(section: Any) -> str | None:
    return section["error"] if isinstance(section, dict) and "error" in section else None


SOAK_ROWS = (("plays", "plays"), ("song_minutes", "song-minutes"), ("fps", "frames per song-second"),
             ("window", "frame size (px)"),
             ("play_cap_s", "each play cut at (s)"), ("heap_start_mib", "Python heap after the warm-up play (MiB)"),
             ("heap_end_mib", "Python heap at the end (MiB)"), ("heap_kib_per_song_min", "heap growth (KiB/song-min)"),
             ("rss_start_mib", "RSS after the warm-up play (MiB)"), ("rss_end_mib", "RSS at the end (MiB)"),
             ("rss_kib_per_song_min", "RSS growth (KiB/song-min)"), ("gl_live_per_play", "GL objects live per play"),
             ("text_cache_peak", "text textures cached, peak"), ("text_cache_max", "text cache capacity"),
             ("gl_created", "GL objects created"), ("gl_released", "GL objects released"),
             ("live_after_release", "GL objects live after release"))


def _skipped_or_failed(section: Any) -> str:
    if isinstance(section, dict) and "skipped" in section:
        return f"skipped: {section['skipped']}"
    return f"failed: {_error_or(section)}" if _error_or(section) else "not run"


LIBRARY_TARGETS = {"warm_s": 2.0, "warm_ms_per_song": 0.2, "cold_ms_per_song": 5.0, "rss_mb": 300.0,
                   "chart_load_ms": 50.0}  # issue 19's targets (warm start and memory for 10,000 songs)


def _library(results: dict[str, Any]) -> list[str]:
    """Big song libraries: cold scan, warm start (the song cache), one song changed, memory; against the targets."""
    out = ["", "## Song library", "", "Libraries of bundled-song copies and generated charts (game.bench.library), "
           "each figure in a fresh process: `cold` reads every song into a new cache, `warm` lists them from it, "
           "`change` after one simfile was edited; `rss_mb` with the warm list in hand; `chart_load_ms` is the "
           "median of five reads of the simfile of a listed ~1,000-note chart (all its charts: `song_notes` "
           "notes), what playing it reads; `chart_first_load_ms` the first, through `Chart.load`. `load_avg` is "
           "the machine's load when measured (other programs share its 2 cores).", ""]
    section = results.get("library")
    if not isinstance(section, list):
        return out + [_skipped_or_failed(section)]
    out += _table(section, ("songs", "cold_s", "cold_ms_per_song", "warm_s", "warm_ms_per_song", "change_s",
                            "rss_mb", "chart_load_ms", "chart_first_load_ms", "song_notes", "load_avg"))
    for record in section:
        checks = [(key, record.get(key), limit) for key, limit in LIBRARY_TARGETS.items()
                  if key not in ("warm_s", "rss_mb") or record.get("songs", 0) >= 10_000]
        out += ["", f"{record['songs']:,} songs: " + ", ".join(
            f"{key} {_fmt(value)} (target <= {limit:g}: {'met' if value is not None and value <= limit else 'NOT met'})"
            for key, value, limit in checks)]
        hostile = record.get("hostile")
        if hostile:
            out += ["", f"A simfile of 16,000 empty tags reads in {hostile['hostile_ms']:.1f} ms, a bundled one in "
                    f"{hostile['normal_ms']:.1f} ms."]
    return out


def _reliability(results: dict[str, Any]) -> list[str]:
    """The soak (one play after another, what grows) and the fuzz campaigns (cases and failures per loader)."""
    out = ["", "## Reliability", "", "### Soak", "",
           "The demo songs back to back in one App on a manual clock (autoplay, scores and replays saved); growth "
           "is counted from the end of the first play.", ""]
    soak = results.get("soak")
    if isinstance(soak, dict) and "plays" in soak:
        out += ["| figure | value |", "|---|---|"]
        out += [f"| {label} | {_fmt(soak.get(key))} |" for key, label in SOAK_ROWS]
    else:
        out += [_skipped_or_failed(soak)]
    out += ["", "### Fuzz", "", "Damaged copies of a valid file per loader (hypothesis); a failure is an exception "
            "other than the loader's error type, a message not naming the file, or a broken item. `text`: hostile "
            "strings drawn at every anchor and box width (a failure: an exception, a GL error, a texture over the "
            "GL limit, a rect outside its box); `image`: oversized image headers as a texture and a ramp.", ""]
    fuzz = results.get("fuzz")
    if isinstance(fuzz, dict) and "targets" in fuzz:
        rows = [{**r, "first_failure": r["first_failure"] and r["first_failure"].replace("|", "\\|")}
                for r in fuzz["targets"]]
        total = {"target": "**all**", "cases": sum(r["cases"] for r in rows),
                 "failures": sum(r["failures"] for r in rows), "seconds": sum(r["seconds"] for r in rows),
                 "slowest_case_ms": max((r["slowest_case_ms"] for r in rows), default=None)}
        out += _table([*rows, total], ("target", "cases", "failures", "seconds", "slowest_case_ms", "first_failure"))
    else:
        out += [_skipped_or_failed(fuzz)]
    return out


def _input_lines(results: dict[str, Any]) -> list[str]:
    """The ``input`` section: stamping error per source and frame rate, and the live-versus-replay check."""
    if "input" not in results:
        return []
    records = results["input"]
    out = ["", "## Input stamping", ""]
    if not isinstance(records, list):
        return out + [_skipped_or_failed(records)]
    out += ["Judged time of each press minus the instant a thread posted it into SDL's queue, while the game "
            "played the chart live at the frame cap (achieved fps: what the machine drew).", ""]
    out += _table(records, ("source", "fps", "achieved_fps", "presses", "mean_ms", "p99_ms", "max_ms",
                            "thread_priority"))
    check = results.get("input_replay")
    if isinstance(check, dict):
        out += ["", f"- live play at {check['live_fps']} fps ({check['source']}) against the same presses replayed "
                f"at {check['replay_fps']} fps: {check['notes']} notes, same judgments: {check['same_judgments']}"]
    return out


AUTOCHART_COLUMNS = ("song", "set", "true_bpm", "bpm", "bpm_error", "octave_ok", "median_beat_ms", "p95_beat_ms",
                     "bpm_changes", "true_bpm_changes", "confidence", "octave_margin", "phase_margin", "seconds",
                     "speed", "autoplay_min_pct", "grid_lag_ms", "raw_median_beat_ms")
AUTOCHART_TARGETS = ("Targets: tempo octave right on every song, BPM within 0.05 of the truth for constant-tempo "
                     "songs, median beat error <= 10 ms, no spurious BPM change, >= 20x real time after the first "
                     "run, every generated chart 100 % on autoplay.")


def _autochart(results: dict[str, Any]) -> list[str]:
    """Per song (real set and bundled) and per chart (meter and density)."""
    out = ["", "## Autochart", "", "Real set: Debian's fretsonfire-songs-sectoid (human MIDI tempo maps; the human "
           "grid placed on the audio by each song's measured lag, `grid_lag_ms`; `raw_median_beat_ms` against the "
           "MIDI grid as written). Bundled: the synthesizer's songs against their composition. " + AUTOCHART_TARGETS,
           ""]
    section = results.get("autochart")
    if not isinstance(section, list):
        return out + [_skipped_or_failed(section)]
    out += _table(section, AUTOCHART_COLUMNS)
    rows = [{"song": r["song"], **c} for r in section for c in r.get("charts", [])]
    out += ["", "Per chart: meter and density (rows a second), jumps, holds, 8th and 16th rows.", ""]
    out += _table(rows, ("song", "difficulty", "meter", "rows", "nps", "jumps", "holds", "eighths", "sixteenths"))
    return out


def markdown(results: dict[str, Any], plots: Sequence[str] = ()) -> str:
    """The readable report."""
    meta = results["meta"]
    out = ["# Cam2Dance benchmark", "",
           f"Run {meta['date']} on **{meta['renderer']['renderer']}** ({meta['renderer']['vendor']}, "
           f"OpenGL {meta['renderer']['version']}), Python {meta['python']}, {meta['machine']}.", ""]
    out += [f"- note: {note}" for note in meta["notes"]]
    if meta.get("gl_version") == []:  # a run of the GL-free sections alone: only what they measured
        return "\n".join(out + _library(results) + ["", "Section seconds: " + ", ".join(
            f"{k} {v}" for k, v in results.get("seconds", {}).items()), ""])
    out += ["", "Times: `cpu_ms` = the draw calls' return (Python + driver), `frame_ms` = with glFinish, "
            "`gpu_ms` = GL_TIME_ELAPSED (only with --gpu-timers). Medians.", ""]
    target = results.get("target")
    if isinstance(target, dict) and "speedup" in target:
        out += ["## Target check", "",
                f"{target['stage']} + track + dancer at {target['size'][0]}x{target['size'][1]}: "
                f"game {target['game']['frame_ms']:.1f} ms/frame ({target['game']['gl_calls']} GL calls), "
                f"from scratch (map redrawn every frame, no culling) {target['from_scratch']['frame_ms']:.1f} ms: "
                f"**{target['speedup']:.2f}x** (target >= 2x: {'met' if target['met'] else 'NOT met'}).", ""]
        game = target["game"]
        if game.get("gpu_ms") is not None:
            met = game["cpu_ms"] < GPU_TARGET_CPU_MS and game["gpu_ms"] < GPU_TARGET_GPU_MS
            out += [f"The game's frame: {game['cpu_ms']:.2f} ms CPU, {game['gpu_ms']:.2f} ms GPU (GPU-machine target "
                    f"< {GPU_TARGET_CPU_MS:g} ms CPU and < {GPU_TARGET_GPU_MS:g} ms GPU: "
                    f"{'met' if met else 'NOT met'}).", ""]
        if target.get("variants"):
            out += ["Each saving left out alone (x_game: frame time over the game's; culled: items the frustum "
                    "test dropped in the last frame):", ""]
            out += _table(target["variants"], ("variant", "frame_ms", "cpu_ms", "gpu_ms", "gl_calls", "culled",
                                               "x_game")) + [""]
        if game.get("cpu_split_ms"):
            out += ["CPU by part (ms): " + ", ".join(f"{part} {_fmt(ms)}" for part, ms in game["cpu_split_ms"].items())
                    + " (dancer: pose and skinning; stage: culling, sorting, every pass's calls; track: arrows and "
                    "HUD).", ""]
    shadow = results.get("shadow")
    if isinstance(shadow, list):
        out += ["## Shadows", "", "Times of the shadow effect alone with one moving caster blitted into the cached "
                "map (static_frame_ms: none; map_frame_ms: the static map redrawn each frame). Errors against "
                "shadow rays (misclassified: centre ray; leak: fully shadowed pixels shown lit; acne: fully lit "
                "shown dark; edge error: mean |visibility - 4x4 lit fraction| on partly lit pixels; coverage error: "
                "the same over all pixels, the Pareto front's error).", ""]
        out += _table(shadow, ("scene", "size", "filter", "cpu_ms", "frame_ms", "gpu_ms", "static_frame_ms",
                               "map_frame_ms", "gl_calls", "coverage_error_pct", "misclassified_pct",
                               "light_leak_pct", "acne_pct", "edge_error"))
        for scene, info in results.get("pareto", {}).items():
            out += ["", f"Pareto front ({scene}): " + ", ".join(f"{f} {s}" for f, s in info["front"])
                    + f"; knee {info['knee'][0]} {info['knee'][1]}; default {info['default'][0]} "
                    f"{info['default'][1]} {'is' if info['default_on_front'] else 'is NOT'} on the front."]
    elif _error_or(shadow):
        out += ["## Shadows", "", f"failed: {_error_or(shadow)}"]
    for name, title, columns in (
            ("bias", "Bias sweep", ("knob", "map_size", "scale", "bias_slope", "bias_constant", "normal_offset",
                                    "acne_pct", "light_leak_pct", "misclassified_pct", "edge_error")),
            ("shading", "Shading accuracy", ("effect", "pixels", "max_error_255", "within_2_pct")),
            ("dynamic_update", "Moving casters into the cached map", ("update", "size", "ms")),
            ("sky", "Sky resolution (shaded at a fraction of the frame per axis, scaled up; error against 1.0)",
             ("stage", "resolution", "cpu_ms", "frame_ms", "gpu_ms", "max_error_255", "mean_error_255",
              "within_2_pct")),
            ("loading", "Loading (disk to first frame)", ("stage", "seconds_to_first_frame", "parse_s", "build_s",
                                                          "first_frame_s", "vertices", "triangles",
                                                          "stage_file_bytes"))):
        section = results.get(name)
        out += ["", f"## {title}", ""]
        out += _table(section, columns) if isinstance(section, list) else [_skipped_or_failed(section)]
    frames = results.get("frames")
    out += ["", "## Frames per stage", ""]
    if isinstance(frames, list):
        for stage in frames:
            out += [f"**{stage['stage']}** ({stage['effect']}, {stage['size'][0]}x{stage['size'][1]}): passes "
                    f"{', '.join(stage['passes'])} (effect may run {', '.join(stage['may_run'])})"]
            rows = [{**run, "pass_ms": ", ".join(f"{k} {_fmt(v)}" for k, v in run["pass_ms"].items())}
                    for run in stage["runs"]]
            out += [""] + _table(rows, ("static_cache", "dancer", "cpu_ms", "frame_ms", "gpu_ms", "gl_calls",
                                        "draw_calls", "uniform_calls", "pass_ms")) + [""]
            out += [f"- note: {note}" for note in stage["notes"]]
    else:
        out += [_skipped_or_failed(frames)]
    timing = results.get("timing")
    out += ["", "## Timing", ""]
    if isinstance(timing, dict) and "judgment" in timing:
        j, c = timing["judgment"], timing["audio_clock"]
        out += [f"- scripted input: {j['taps']} taps over {len(j['charts'])} charts, max |offset| "
                f"{j['max_abs_offset_s']:.3g} s; same judgments at {j['frame_rates']} fps: "
                f"{j['frame_rate_independent']}",
                f"- audio clock over {c['duration_s']:.0f} s: max |deviation| {c['max_abs_ms']:.3f} ms, p99 "
                f"{c['p99_abs_ms']:.3f} ms, mean {c['mean_ms']:.3f} ms, monotonic {c['monotonic']}"]
    else:
        out += [_skipped_or_failed(timing)]
    out += _input_lines(results)
    out += _library(results)
    out += _reliability(results)
    out += _autochart(results)
    if plots:
        out += ["", "## Plots", ""] + [f"![{Path(p).stem}]({Path(p).name})" for p in plots]
    out += ["", "Section seconds: " + ", ".join(f"{k} {v}" for k, v in results.get("seconds", {}).items()), ""]
    return "\n".join(out)


def write_reports(results: dict[str, Any], out_dir: Path, plots: Sequence[str] = ()) -> tuple[Path, Path]:
    """Write DIR/bench.json and DIR/bench.md atomically."""
    out_dir.mkdir(parents=True, exist_ok=True)
    json_path, md_path = out_dir / "bench.json", out_dir / "bench.md"
    write_text_atomic(json_path, json.dumps(results, indent=1, default=str) + "\n")
    write_text_atomic(md_path, markdown(results, plots))
    return json_path, md_path

