"""Library: big song libraries built in a temporary folder, scanned cold, started warm (the song cache), one song
changed, and the memory a listed library holds.

Half the song folders are copies of the bundled songs (their audio linked, not copied), half generated charts of
varied length (30 s to 4 min), BPM changes, stops and densities; packs of 100. Each figure of a size is measured in
a fresh process, as a game start is: ``cold`` reads every song into a new cache (worker processes, as the game
does), ``warm`` lists them all from the cache, ``change`` lists them after one simfile was edited; ``rss_mb`` is
the warm process's resident memory with the list in hand. ``chart_load_ms`` is what a listed ~1,000-note chart reads
for play (its simfile in full, every chart of it: the median of five reads; ``chart_first_load_ms`` the first one,
through ``Chart.load``); ``hostile`` is the worst simfile the reader's tag budget lets through (a bundled one
padded with empty tags up to ``MAX_SEPARATORS``) against the bundled one.
"""

from __future__ import annotations

import json
import os
import random
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from game.paths import GENERATED_SONGS

__all__ = ["build_library", "library_bench", "measure"]

PACK_SIZE = 100
_DIFFICULTIES = ("Beginner", "Easy", "Medium", "Hard", "Challenge")


def build_library(root: Path, songs: int, seed: int = 19) -> list[Path]:
    """``songs`` song folders under ``root`` (packs of 100); returns their folders."""
    rng = random.Random(seed)
    bundled = sorted(p for p in GENERATED_SONGS.iterdir() if p.is_dir())
    silence = root / "_silence.ogg"
    root.mkdir(parents=True, exist_ok=True)
    _write_silence(silence)
    folders = []
    for i in range(songs):
        folder = root / f"Pack {i // PACK_SIZE:03d}" / f"Song {i:05d}"
        folder.mkdir(parents=True, exist_ok=True)
        if i % 2 == 0:
            source = bundled[(i // 2) % len(bundled)]
            text = next(source.glob("*.ssc")).read_text(encoding="utf-8")
            (folder / "song.ssc").write_text(text.replace("#TITLE:", f"#TITLE:{i:05d} ", 1), encoding="utf-8")
            _link(next(source.glob("*.ogg")), folder / f"{source.name}.ogg")
        else:
            (folder / "song.sm").write_text(generated_simfile(rng, i), encoding="utf-8")
            _link(silence, folder / "song.ogg")
        folders.append(folder)
    return folders


def generated_simfile(rng: random.Random, index: int) -> str:
    """A .sm of 2 to 5 charts over 30 s to 4 min, with 0 to 12 BPM changes and a few stops."""
    base = rng.choice((90, 120, 128, 140, 150, 174, 180, 200))
    measures = max(8, int(rng.uniform(30, 240) * base / 240))
    bpms = [(0, float(base))] + sorted((rng.randrange(4, measures * 4), float(rng.randrange(60, 300)))
                                       for _ in range(rng.randrange(0, 13)))
    stops = sorted((rng.randrange(4, measures * 4), round(rng.uniform(0.05, 1.0), 3)) for _ in range(rng.randrange(4)))
    head = (f"#TITLE:Generated {index:05d};\n#ARTIST:Bench {index % 37};\n#MUSIC:song.ogg;\n#OFFSET:-0.050;\n"
            f"#SAMPLESTART:10.000;\n#SAMPLELENGTH:12.000;\n"
            f"#BPMS:{','.join(f'{b:.3f}={v:.3f}' for b, v in bpms)};\n"
            f"#STOPS:{','.join(f'{b:.3f}={v:.3f}' for b, v in stops)};\n")
    charts = []
    for level in sorted(rng.sample(range(5), rng.randrange(2, 6))):
        charts.append(f"#NOTES:\n     dance-single:\n     :\n     {_DIFFICULTIES[level]}:\n     {2 * level + 2}:\n"
                      f"     0,0,0,0,0:\n{_notes(rng, measures, level)}\n;\n")
    return head + "".join(charts)


def _notes(rng: random.Random, measures: int, level: int) -> str:
    rows_per = (4, 8, 8, 16, 16)[level]
    fill = (0.25, 0.35, 0.45, 0.55, 0.7)[level]
    out = []
    holding = [False] * 4
    for _ in range(measures):
        rows = []
        for _ in range(rows_per):
            row = ["0"] * 4
            for col in range(4):
                if holding[col] and rng.random() < 0.3:
                    row[col], holding[col] = "3", False
            if rng.random() < fill:
                col = rng.randrange(4)
                if not holding[col]:
                    kind = rng.random()
                    row[col] = "2" if kind < 0.08 else "M" if kind < 0.12 else "1"
                    holding[col] = row[col] == "2"
            rows.append("".join(row))
        out.append("\n".join(rows))
    tail = "".join("3" if h else "0" for h in holding)
    return "\n,\n".join(out) + (f"\n,\n{tail}\n0000\n0000\n0000" if any(holding) else "")


def _write_silence(path: Path) -> None:
    import numpy as np
    import soundfile

    soundfile.write(str(path), np.zeros(8000, dtype=np.float32), 8000, format="OGG", subtype="VORBIS")


def _link(source: Path, target: Path) -> None:
    try:
        os.link(source, target)
    except OSError:
        shutil.copyfile(source, target)


# -- one measurement in a fresh process --------------------------------------------------------------------------


def measure(root: Path, cache: Path, mode: str) -> dict[str, Any]:
    """Scan ``root`` through ``cache`` in this process and time it (what the child process runs)."""
    start = time.perf_counter()
    from game.chart.library import LibraryScan
    from game.chart.loader import load_song

    imported = time.perf_counter()
    scan = LibraryScan([root], cache)
    scan.run()
    songs, broken = scan.results()
    listed = time.perf_counter()
    out: dict[str, Any] = {"mode": mode, "songs": len(songs), "broken": len(broken), "import_s": imported - start,
                           "scan_s": listed - imported, "cached": scan.progress.cached, "read": scan.progress.read,
                           "rss_mb": _rss_mb(), "warnings": scan.warnings}
    if mode == "warm":
        song, chart = min(((s, c) for s in songs for c in s.charts), key=lambda sc: abs(sc[1].counts.notes - 1000))
        t = time.perf_counter()
        chart.load()
        out["chart_first_load_ms"] = (time.perf_counter() - t) * 1e3
        out["chart_notes"], out["song_notes"] = len(chart.notes), sum(c.counts.notes for c in song.charts)
        out["chart_load_ms"] = _median_ms(lambda: load_song(song.folder), 5)  # what chart.load reads
    return out


def _median_ms(work, times: int) -> float:
    spent = []
    for _ in range(times):
        t = time.perf_counter()
        work()
        spent.append(time.perf_counter() - t)
    return sorted(spent)[len(spent) // 2] * 1e3


def _rss_mb() -> float:
    """This process's resident memory now (VmRSS), in MB."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    except OSError:
        pass
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _child(root: Path, cache: Path, mode: str) -> dict[str, Any]:
    code = ("import json, sys; from pathlib import Path; from game.bench.library import measure; "
            "print(json.dumps(measure(Path(sys.argv[1]), Path(sys.argv[2]), sys.argv[3])))")
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2])}
    done = subprocess.run([sys.executable, "-c", code, str(root), str(cache), mode], capture_output=True, text=True,
                          env=env, check=False, timeout=3600)
    if done.returncode != 0:
        raise RuntimeError(f"library bench child ({mode}) failed: {done.stderr.strip().splitlines()[-1:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def _hostile(tmp: Path) -> dict[str, Any]:
    """A bundled simfile padded with empty tags to just under the tag budget, against it, read in full."""
    from game.chart.loader import load_song
    from game.chart.reading import MAX_SEPARATORS

    normal = sorted(p for p in GENERATED_SONGS.iterdir() if p.is_dir())[0]
    folder = tmp / "hostile"
    folder.mkdir()
    text = next(normal.glob("*.ssc")).read_text(encoding="utf-8")
    room = MAX_SEPARATORS - sum(text.count(c) for c in "#:;")
    (folder / "song.ssc").write_text(text + "#A:;\n" * (room // 3), encoding="utf-8")
    _link(next(normal.glob("*.ogg")), folder / next(normal.glob("*.ogg")).name)
    times = {}
    for name, where in (("normal_ms", normal), ("hostile_ms", folder)):
        best = float("inf")
        for _ in range(5):
            t = time.perf_counter()
            load_song(where)
            best = min(best, time.perf_counter() - t)
        times[name] = best * 1e3
    return times


def library_bench(sizes: tuple[int, ...], log=print) -> list[dict[str, Any]]:
    """One record per library size (see the module doc); the last record also carries the hostile-file figures."""
    records = []
    with tempfile.TemporaryDirectory(prefix="cam2dance-library-") as tmp_name:
        tmp = Path(tmp_name)
        for n in sizes:
            root = tmp / f"songs-{n}"
            t = time.perf_counter()
            folders = build_library(root, n)
            log(f"bench: library of {n:,} songs built in {time.perf_counter() - t:.1f} s")
            cache = tmp / f"cache-{n}.sqlite3"
            cold = _child(root, cache, "cold")
            warm = _child(root, cache, "warm")
            edited = folders[len(folders) // 2]
            simfile = next(p for p in edited.iterdir() if p.suffix in (".sm", ".ssc"))
            simfile.write_text(simfile.read_text(encoding="utf-8").replace("#TITLE:", "#TITLE:Edited ", 1),
                               encoding="utf-8")
            change = _child(root, cache, "change")
            records.append({
                "songs": n, "listed": warm["songs"], "broken": warm["broken"],
                "cold_s": round(cold["scan_s"], 3), "cold_ms_per_song": round(cold["scan_s"] / n * 1e3, 3),
                "warm_s": round(warm["scan_s"], 3), "warm_ms_per_song": round(warm["scan_s"] / n * 1e3, 4),
                "change_s": round(change["scan_s"], 3), "change_read": change["read"],
                "rss_mb": round(warm["rss_mb"], 1), "cold_rss_mb": round(cold["rss_mb"], 1),
                "import_s": round(warm["import_s"], 3), "chart_load_ms": round(warm["chart_load_ms"], 2),
                "chart_first_load_ms": round(warm["chart_first_load_ms"], 2), "chart_notes": warm["chart_notes"],
                "song_notes": warm["song_notes"], "cpus": os.cpu_count(), "load_avg": _load_avg()})
            log(f"bench: library {n:,}: cold {records[-1]['cold_ms_per_song']} ms/song, warm {records[-1]['warm_s']} s,"
                f" change {records[-1]['change_s']} s, {records[-1]['rss_mb']} MB")
            shutil.rmtree(root, ignore_errors=True)
        if records:
            records[-1]["hostile"] = _hostile(tmp)
    return records


def _load_avg() -> list[float] | None:
    try:
        return [round(v, 2) for v in os.getloadavg()]
    except OSError:
        return None
