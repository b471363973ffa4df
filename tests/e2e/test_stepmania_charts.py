"""Issue 16: a folder of charts as StepMania reads and plays them (odd rows, lone heads, 7-row measures, wide rows,
unknown notes, negative .ssc BPMs and stops, a .sm negative BPM to the end). ``songs`` lists every song as
playable with each adjustment on its own warning line; every chart is then played through to the end by autoplay,
and one through the real game (``demo``), with no miss."""

from __future__ import annotations

from pathlib import Path

from game.chart.library import scan_songs
from game.clock import FrameSongClock, ManualClock
from game.config import Settings
from game.input.autoplay import AutoplaySource
from game.plays import Play, build_play
from tests.e2e.conftest import read_report
from tests.unit.simfile_factory import write_silence

SM_HEAD = "#TITLE:{title};\n#ARTIST:StepMania author;\n#MUSIC:song.ogg;\n#OFFSET:-0.010;\n#BPMS:{bpms};\n"
SSC_HEAD = "#VERSION:0.83;\n" + SM_HEAD


def _sm_chart(notes: str, difficulty: str = "Hard") -> str:
    return f"#NOTES:\n     dance-single:\n     :\n     {difficulty}:\n     7:\n     0.0,0.0,0.0,0.0,0.0:\n{notes}\n;\n"


def _ssc_chart(notes: str, difficulty: str = "Hard", **timing: str) -> str:
    tags = "".join(f"#{k}:{v};\n" for k, v in timing.items())
    return (f"#NOTEDATA:;\n#STEPSTYPE:dance-single;\n#DESCRIPTION:;\n#DIFFICULTY:{difficulty};\n#METER:7;\n{tags}"
            f"#NOTES:\n{notes}\n;\n")


def _measures(*measures: list[str]) -> str:
    """Measures as StepMania's editor writes them, each after its ``// measure n`` comment."""
    return "\n,".join(f"  // measure {m}\n" + "\n".join(rows) for m, rows in enumerate(measures))


STREAM = ["1000", "0100", "0010", "0001"]
SONGS = {
    "SevenRows": (".sm", SM_HEAD.format(title="Seven Rows", bpms="0.000=150.000") + _sm_chart(_measures(
        STREAM, ["1000", "0100", "0010", "0001", "1000", "0100", "0010"], ["1000", "0000", "0010", "0000", "0001"],
        ["1000", "0100", "0010", "0001", "1000", "0100", "0010", "0001", "1001"], STREAM)),
        ["note(s) off the 1/48-beat grid"]),
    "LoneHeads": (".sm", SM_HEAD.format(title="Lone Heads", bpms="0.000=140.000") + _sm_chart(_measures(
        ["2000", "0100", "0010", "0001"], ["0200", "0000", "0300", "1000"], ["0020", "0001", "0010", "0030"],
        STREAM)), ["hold head(s) without a tail removed"]),
    "WideRows": (".sm", SM_HEAD.format(title="Wide Rows", bpms="0.000=128.000") + _sm_chart(_measures(
        ["10000000", "0100 0000", "00100", "0001"], STREAM, ["2000", "0000", "3000", "00011"])),
        ["row(s) wider than 4 columns"]),
    "UnknownNotes": (".ssc", SSC_HEAD.format(title="Unknown Notes", bpms="0.000=160.000") + _ssc_chart(_measures(
        ["1N00", "0100", "00A0", "0001"], STREAM, ["100x", "0100", "0010", "0001"])),
        ["unknown note character(s) read as empty"]),
    "NegativeSsc": (".ssc", SSC_HEAD.format(title="Negative Ssc", bpms="0.000=150.000,8.000=-150.000,9.000=150.000")
                    + "#STOPS:4.000=-0.400,6.000=0.200;\n"
                    + _ssc_chart(_measures(STREAM, STREAM, STREAM, STREAM))
                    + _ssc_chart(_measures(STREAM, STREAM), "Easy", BPMS="0.000=120.000,4.000=-60.000",
                                 SCROLLS="0.000=1.000,4.000=0.500", SPEEDS="0.000=1.000=0.000=0"),
                    ["BPM(s) not positive", "stop(s) not positive", "Easy chart: #BPMS"]),
    "NegativeToEnd": (".sm", SM_HEAD.format(title="Negative To End", bpms="0.000=140.000,12.000=-140.000")
                      + _sm_chart(_measures(STREAM, STREAM, STREAM, STREAM)), ["lasts to the end of the chart"]),
}


def _pack(root: Path) -> Path:
    pack = root / "Songs" / "StepMania Oddities"
    for name, (suffix, text, _) in SONGS.items():
        folder = pack / name
        folder.mkdir(parents=True)
        (folder / f"{name}{suffix}").write_text(text, encoding="utf-8")
        write_silence(folder / "song.ogg", 1.0)
    return root / "Songs"


def _autoplay(song, chart) -> dict:
    manual = ManualClock(60.0)
    setup = build_play(song, chart, Settings(), FrameSongClock(manual), [AutoplaySource(chart.notes)])
    play = Play(setup)
    play.start()
    while not play.over:
        manual.step()
        play.tick()
    return play.reports()[0]


def test_songs_lists_every_stepmania_chart_with_each_adjustment(game, tmp_path: Path) -> None:
    songs_dir = _pack(tmp_path)
    listing = game("songs", "--songs-dir", str(songs_dir)).stdout
    assert "BROKEN" not in listing, listing
    blocks = {name: listing.split(f"/{name}:", 1)[1].split("StepMania Oddities/", 1)[0] for name in SONGS}
    for name, (_, _, adjustments) in SONGS.items():
        warnings = [ln.strip() for ln in blocks[name].splitlines() if ln.strip().startswith("warning:")]
        for expected in adjustments:
            assert any(expected in w and len(w) < 300 for w in warnings), f"{name}: no {expected!r} in {warnings}"
    assert listing.rstrip().splitlines()[-1].endswith(" 0 broken")

    songs, broken = scan_songs([songs_dir])
    assert not broken and {s.folder.name for s in songs} == set(SONGS)
    for song in songs:
        for chart in song.charts:
            report = _autoplay(song, chart)
            judged = report["judgments"]
            assert judged["Miss"] == 0 and judged["LetGo"] == 0 and judged["W1"] > 0, (song.title, judged)

    report = tmp_path / "r.json"
    game("demo", "--headless", "--autoplay", "--songs-dir", str(songs_dir), "--song", "SevenRows", "--fps", "30",
         "--size", "320x180", "--report", str(report))
    played = read_report(report)["judgments"]
    assert played["Miss"] == 0 and played["W1"] > 0
