"""A song of a bundled song's name in its own pack (where autochart writes): the command line lists both as
``pack/song`` and plays the one named so; a bare name says which packs hold it."""

from __future__ import annotations

import shutil
from pathlib import Path

from tests.e2e.conftest import ROOT, read_report

BUNDLED = ROOT / "assets" / "songs" / "Cam2Dance" / "NightCircuit"
FAST = ("--size", "320x180", "--no-stage", "--fps", "20", "--difficulty", "Beginner", "--autoplay", "--headless")


def _twin(songs: Path) -> Path:
    folder = songs / "Autochart" / "NightCircuit"
    folder.mkdir(parents=True)
    text = (BUNDLED / "NightCircuit.ssc").read_text(encoding="utf-8")
    (folder / "NightCircuit.ssc").write_text(text.replace("#TITLE:Night Circuit", "#TITLE:Night Circuit (mine)"),
                                             encoding="utf-8")
    shutil.copy(BUNDLED / "NightCircuit.ogg", folder)
    return folder


def test_pack_slash_song_picks_the_song_of_that_pack(game, tmp_path: Path) -> None:
    songs = tmp_path / "Songs"
    _twin(songs)
    listed = game("songs", "--songs-dir", str(songs)).stdout
    assert 'Autochart/NightCircuit: "Night Circuit (mine)"' in listed and 'Cam2Dance/NightCircuit: "Night Circuit"' \
        in listed
    for name, title in (("Autochart/NightCircuit", "Night Circuit (mine)"),
                        ("cam2dance/NightCircuit", "Night Circuit")):
        report = tmp_path / f"{title}.json"
        game("demo", "--songs-dir", str(songs), "--song", name, *FAST, "--report", str(report))
        assert read_report(report)["song"] == title
    bare = game("demo", "--songs-dir", str(songs), "--song", "NightCircuit", *FAST).stdout
    assert "'NightCircuit' is in packs Autochart, Cam2Dance; playing Autochart/NightCircuit" in bare
