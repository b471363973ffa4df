"""The ``bench`` command: ``python run_game.py bench [--quick] [--gpu-timers] [--size WxH] --out DIR``.

Writes DIR/bench.json, DIR/bench.md and PNG plots (matplotlib). ``--quick`` runs a subset (under two
minutes on a 2-core llvmpipe machine); ``--size``, ``--map-size`` and ``--filter`` set the resolution of the
frame sections and the shadow setting of the target check's stage (the GPU run uses 1920x1080, 2048, gauss3).
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path
from typing import Any

from game.cli_args import Integer, Size, input_file, output_dir, say
from game.stages.effect_params import FILTERS  # GL-free: the CLI builds its parser before GL's platform is chosen

# game.bench.run's sections, written out: this module must not import OpenGL (a unit test keeps them equal)
SECTIONS = ("shadow", "bias", "shading", "dynamic_update", "sky", "frames", "target", "timing", "loading", "library",
            "input", "soak", "fuzz", "autochart")


def add_bench_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add the ``bench`` sub-command to an argparse sub-parser set; its handler is ``cmd_bench``."""
    p = subparsers.add_parser("bench", help="benchmark run time against error; write bench.json/.md and plots")
    p.add_argument("--out", type=output_dir, required=True, help="folder for bench.json, bench.md and the plots")
    p.add_argument("--quick", action="store_true", help="a subset that finishes in about two minutes")
    p.add_argument("--gpu-timers", action="store_true", help="GL_TIME_ELAPSED timer queries per frame and pass")
    p.add_argument("--size", type=Size(), default=None, help="frame size WxH of the frame sections")
    p.add_argument("--section", action="append", default=None, choices=SECTIONS,
                   help="run only this section (repeatable): shadow, bias, shading, dynamic_update, sky, frames, "
                        "target, timing, loading, library (big song libraries: cold scan, warm start, memory; "
                        "no GL), input (press stamping error per frame rate), soak, fuzz, autochart")
    p.add_argument("--filter", choices=FILTERS, default=None, help="shadow filter of the frame sections' stages")
    p.add_argument("--map-size", type=Integer(16, 16384), default=None,
                   help="shadow map size of the frame sections' stages")
    p.add_argument("--library-size", action="append", type=Integer(10, 200_000), default=None, metavar="SONGS",
                   help="song folders of a library the library section builds (repeatable; default 1000 and 10000)")
    p.add_argument("--from-json", action="append", type=input_file, default=None, metavar="BENCH_JSON",
                   help="run nothing: write the report and plots of earlier runs' bench.json files (repeatable; "
                        "sections merge, the first file's machine is named)")
    p.set_defaults(handler=cmd_bench)
    return p


def config_from_args(args: argparse.Namespace) -> Any:
    """The BenchConfig the arguments ask for."""
    from game.bench.run import QUICK, BenchConfig

    config = QUICK if args.quick else BenchConfig()
    changes: dict[str, Any] = {"gpu_timers": bool(args.gpu_timers)}
    if args.size is not None:
        changes.update(frame_size=args.size, target_size=args.size)
    if args.section:
        changes["sections"] = tuple(args.section)
    if getattr(args, "library_size", None):
        changes["library_sizes"] = tuple(args.library_size)
    params = {k: v for k, v in (("filter", args.filter), ("map_size", args.map_size)) if v is not None}
    if params:
        changes["stage_params"] = params
    return dataclasses.replace(config, **changes)


def merge_results(parts: list[dict[str, Any]]) -> dict[str, Any]:
    """One result from several runs' (e.g. a GPU run split in two processes): later sections win, the first
    run's ``meta`` is kept, section seconds are merged; derived keys are recomputed by ``summarise``."""
    merged: dict[str, Any] = {"meta": parts[0]["meta"], "seconds": {}}
    for part in parts:
        merged.update({k: v for k, v in part.items() if k not in ("meta", "seconds", "passes", "pareto")})
        merged["seconds"].update(part.get("seconds", {}))
    return merged


def _read_json(path: Path) -> dict[str, Any] | None:
    """An earlier run's bench.json, or None with one line saying why it cannot be used."""
    from game.strict_json import loads_finite
    from game.userfile import read_user_text

    try:
        data = loads_finite(read_user_text(path))
    except (OSError, ValueError, RecursionError) as exc:  # UnicodeDecodeError and JSON errors are ValueErrors
        say(f"{path}: cannot read this bench result ({getattr(exc, 'strerror', None) or exc})")
        return None
    if not isinstance(data, dict) or not isinstance(data.get("meta"), dict):
        say(f"{path}: not a bench.json (no meta table)")
        return None
    return data


def cmd_bench(args: argparse.Namespace) -> int:
    """Run the benchmark and write its files; 1 when no GL context can be made."""
    from game.bench.plots import bias_plot, pareto_plot, passes_plot
    from game.bench.report import summarise, write_reports
    from game.bench.run import run_bench
    from game.render.window import GLUnavailableError

    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    if args.from_json:
        parts = [_read_json(path) for path in args.from_json]
        if None in parts:
            return 2
        results = summarise(merge_results(parts))
    else:
        try:
            results = summarise(run_bench(config_from_args(args)))
        except GLUnavailableError as exc:
            say(str(exc))
            return 1
    plots = []
    shadow = results.get("shadow")
    if isinstance(shadow, list):
        for scene in sorted({r["scene"] for r in shadow}):
            plots.append(pareto_plot([r for r in shadow if r["scene"] == scene], out / f"pareto_{scene}.png"))
    if isinstance(results.get("bias"), list):
        plots.append(bias_plot(results["bias"], out / "bias.png"))
    if isinstance(results.get("frames"), list):
        plots.append(passes_plot(results["frames"], out / "passes.png"))
    json_path, md_path = write_reports(results, out, [str(p) for p in plots])
    print(f"{json_path}, {md_path} and {len(plots)} plots written")
    failed = [name for name, section in results.items() if isinstance(section, dict) and "error" in section]
    for name in failed:
        print(f"bench section {name} failed: {results[name]['error']}")
    return 1 if _fuzz_failures(results.get("fuzz")) else 0


def _fuzz_failures(fuzz: Any) -> int:
    """Print the fuzz campaigns' cases and failures per target; the failures in all (0 when not run)."""
    if not isinstance(fuzz, dict) or "targets" not in fuzz:
        return 0
    rows = fuzz["targets"]
    width = max((len(r["target"]) for r in rows), default=6)
    for r in rows:
        print(f"fuzz  {r['target']:<{width}}  {r['cases']:>7} cases  {r['failures']:>5} failures")
    failures = sum(r["failures"] for r in rows)
    print(f"fuzz  {'all':<{width}}  {sum(r['cases'] for r in rows):>7} cases  {failures:>5} failures")
    return failures


COMMANDS = {"bench": "cmd_bench"}
OFFSCREEN = frozenset(COMMANDS)
ORDER = 70
register = add_bench_parser
