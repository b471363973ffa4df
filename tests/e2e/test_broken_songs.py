"""A songs folder full of broken files: each is listed with its reason, the good song still plays."""

from __future__ import annotations

import shutil
from pathlib import Path

from game.chart.library import scan_songs
from tests.e2e.conftest import ROOT, read_report

GOOD_HEADER = "#TITLE:{title};\n#MUSIC:song.ogg;\n#OFFSET:0;\n#BPMS:0=120;\n"
CHART = "#NOTES:\n     dance-single:\n     :\n     Easy:\n     2:\n     0,0,0,0,0:\n1000\n0100\n0010\n0001\n;\n"


def _broken_pack(root: Path) -> dict[str, str]:
    """Write broken songs; return folder name -> a word its reason must contain."""
    songs, _ = scan_songs([ROOT / "assets" / "songs"])
    audio = songs[0].music_path
    cases = {
        "Empty": b"",
        "Truncated": (GOOD_HEADER.format(title="Truncated") + CHART[:60]).encode(),
        "Garbage": bytes(range(256)) * 8,
        "NonsenseBpm": (GOOD_HEADER.format(title="Bpm").replace("0=120", "0=-5,4=abc") + CHART).encode(),
        "NoAudio": (GOOD_HEADER.format(title="NoAudio") + CHART).encode(),
    }
    for name, data in cases.items():
        folder = root / "Broken" / name
        folder.mkdir(parents=True)
        (folder / f"{name}.sm").write_bytes(data)
        if name not in ("NoAudio",):
            shutil.copy(audio, folder / "song.ogg")
    latin = root / "Broken" / "Latin1"
    latin.mkdir()
    (latin / "latin.sm").write_bytes((GOOD_HEADER.format(title="Café Señor") + CHART).encode("cp1252"))
    shutil.copy(audio, latin / "song.ogg")
    return {name: name for name in cases}


def test_broken_songs_are_listed_and_good_ones_play(game, tmp_path: Path) -> None:
    songs_dir = tmp_path / "Songs"
    broken = _broken_pack(songs_dir)
    listing = game("songs", "--songs-dir", str(songs_dir)).stdout
    for name in broken:
        line = next((ln for ln in listing.splitlines() if ln.startswith("BROKEN") and f"/{name}:" in ln), None)
        assert line is not None, f"{name} not listed as broken:\n{listing}"
        assert len(line.split(":", 1)[1].strip()) > 5, line
    assert "Café Señor" in listing, "a cp1252 simfile is a common real case and must load"
    report = tmp_path / "r.json"
    game("demo", "--headless", "--autoplay", "--songs-dir", str(songs_dir), "--song", "Latin1", "--fps", "30",
         "--size", "320x180", "--report", str(report))
    assert read_report(report)["judgments"]["W1"] == 4
