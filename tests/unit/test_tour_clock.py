"""The tour's clocks, its arguments and the Services hook that hands live play the tour's song clock."""

from __future__ import annotations

import pytest

from game.audio.music import AudioSongClock, MusicPlayer
from game.cli import build_parser
from game.config import Settings
from game.services import Services, UserDirs
from game.tour.record import TourClock, TourSongClock, safe_text


def test_the_tour_clock_counts_whole_frames_and_changes_step() -> None:
    clock = TourClock(30.0)
    for _ in range(30):
        clock.step()
    assert clock.now() == 1.0  # frames counted, not 30 float additions
    clock.set_step(2.0)
    clock.step()
    assert clock.now() == 3.0
    clock.set_step(None)
    for _ in range(3):
        clock.step()
    assert clock.now() == pytest.approx(3.1) and clock.dt == 1.0 / 30.0


def test_a_tour_song_clock_starts_where_asked_follows_the_offset_and_stops() -> None:
    clock = TourClock(10.0)
    song = clock.song_clock(None, user_offset_ms=100.0)
    assert isinstance(song, TourSongClock) and song.now() == 0.0  # stopped until started
    song.start(-1.5)
    assert song.now() == pytest.approx(-1.6)  # a positive offset makes notes later, as the audio clock does
    for _ in range(20):
        clock.step()
    assert song.now() == pytest.approx(0.4)
    song.stop()
    clock.step()
    assert song.now() == pytest.approx(0.4)


def test_services_hand_the_music_clock_unless_a_song_clock_factory_is_set(tmp_path) -> None:
    services = Services(settings=Settings(), dirs=UserDirs(tmp_path / "c", tmp_path / "d"))
    silent = MusicPlayer(None, 44100, 1024)
    assert isinstance(services.song_clock(silent, 0.0), AudioSongClock)
    assert isinstance(services.song_clock(None, 0.0), AudioSongClock)  # no player at all: a silent one
    tour = TourClock(60.0)
    services.song_clocks = tour.song_clock
    clock = services.song_clock(silent, 25.0)
    assert isinstance(clock, TourSongClock) and clock.user_offset_ms == 25.0


@pytest.mark.parametrize("args", [["--fps", "0"], ["--fps", "nan"], ["--fps", "-5"], ["--fps", "inf"],
                                  ["--fps", "1" * 400], ["--every", "2.5"], ["--play-s", "1e309"],
                                  ["--size", "10x10"]])
def test_bad_tour_arguments_are_refused_by_the_parser(args: list[str], capsys) -> None:
    with pytest.raises(SystemExit) as exc:
        build_parser().parse_args(["tour", "--out", "x", *args])
    assert exc.value.code == 2
    assert "Traceback" not in capsys.readouterr().err


def test_tour_arguments_and_defaults() -> None:
    args = build_parser().parse_args(["tour", "--out", "o", "--songs-dir", "a", "--songs-dir", "b", "--every", "5"])
    assert (args.size, args.fps, args.every, args.play_s, args.user_dir) == ((640, 360), 30.0, 5, 3.0, None)
    assert [str(d) for d in args.songs_dir] == ["a", "b"]
    with pytest.raises(SystemExit):
        build_parser().parse_args(["tour", "--out", "o", "--song", "a"])  # no prefix matching of --songs-dir


def test_safe_text_escapes_lone_surrogates() -> None:
    assert safe_text("a\udc83b\U0001f483") == "a\\udc83b\U0001f483"


def test_an_out_folder_that_cannot_be_written_is_one_line_before_anything_runs(tmp_path, capsys) -> None:
    """Refused by the argument's type (the one output-folder rule of every command): exit 2, one line."""
    import pytest

    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    with pytest.raises(SystemExit) as exit_:
        build_parser().parse_args(["tour", "--out", str(blocker / "out")])
    assert exit_.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--out" in err[0] and "is not a folder" in err[0]
