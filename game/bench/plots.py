"""The benchmark's PNG plots (matplotlib, Agg backend): shadow error against time with its Pareto front, the
bias sweep, and frame time split by pass."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from game.bench.shadow_sweep import default_setting, pareto_front, recommend, time_key


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")  # files only: no display, whatever the environment says
    import matplotlib.pyplot as plt

    return plt


def pareto_plot(records: Sequence[dict[str, Any]], out: Path, error: str = "coverage_error_pct") -> Path:
    """Error against time for each setting of one scene; the front drawn, the default and the knee marked."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 5.0), dpi=110)
    for name in sorted({r["filter"] for r in records}):
        rows = [r for r in records if r["filter"] == name]
        ax.scatter([time_key(r) for r in rows], [r[error] for r in rows], label=name, s=28)
        for r in rows:
            ax.annotate(str(r["size"]), (time_key(r), r[error]), fontsize=6, xytext=(3, 2), textcoords="offset points")
    front = pareto_front(records, error)
    ax.plot([time_key(r) for r in front], [r[error] for r in front], "k--", lw=1, label="Pareto front")
    knee = recommend(front, error)
    ax.scatter([time_key(knee)], [knee[error]], s=160, facecolors="none", edgecolors="green", lw=2,
               label=f"knee {knee['filter']} {knee['size']}")
    setting = default_setting(records[0]["scene"])
    default = [r for r in records if (r["filter"], r["size"]) == setting]
    if default:
        ax.scatter([time_key(default[0])], [default[0][error]], marker="*", s=220, c="red", zorder=5,
                   label=f"default {setting[0]} {setting[1]}")
    unit = "GPU ms" if records[0].get("gpu_ms") is not None else "frame ms (glFinish)"
    ax.set_xlabel(f"{unit} per frame (cached map + one moving caster)")
    ax.set_ylabel(error.replace("_pct", " %").replace("_", " "))
    ax.set_title(f"shadow settings, scene {records[0]['scene']}")
    ax.set_xscale("log")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)
    return out


def bias_plot(records: Sequence[dict[str, Any]], out: Path) -> Path:
    """Acne and light leak (peter-panning) against the scale of each bias knob."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(9.0, 3.8), dpi=110, sharey=True)
    for ax, knob in zip(axes, ("polygon_offset", "normal_offset"), strict=True):
        for size, style in zip(sorted({r.get("map_size", 0) for r in records}), ("--", "-", ":"), strict=False):
            rows = [r for r in records if r["knob"] == knob and r.get("map_size", 0) == size]
            scales = [r["scale"] for r in rows]
            for key, label, color in (("acne_pct", "acne % (lit shown dark)", "C0"),
                                      ("light_leak_pct", "leak % (peter-panning)", "C1"),
                                      ("misclassified_pct", "misclassified %", "C2")):
                ax.plot(scales, [r[key] for r in rows], style, color=color, marker="o", ms=3,
                        label=f"{label}, map {size}")
        ax.axvline(1.0, color="grey", lw=0.8, ls=":")
        ax.set_xscale("symlog", linthresh=0.25)
        ax.set_xlim(left=0.0)
        ax.set_xlabel(f"{knob} x default")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("% of pixels")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)
    return out


def passes_plot(stages: Sequence[dict[str, Any]], out: Path) -> Path:
    """Stacked milliseconds per pass for each stage and configuration."""
    plt = _pyplot()
    labels, stacks = [], []
    for stage in stages:
        for run in stage["runs"]:
            tag = ("cache" if run["static_cache"] else "no cache") + (" +dancer" if run["dancer"] else "")
            labels.append(f"{stage['stage']}\n{tag}")
            stacks.append(run["pass_ms"])
    names = sorted({name for stack in stacks for name in stack})
    fig, ax = plt.subplots(figsize=(max(6.0, 0.7 * len(labels)), 4.5), dpi=110)
    bottom = [0.0] * len(labels)
    for name in names:
        heights = [stack.get(name) or 0.0 for stack in stacks]
        ax.bar(range(len(labels)), heights, bottom=bottom, label=name)
        bottom = [b + h for b, h in zip(bottom, heights, strict=True)]
    ax.set_xticks(range(len(labels)), labels, fontsize=6, rotation=60, ha="right")
    ax.set_ylabel("ms per pass (median)")
    ax.legend(fontsize=7)
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)
    return out
