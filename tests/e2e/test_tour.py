"""The screen tour, ``run_game.py tour``: every screen of the game, headless, on the bundled songs and on a
library of hostile names and titles."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from tests.e2e.conftest import read_report
from tests.e2e.hostile_library import make_hostile_library, write_hostile_scores

SIZE = (480, 270)
SCREENS = {"TitleScreen", "OptionsScreen", "CalibrationScreen", "SongSelectScreen", "AutochartPromptScreen",
           "GameplayScreen", "ResultsScreen"}


def _tour(game, out: Path, *extra: str, expect: int = 0):
    result = game("tour", "--out", str(out), "--size", f"{SIZE[0]}x{SIZE[1]}", "--play-s", "2", *extra,
                  expect=expect, timeout=240)
    return result, read_report(out / "tour.json")


def _assert_complete(report: dict, out: Path) -> None:
    assert report["ok"] and report["all_frames_ok"] and not report["bad_frames"], report["legs"]
    assert [leg["error"] for leg in report["legs"]] == [None] * len(report["legs"]), report["legs"]
    assert set(report["screens_reached"]) >= SCREENS, report["screens_reached"]
    assert report["screens_visited"][0] == report["screens_visited"][-1] == "TitleScreen"
    assert report["frames"] > 300 and not report["gl_leaks"]
    assert len(report["pngs"]) >= len(report["screens_visited"])
    for name in report["pngs"][:3] + report["pngs"][-3:]:
        image = np.asarray(Image.open(out / name))
        assert image.shape == (SIZE[1], SIZE[0], 3) and len(np.unique(image.reshape(-1, 3), axis=0)) > 2


def test_the_tour_walks_every_screen_of_the_bundled_songs(game, tmp_path: Path) -> None:
    out = tmp_path / "tour"
    result, report = _tour(game, out)
    _assert_complete(report, out)
    notes = report["notes"]
    assert notes["songs_in_wheel"] == report["songs"] >= 3 and notes["options_rows"] >= 20
    assert notes["options_not_restored"] == []  # every option row changed and changed back
    assert notes["calibration"]["accepted"] and notes["calibration"]["taps"] >= 16
    assert notes["players"] == 2 and len(notes["results"]) == 2 and notes["replay_watched"]
    assert all(r["judgments"]["W1"] + r["judgments"]["W2"] > 0 for r in notes["results"])  # the presses counted
    assert [leg["name"] for leg in report["legs"]] == ["options", "songs", "play", "stages"]
    # Issue 18's states: the pad binding learned, a play given up (failed), two players on their own charts,
    # every stage in one and two players, and the gallery.
    assert notes["pad_binding"]["p1"] and notes["given_up"] == [True]
    assert len(set(notes["two_charts"])) == 2
    stages = {(p["stage"], p["players"]) for p in notes["stages_played"] if p["drawn"]}
    assert {name for name, _ in stages} >= {"simple", "campus", "stonehenge", "showcase"}
    assert all((name, n) in stages for name, _ in stages for n in (1, 2))
    gallery = (out / "index.html").read_text()
    assert gallery.count("<figure>") == len(report["pngs"]) and "stonehenge 2p" in gallery
    # Song select's own states: the preview playing (on the dummy audio device), a search, every sort.
    assert notes["preview"] == {"audible": True, "playing": True}
    assert 1 <= notes["search"]["shown"] < notes["search"]["of"] == report["songs"]
    assert notes["sorts"] == ["title", "artist", "bpm", "level", "recent", "pack"]
    assert any(name.endswith("-songs-search.png") for name in report["pngs"])
    assert "screens reached" in result.stdout and "report" in result.stdout
    # The tour keeps to its own user folder: its scores and replays are there.
    assert (out / "user" / "data" / "scores.json").is_file() and any((out / "user" / "data" / "replays").iterdir())


@pytest.mark.parametrize("long_date", [False, True], ids=["long-grade", "long-date"])
def test_the_tour_survives_a_hostile_library(game, tmp_path: Path, long_date: bool) -> None:
    songs = make_hostile_library(tmp_path / "library")
    user = tmp_path / "user"
    write_hostile_scores(user / "data", songs, long_date=long_date)
    out = tmp_path / "tour"
    result, report = _tour(game, out, "--songs-dir", str(songs), "--user-dir", str(user), expect=0)
    _assert_complete(report, out)
    assert report["songs"] >= 12 and report["broken"] >= 1

