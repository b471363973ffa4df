"""The benchmark's GL-free parts on tiny inputs: Pareto front and knee, the report, plots, parser, timing."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pytest

from game.bench.plots import bias_plot, pareto_plot, passes_plot
from game.bench.report import markdown, summarise, write_reports
from game.bench.run import QUICK, BenchConfig
from game.bench.shadow_sweep import DEFAULT_SETTING, default_setting, pareto_front, recommend
from game.bench.timing import audio_clock, judgment_error
from game.commands.bench import FILTERS, add_bench_parser, config_from_args


def _record(filter_name: str, size: int, ms: float, error: float) -> dict:
    return {"scene": "tiny", "size": size, "filter": filter_name, "cpu_ms": ms / 3, "frame_ms": ms, "gpu_ms": None,
            "map_frame_ms": 2 * ms, "gl_calls": 30, "coverage_error_pct": error, "misclassified_pct": error,
            "light_leak_pct": 0.0, "acne_pct": 0.0, "edge_error": 0.2}


RECORDS = [_record("none", 256, 1.0, 4.0), _record("gauss3", 256, 1.5, 3.0), _record("none", 2048, 2.0, 1.0),
           _record("gauss3", 2048, 2.5, 0.5), _record("pcss", 2048, 9.0, 0.6), _record("poisson", 512, 3.0, 2.0)]


def test_pareto_front_keeps_only_undominated_settings_and_the_knee_is_on_it() -> None:
    front = pareto_front(RECORDS)
    assert [(r["filter"], r["size"]) for r in front] == [("none", 256), ("gauss3", 256), ("none", 2048),
                                                         ("gauss3", 2048)]
    assert recommend(front) in front
    assert (recommend(front)["filter"], recommend(front)["size"]) == ("none", 2048)  # least normalised sum


def test_pareto_ranks_by_gpu_time_when_measured() -> None:
    records = [dict(r, gpu_ms=10.0 - r["frame_ms"]) for r in RECORDS]  # reverses the order of the times
    assert pareto_front(records)[0]["filter"] == "pcss"


def test_summary_report_and_plots_are_written(tmp_path) -> None:
    results = {"meta": {"date": "now", "renderer": {"renderer": "tiny GL", "vendor": "v", "version": "4.5"},
                        "python": "3.11", "machine": "x86_64", "notes": ["stonehenge: skipped"]},
               "shadow": RECORDS, "frames": [{"stage": "s", "effect": "toon", "size": [64, 48], "passes": ["toon"],
                                              "may_run": ["toon", "outline"], "notes": [], "runs": [
                                                  {"static_cache": True, "dancer": False, "cpu_ms": 1.0,
                                                   "frame_ms": 2.0, "gpu_ms": None, "gl_calls": 9, "draw_calls": 1,
                                                   "uniform_calls": 5, "pass_ms": {"toon": 1.5}}]}],
               "bias": [{"knob": knob, "scale": s, "acne_pct": 1.0 / (1 + s), "light_leak_pct": s,
                         "misclassified_pct": 0.1} for knob in ("polygon_offset", "normal_offset") for s in (0, 1, 2)],
               "timing": {"error": "RuntimeError: no songs"}, "seconds": {"shadow": 1.0},
               "soak": {"plays": 3, "song_minutes": 1.0, "heap_kib_per_song_min": 12.5, "gl_created": 410,
                        "gl_released": 410, "live_after_release": 0},
               "fuzz": {"targets": [{"target": "replay", "cases": 201, "failures": 0, "seconds": 0.8,
                                     "slowest_case_ms": 4.5, "first_failure": None},
                                    {"target": "stage", "cases": 205, "failures": 2, "seconds": 0.6,
                                     "slowest_case_ms": 5.9, "first_failure": "KeyError: 'a|b'"}]}}
    summarise(results)
    assert results["passes"] == {"s": ["toon"]}
    tiny = results["pareto"]["tiny"]
    assert tiny["default"] == list(DEFAULT_SETTING)
    assert tiny["default_on_front"] == (list(DEFAULT_SETTING) in tiny["front"])
    marked = summarise({"meta": results["meta"], "shadow": [*RECORDS, _record(*DEFAULT_SETTING, 0.5, 0.1)]})
    assert marked["pareto"]["tiny"]["default_on_front"]  # the fastest and the least error: on the front
    plots = [pareto_plot(RECORDS, tmp_path / "pareto.png"), bias_plot(results["bias"], tmp_path / "bias.png"),
             passes_plot(results["frames"], tmp_path / "passes.png")]
    assert all(p.stat().st_size > 5000 and p.read_bytes()[:4] == b"\x89PNG" for p in plots)
    json_path, md_path = write_reports(results, tmp_path, [str(p) for p in plots])
    assert json.loads(json_path.read_text())["pareto"]["tiny"]["knee"] == ["none", 2048]
    text = md_path.read_text()
    assert "tiny GL" in text and "stonehenge: skipped" in text and "failed: RuntimeError: no songs" in text
    assert "![pareto](pareto.png)" in text and "| tiny | 2048 | gauss3 |" in markdown(results)
    reliability = text[text.index("## Reliability"):]
    assert "| heap growth (KiB/song-min) | 12.50 |" in reliability and "| GL objects released | 410 |" in reliability
    assert "| stage | 205 | 2 | 0.60 | 5.90 | KeyError: 'a\\|b' |" in reliability
    assert "| **all** | 406 | 2 | 1.40 | 5.90 | - |" in reliability
    results["fuzz"] = {"skipped": "hypothesis not installed"}
    assert "skipped: hypothesis not installed" in markdown(results)


def test_parser_and_config() -> None:
    from game.render.effects.shadow import FILTERS as EFFECT_FILTERS

    assert FILTERS == EFFECT_FILTERS
    parser = argparse.ArgumentParser()
    add_bench_parser(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["bench", "--quick", "--gpu-timers", "--out", "x", "--size", "1920x1080",
                              "--map-size", "2048", "--filter", "gauss3", "--section", "timing", "--section", "fuzz"])
    config = config_from_args(args)
    assert config.gpu_timers and config.frame_size == (1920, 1080) == config.target_size
    assert config.stage_params == {"map_size": 2048, "filter": "gauss3"} and config.sections == ("timing", "fuzz")
    assert config.synthetic == QUICK.synthetic and BenchConfig().synthetic.sizes == (256, 512, 1024, 2048, 4096)
    assert {"soak", "fuzz"} <= set(BenchConfig().sections) and BenchConfig().fuzz_cases is None  # the tests' counts
    assert (QUICK.soak_song_s, QUICK.fuzz_cases, BenchConfig().soak_song_s) == (60.0, 200, 600.0)
    with pytest.raises(SystemExit):
        parser.parse_args(["bench", "--out", "x", "--filter", "blurry"])


def test_scripted_judgment_error_is_zero_and_frame_rate_independent() -> None:
    result = judgment_error(limit=1)
    assert result["taps"] > 20
    assert result["max_abs_offset_s"] < 1e-9 and result["frame_rate_independent"]


def test_audio_clock_follows_the_sample_position() -> None:
    result = audio_clock(30.0)
    assert result["monotonic"] and result["max_abs_ms"] < 5.0 and result["samples"] > 1000


def test_a_bundled_stage_is_judged_by_its_own_shadow_setting() -> None:
    from game.stages import find_stage

    params = find_stage("stonehenge").effect_params
    assert default_setting("stonehenge") == (params["filter"], params["map_size"])
    assert default_setting("synthetic") == DEFAULT_SETTING


def test_runs_split_in_parts_merge_into_one_report(tmp_path: Path) -> None:
    from game.commands.bench import add_bench_parser, merge_results

    meta = {"date": "now", "renderer": {"renderer": "tiny GL", "vendor": "v", "version": "4.5"}, "python": "3",
            "machine": "x", "notes": []}
    first = {"meta": meta, "shading": [{"effect": "phong", "pixels": 1, "max_error_255": 0.1, "within_2_pct": 100}],
             "seconds": {"shading": 0.5}, "passes": {"stale": []}}
    second = {"meta": {**meta, "renderer": {"renderer": "other"}}, "shadow": RECORDS, "seconds": {"shadow": 2.0}}
    merged = merge_results([first, second])
    assert merged["meta"]["renderer"]["renderer"] == "tiny GL" and "passes" not in merged
    assert merged["seconds"] == {"shading": 0.5, "shadow": 2.0} and merged["shadow"] is RECORDS
    for name, part in (("a.json", first), ("b.json", second)):
        (tmp_path / name).write_text(json.dumps(part))
    parser = argparse.ArgumentParser()
    add_bench_parser(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["bench", "--out", str(tmp_path / "out"), "--from-json", str(tmp_path / "a.json"),
                              "--from-json", str(tmp_path / "b.json")])
    assert args.handler(args) == 0
    report = json.loads((tmp_path / "out" / "bench.json").read_text())
    assert set(report["pareto"]) == {"tiny"} and report["shading"] == first["shading"]
    assert (tmp_path / "out" / "pareto_tiny.png").exists()
