"""scan_songs / find_song: StepMania folder layouts, broken songs listed with reasons."""

from __future__ import annotations

from pathlib import Path

import pytest
import trimesh

from game.chart import library
from game.chart.library import find_song, scan_songs
from game.screens.stage_choice import StageChoice
from tests.unit.simfile_factory import ChartSpec, note_rows, sm_text, ssc_text, stream, write_song

ASSETS_SONGS = Path(__file__).resolve().parents[2] / "assets" / "songs"


def _text(title: str, **tags: object) -> str:
    return sm_text([ChartSpec(note_rows(stream(8)))], TITLE=title, **tags)


def test_broken_songs_are_listed_next_to_a_good_one(tmp_path: Path) -> None:
    pack = tmp_path / "Pack"
    good = sm_text([ChartSpec(note_rows(stream(16)))], TITLE="Good Song")
    write_song(pack, "good", good)
    write_song(pack, "empty", b"")
    write_song(pack, "truncated", good[: good.rindex("0010") + 2].encode())
    write_song(pack, "accents", _text("Señorita Café").encode("cp1252"))
    write_song(pack, "garbage", bytes(range(256)) * 16)
    write_song(pack, "no audio", _text("Silent", MUSIC="missing.ogg"), audio=None)
    write_song(pack, "bad bpm", _text("Bad", BPMS="0=-150"))
    write_song(pack, "nan bpm", _text("NaN", BPMS="0=nan,4=120"))
    (pack / "just art").mkdir()
    (pack / "just art" / "banner.png").write_bytes(b"\x89PNG")

    songs, broken = scan_songs([tmp_path])

    assert [s.title for s in songs] == ["Good Song", "Señorita Café"]  # cp1252 text must load
    reasons = {b.folder.name: b.reason for b in broken}
    assert sorted(reasons) == ["bad bpm", "empty", "garbage", "nan bpm", "no audio", "truncated"]
    assert reasons["empty"].endswith("empty.sm: empty file")
    assert "truncated note data" in reasons["truncated"]
    assert "binary data" in reasons["garbage"]
    assert reasons["no audio"].endswith("no audio.sm: audio file 'missing.ogg' not found")
    assert "BPM -150 at beat 0 is not positive" in reasons["bad bpm"]
    assert "not a finite number" in reasons["nan bpm"]
    for b in broken:
        assert b.reason.startswith(str(b.folder)) and "\n" not in b.reason


def test_layouts_and_sorting(tmp_path: Path) -> None:
    songs_dir = tmp_path / "Songs"
    write_song(songs_dir / "B Pack", "z", _text("alpha"))
    write_song(songs_dir / "A Pack", "y", _text("Zulu"))
    write_song(songs_dir / "A Pack", "x", _text("beta"))
    write_song(songs_dir, "loose", _text("Loose Song"))  # <songs dir>/<song>/ directly
    other = tmp_path / "Other"
    gamma = ssc_text([ChartSpec(note_rows(stream(4)))], TITLE="Gamma")
    write_song(other / "C Pack", "w", gamma, suffix=".ssc")
    nested = write_song(songs_dir / "A Pack", "v", _text("Outer"))
    write_song(nested, "inner", _text("Inner"))  # a song folder's subfolders are not searched

    songs, broken = scan_songs([songs_dir, other, songs_dir, tmp_path / "does not exist"])

    assert broken == []
    assert [(s.folder.parent.name, s.title) for s in songs] == [  # loose songs first, then by pack, title
        ("Songs", "Loose Song"), ("A Pack", "beta"), ("A Pack", "Outer"), ("A Pack", "Zulu"),
        ("B Pack", "alpha"), ("C Pack", "Gamma")]


def test_pack_of_names_packs_as_the_scan_does(tmp_path: Path) -> None:
    """A song inserted later (song select's autochart) sorts where a rescan puts it, loose songs included."""
    songs_dir = tmp_path / "Songs"
    write_song(songs_dir / "A Pack", "x", _text("beta"))
    write_song(songs_dir / "Zed Pack", "z", _text("alpha"))
    loose = write_song(songs_dir, "loose", _text("Zz Loose"))  # no pack: before every pack despite its title
    roots = [songs_dir]
    songs, _ = scan_songs(roots)
    packs = {s.title: library.pack_of(s.folder, roots) for s in songs}
    assert packs == {"Zz Loose": "", "beta": "A Pack", "alpha": "Zed Pack"}
    keys = [library.library_key(s, packs[s.title]) for s in songs]
    assert keys == sorted(keys)  # the scan's order is the keys' order
    assert library.pack_of(songs_dir, roots) == ""  # a songs folder that is itself a song
    assert library.pack_of(loose, []) == "Songs"  # outside every root: the folder above


def test_a_song_folder_itself_can_be_scanned(tmp_path: Path) -> None:
    folder = write_song(tmp_path, "solo", _text("Solo"))
    songs, broken = scan_songs([folder])
    assert [s.title for s in songs] == ["Solo"] and broken == []


def test_never_raises_on_unexpected_errors(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    write_song(tmp_path / "P", "boom", _text("Boom"))

    def explode(folder: Path) -> None:
        raise RuntimeError("disk on fire")

    monkeypatch.setattr(library, "load_song", explode)
    songs, broken = scan_songs([tmp_path])
    assert songs == [] and len(broken) == 1
    assert broken[0].reason.endswith("boom: unexpected error: RuntimeError: disk on fire")


def test_find_song(tmp_path: Path) -> None:
    write_song(tmp_path / "P", "butterfly_remix", _text("Butterfly"))
    write_song(tmp_path / "P", "fly", _text("Fly Away"))
    write_song(tmp_path / "P", "max", _text("MAX 300"))
    songs, _ = scan_songs([tmp_path])
    assert find_song(songs, "fly").title == "Fly Away"  # exact folder name beats a substring
    assert find_song(songs, "BUTTERFLY").name == "butterfly_remix"  # exact title, any case
    assert find_song(songs, "remix").title == "Butterfly"  # substring of the folder name
    assert find_song(songs, "max 3").title == "MAX 300"  # substring of the title
    assert find_song(songs, "nothing like it") is None
    assert find_song(songs, "  ") is None


def test_bundled_songs_all_load() -> None:
    if not any(p.suffix.lower() in (".sm", ".ssc") for p in ASSETS_SONGS.rglob("*")):
        pytest.skip(f"no simfiles under {ASSETS_SONGS} yet")
    songs, broken = scan_songs([ASSETS_SONGS])
    assert broken == [], "\n".join(b.reason for b in broken)
    assert songs


def _stage_file(folder: Path, name: str) -> None:
    """A stage ``name`` in ``folder`` (an asset root's stages/), placing a box model of that root."""
    model = folder.parent / "models" / "box.glb"
    if not model.exists():
        model.parent.mkdir(parents=True)
        trimesh.creation.box().export(str(model))
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"{name}.toml").write_text(f'name = "{name}"\ntitle = "The {name.title()}"\n'
                                         '[[models]]\npath = "models/box.glb"\n')


def test_stage_choice_order_and_cycling(tmp_path: Path) -> None:
    """--stage beats the song's #CAM2DANCESTAGE, which beats default_stage; Tab cycles through the stages."""
    write_song(tmp_path / "Pack", "tagged", _text("Tagged", CAM2DANCESTAGE="campus"))
    write_song(tmp_path / "Pack", "plain", _text("Plain"))
    songs, _ = scan_songs([tmp_path / "Pack"])
    tagged, plain = sorted(songs, key=lambda s: s.title, reverse=True)
    stages = tmp_path / "assets" / "stages"
    for name in ("alpha", "beta", "campus"):
        _stage_file(stages, name)
    (stages / "broken.toml").write_text("name = ")
    choice = StageChoice(dirs=[stages, tmp_path / "missing"], default="beta")
    assert (choice.name_for(tagged), choice.name_for(plain)) == ("campus", "beta")
    assert StageChoice(dirs=[stages], override="alpha").name_for(tagged) == "alpha"
    assert choice.names() == ["alpha", "beta", "campus"]
    assert choice.title("campus") == "The Campus" and choice.title("stonehenge") is None
    assert [choice.cycle("campus", 1), choice.cycle("alpha", -1), choice.cycle("beta", 1)] == \
        ["alpha", "campus", "campus"]
    assert choice.cycle("stonehenge", 1) == "alpha" and choice.cycle("stonehenge", -1) == "campus"
    problems = choice.problems()
    assert len(problems) == 2 and any(str(stages / "broken.toml") in p for p in problems)
    assert any("stage folder not found" in p for p in problems)


def test_an_unexpected_error_is_cut_to_one_short_line(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    write_song(tmp_path / "P", "boom", _text("Boom"))

    def explode(folder: Path) -> None:
        raise RuntimeError("row 1000\n" + "1" * 1_000_000)

    monkeypatch.setattr(library, "load_song", explode)
    _, broken = scan_songs([tmp_path])
    reason = broken[0].reason
    assert "\n" not in reason and len(reason) < len(str(broken[0].folder)) + 250, len(reason)
    assert "unexpected error: RuntimeError: row 1000 111" in reason
