"""Stages in the whole game, headless: behind the track in demos, a bad --stage, the stages and render commands."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from game.chart.library import scan_songs
from tests.e2e.conftest import ROOT, read_report

SMALL = ("--size", "320x180")
# assets/stages/simple.toml's sky: gradient top and horizon colours, and its clouds' colour
SKY_COLORS = np.array([[0.10, 0.16, 0.38], [0.62, 0.52, 0.66], [0.95, 0.90, 0.95]]) * 255
PLAIN = np.array([0.04, 0.04, 0.09]) * 255  # game/screens/ui.py BACKGROUND
TINY = ("#TITLE:Tiny Check;\n#MUSIC:song.ogg;\n#OFFSET:0;\n#BPMS:0=120;\n"
        "#NOTES:\n     dance-single:\n     :\n     Easy:\n     2:\n     0,0,0,0,0:\n"
        "1000\n0100\n0010\n0001\n,\n1000\n0000\n0001\n0000\n;\n")


@pytest.fixture
def tiny_songs(tmp_path: Path) -> Path:
    """A songs folder holding one 4-second chart (with a bundled song's audio), for quick demos."""
    songs, _ = scan_songs([ROOT / "assets" / "songs"])
    folder = tmp_path / "Songs" / "Pack" / "Tiny"
    folder.mkdir(parents=True)
    (folder / "tiny.sm").write_text(TINY)
    shutil.copy(songs[0].music_path, folder / "song.ogg")
    return tmp_path / "Songs"


def _demo(game, songs: Path, out: Path, *extra: str):
    return game("demo", "--headless", "--autoplay", "--songs-dir", str(songs), "--song", "Tiny", "--fps", "20",
                *SMALL, "--report", str(out), *extra)


def _sky_fraction(pixels: np.ndarray) -> float:
    """How many of these RGB pixels have a sky colour: inside the sky's colour range, blue above green."""
    pixels = pixels.reshape(-1, 3)
    inside = ((pixels >= SKY_COLORS.min(axis=0) - 8) & (pixels <= SKY_COLORS.max(axis=0) + 8)).all(axis=1)
    far_from_plain = np.abs(pixels - PLAIN).max(axis=1) > 40
    return float((inside & far_from_plain & (pixels[:, 2] > pixels[:, 1])).mean())


def _perfect(report: dict) -> bool:
    return report["judgments"]["W1"] == report["chart"]["notes"] == 6


def _broken_stages(root: Path) -> Path:
    """An asset root whose stages/ holds a stage with an unreadable model and a stage with a TOML error."""
    (root / "stages").mkdir(parents=True)
    (root / "models").mkdir()
    (root / "models" / "junk.glb").write_bytes(b"definitely not glTF")
    (root / "stages" / "junk.toml").write_text('name = "junk"\n[[models]]\npath = "models/junk.glb"\n')
    (root / "stages" / "typo.toml").write_text('name = "typo"\neffect = "toon\n')
    return root / "stages"


def test_demo_draws_the_stage_behind_the_track(game, tiny_songs: Path, tmp_path: Path) -> None:
    frames = tmp_path / "frames"
    out = tmp_path / "r.json"
    _demo(game, tiny_songs, out, "--stage", "simple", "--frames-dir", str(frames), "--frame-every", "25")
    report = read_report(out)
    assert _perfect(report)
    assert report["stage"] == {"name": "simple", "effect": "phong", "passes": ["sky", "lit"]}
    dancer = report["dancer"]  # measured from the dancer's motion: every note a contact on its panel
    assert dancer["contacts"] == report["chart"]["notes"] and dancer["contact_error_ms"]["max_abs"] <= 5.0
    assert dancer["wrong_foot"] == 0 and dancer["crossovers"] == 0
    pngs = sorted(frames.glob("*.png"))
    assert len(pngs) >= 3
    image = np.asarray(Image.open(pngs[len(pngs) // 2]).convert("RGB")).astype(float)
    h, w, _ = image.shape
    # Above the floor, right of the track and below the song's block: the sky's gradient, nothing like the plain
    # background.
    assert _sky_fraction(image[int(h * 0.14):int(h * 0.22), int(w * 0.65):]) > 0.95
    # Behind the track's translucent backdrop: the stage, darkened, far brighter than the plain background there.
    lane = image[int(h * 0.3):int(h * 0.5), int(w * 0.3) - 20:int(w * 0.3) + 20].reshape(-1, 3)
    assert np.median(lane.max(axis=1)) > PLAIN.max() * 0.45 + 15


def test_unknown_stage_is_one_line_and_the_song_plays(game, tiny_songs: Path, tmp_path: Path) -> None:
    out = tmp_path / "r.json"
    result = _demo(game, tiny_songs, out, "--stage", "nowhere")
    lines = [line for line in result.stdout.splitlines() if "nowhere" in line]
    assert len(lines) == 1 and "plain background" in lines[0] and "simple" in lines[0], result.stdout
    assert "Traceback" not in result.stderr
    report = read_report(out)
    assert _perfect(report) and report["stage"] is None


def test_no_stage_is_the_plain_background_without_a_warning(game, tiny_songs: Path, tmp_path: Path) -> None:
    out = tmp_path / "r.json"
    result = _demo(game, tiny_songs, out, "--no-stage")
    lines = result.stdout.splitlines()
    assert len(lines) == 1 and lines[0].endswith("no stage"), result.stdout
    report = read_report(out)
    assert _perfect(report) and report["stage"] is None


def test_broken_stage_names_its_file_and_the_song_plays(game, tiny_songs: Path, tmp_path: Path) -> None:
    stages = _broken_stages(tmp_path / "extra")
    out = tmp_path / "r.json"
    result = _demo(game, tiny_songs, out, "--stages-dir", str(stages), "--stage", "junk")
    lines = [line for line in result.stdout.splitlines() if "junk" in line]
    assert len(lines) == 1 and "plain background" in lines[0] and "junk.glb" in lines[0], result.stdout
    assert any(str(stages / "typo.toml") in line for line in result.stdout.splitlines())  # listed once, at start
    report = read_report(out)
    assert _perfect(report) and report["stage"] is None


def test_stages_command_lists_good_and_broken(game, tmp_path: Path) -> None:
    stages = _broken_stages(tmp_path / "extra")
    listing = game("stages", "--stages-dir", str(stages)).stdout
    simple = next(line for line in listing.splitlines() if line.startswith("simple:"))
    assert "effect phong" in simple and "vertices" in simple and "triangles" in simple
    assert f"BROKEN {stages / 'typo.toml'}" in listing
    assert "junk.glb" in listing  # its model cannot be read


def test_songs_command_names_each_songs_stage(game) -> None:
    listing = game("songs").stdout
    for stage in ("stonehenge", "showcase", "campus"):  # the bundled songs' #CAM2DANCESTAGE
        assert f", stage {stage}" in listing, listing


def test_play_takes_the_stage_options(game, tmp_path: Path) -> None:
    result = game("solo", "--headless", "--max-frames", "3", "--stage", "simple", "--stages-dir", str(tmp_path))
    assert "TitleScreen" in result.stdout
    result = game("solo", "--headless", "--stage", "simple", "--no-stage", expect=2)
    assert "not allowed with argument" in result.stderr


def test_render_command_writes_a_png(game, tmp_path: Path) -> None:
    out = tmp_path / "simple.png"
    result = game("render", "--stage", "simple", "--size", "160x90", "--time", "3", "--out", str(out))
    assert "passes sky, lit" in result.stdout
    image = np.asarray(Image.open(out).convert("RGB")).astype(float)
    assert image.shape == (90, 160, 3)
    assert _sky_fraction(image[:6]) > 0.95


def test_render_command_bad_stage_exits_2(game, tmp_path: Path) -> None:
    out = tmp_path / "never.png"
    result = game("render", "--stage", "nowhere", "--out", str(out), expect=2)
    assert "nowhere" in result.stderr and len(result.stderr.strip().splitlines()) == 1 and not result.stdout
    assert not out.exists() and "Traceback" not in result.stderr
