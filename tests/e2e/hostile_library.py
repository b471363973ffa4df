"""A song library a hostile (or merely unlucky) user could own, for the screen tour and other e2e tests.

Song folders named in Shift-JIS bytes (old packs unzipped on Linux: the names decode to lone surrogates),
titles and artists of 1,500 characters (and one of 6,000: wider than the GL texture limit at any frame size),
control characters, right-to-left text, emoji, bytes that are lone
surrogates in UTF-8, a 1,500-character ``#CAM2DANCESTAGE``, a music file that does not decode, a broken
song with a long name; a normal song beside them (the bundled songs come with every run). The scores file
holds a 2,000-character grade, a table under a ``"\\ud800"`` key and, where asked, a 2,000-character date.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from game.paths import BUNDLED_SONGS
from tests.unit.simfile_factory import ChartSpec, note_rows, ssc_text, stream, write_silence, write_song

LONG = 1500
SJIS_NAMES = ("ダンス曲", "夜の電車")  # folder names, written as Shift-JIS bytes
CONTROL = "Ctrl\x01\x02\x07\x08\x1b[31mred\x7f\u0085\u2028\u200b\ufeffend\ttab"
RTL = "\u202eمرحبا بالعالم\u202c שלום עולם \u200fZ\u0337\u0322a\u0335l\u0334g\u0338o"
EMOJI = "💃🕺🎶 👩\u200d👩\u200d👧\u200d👦 🏳\ufe0f\u200d🌈 \U0001f9d1\U0001f3ff\u200d\U0001f680"
PACK = "Hostile Pack"


def _charts(description: str = "") -> list[ChartSpec]:
    notes = note_rows(stream(24, start_beat=4), min_measures=10)
    return [ChartSpec(notes, difficulty="Beginner", meter=1, description=description),
            ChartSpec(notes, difficulty="Edit", meter=99, description=description)]


def _long(seed: str) -> str:
    return (seed * (LONG // len(seed) + 1))[:LONG]


def _sjis_folder(pack: Path, name: str) -> Path:
    """Make ``pack/<name in Shift-JIS bytes>`` with os.mkdir on bytes; the Path the game will see."""
    raw = os.fsencode(pack) + b"/" + name.encode("shift_jis")
    os.mkdir(raw)
    return Path(os.fsdecode(raw))


def make_hostile_library(root: Path) -> Path:
    """Write the library under ``root``; returns its songs folder (for ``--songs-dir``)."""
    songs = root / "Songs"
    pack = songs / PACK
    pack.mkdir(parents=True)
    # No #TITLE: the title is the folder name, lone surrogates and all; the music is a file that does not decode
    # and whose name is Shift-JIS bytes too.
    folder = _sjis_folder(pack, SJIS_NAMES[0])
    music = "曲".encode("shift_jis")
    (Path(os.fsdecode(os.fsencode(folder) + b"/" + music + b".ogg"))).write_bytes(b"OggS not really" * 64)
    text = b"#MUSIC:" + music + b".ogg;\n" + ssc_text(_charts(), TITLE=None, MUSIC=None).encode()
    (Path(os.fsdecode(os.fsencode(folder) + b"/song.ssc"))).write_bytes(text)
    # A Shift-JIS title inside a Shift-JIS folder (decoded by the loader's encoding fallbacks).
    folder = _sjis_folder(pack, SJIS_NAMES[1])
    text = ssc_text(_charts(), TITLE="夜の電車でダンス", ARTIST="作曲者")
    (folder / "song.ssc").write_bytes(text.encode("shift_jis"))
    (folder / "song.ogg").write_bytes(write_silence(root / "silence.ogg").read_bytes())  # soundfile: no surrogates
    write_song(pack, "Long", ssc_text(_charts(_long("description ")), TITLE=_long("Long title " + EMOJI),
                                      ARTIST=_long("Artist \u202e" + RTL)), suffix=".ssc")
    # Wider than GL_MAX_TEXTURE_SIZE (16384 on llvmpipe) even at the tests' small frame sizes.
    write_song(pack, "Longer", ssc_text(_charts(), TITLE=_long("W") * 4, ARTIST=_long("m") * 4), suffix=".ssc")
    write_song(pack, "Control", ssc_text(_charts(CONTROL), TITLE=CONTROL, ARTIST=CONTROL.replace("\t", "")),
               suffix=".ssc")
    write_song(pack, "RTL", ssc_text(_charts(), TITLE=RTL, ARTIST=RTL[::-1]), suffix=".ssc")
    write_song(pack, "Emoji", ssc_text(_charts(), TITLE=EMOJI * 3, ARTIST=EMOJI), suffix=".ssc")
    surrogate = "Lone \ud800 surrogate \udfff bytes".encode("utf-8", "surrogatepass")
    write_song(pack, "Surrogates", ssc_text(_charts(), TITLE="x").encode().replace(b"#TITLE:x;", b"#TITLE:" +
                                                                                    surrogate + b";"),
               suffix=".ssc")
    write_song(pack, "Huge stage", ssc_text(_charts(), TITLE="Huge stage", CAM2DANCESTAGE=_long("stage")),
               suffix=".ssc")
    write_song(pack, "Stage outside", ssc_text(_charts(), TITLE="Stage outside",
                                               CAM2DANCESTAGE="../../../etc/passwd"), suffix=".ssc")
    write_song(pack, "Broken " + "b" * 180, f"#TITLE:{_long('broken ')};\n#NOTES:\n" + "1" * 3000, suffix=".sm")
    write_song(songs / "Normal Pack", "Normal", ssc_text(_charts(), TITLE="A normal song", ARTIST="Someone"),
               suffix=".ssc")
    return songs


def write_hostile_scores(data_dir: Path, songs_dir: Path, long_date: bool = False) -> Path:
    """A scores.json for the library: a 2,000-character grade on the longest title's first chart, a table
    under ``"\\ud800"`` and one under a Shift-JIS song's key (escaped JSON, as the game writes only UTF-8);
    ``long_date`` adds a 2,000-character date (not an ISO date: the file is set aside as corrupt)."""
    from game.chart.library import scan_songs
    from game.scores import FORMAT, VERSION, chart_key

    found, _ = scan_songs([BUNDLED_SONGS, songs_dir])
    longest = max(found, key=lambda s: len(s.title))
    sjis = next(s for s in found if any(ord(c) >= 0xDC80 and ord(c) <= 0xDCFF for c in s.folder.name))

    def entry(grade: str = "A", date: str = "2024-05-01T12:00:00+00:00", percent: float = 12.5) -> dict:
        return {"grade": grade, "percent": percent, "judgments": {"W1": 3, "Miss": 2000}, "max_combo": 3,
                "date": date, "replay": "missing-0000.jsonl"}

    charts = {chart_key(longest, longest.charts[0]): [entry("G" * 2000), entry(EMOJI, percent=10.0)],
              "\ud800|Hard|\ud800|0000": [entry()],
              chart_key(sjis, sjis.charts[0]): [entry(CONTROL, percent=5.0)]}
    if long_date:
        charts["\ud800|Hard|\ud800|0000"].append(entry(date="2024-05-01T12:00:00" + "0" * 1981))
    data_dir.mkdir(parents=True, exist_ok=True)
    path = data_dir / "scores.json"
    path.write_text(json.dumps({"format": FORMAT, "version": VERSION, "charts": charts}), encoding="ascii")
    return path
