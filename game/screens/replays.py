"""Keeping a finished play (its score and replay, through the ScoreBook) and watching a kept replay in-game."""

from __future__ import annotations

import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from game.input.events import PanelEvent

if TYPE_CHECKING:
    from game.app import App
    from game.audio.music import MusicPlayer
    from game.chart.song import Chart, Song
    from game.scores import ScoreEntry


def load_song_music(app: App, song: Song) -> MusicPlayer | None:
    """Load ``song``'s music into the app's player at the set volume; a decoder error is one message."""
    from game.screens.options import apply_volume

    music = app.music
    if music is not None and music.available and song.music_path is not None:
        try:
            music.load(song.music_path)
        except Exception as exc:  # noqa: BLE001 - any decoder error: play silent, say why
            app.notify(f"{song.music_path}: cannot play the music ({exc}); playing silent")
        apply_volume(music, app.settings.volume)
    return music.for_song(song.music_path) if music is not None else None


def demo_command(path: Path, song: Song, chart: Chart) -> str:
    """The command line that plays replay ``path`` back."""
    return f'demo --replay "{path}" --song "{song.name}" --difficulty {chart.difficulty}'


def player_events(events: Sequence[PanelEvent], player: int) -> list[PanelEvent]:
    """One player's events, as player 1's: a replay of that player's score alone."""
    return [e._replace(player=0) for e in events if e.player == player]


def keep_scores(app: App, song: Song, chart: Chart, reports: Sequence[dict],
                events: Sequence[PanelEvent]) -> list[int | None]:
    """Enter each player's play in the score book; each one's final rank (None: not in the table)."""
    book = app.scores
    played = {"judge_preset": app.settings.judge_preset, "judge_scale": app.settings.judge_scale}
    ranks: list[int | None] = []
    for player, report in enumerate(reports):
        entered = {**report, "grade": "F"} if report.get("failed") else report
        rank = book.add(song, chart, entered, player_events(events, player), played)
        if rank is not None:
            ranks = _moved_down(ranks, rank, book.top_n)
        ranks.append(rank)
    table = book.top(song, chart)
    for rank in ranks:
        if rank is not None and not book.read_only:
            path = book.replay_path(table[rank - 1])
            print(f"score #{rank} kept, replay: {path} (watch it with: {demo_command(path, song, chart)})")
    app.take_warnings(book.warnings)
    return ranks


def _moved_down(ranks: list[int | None], new: int, top_n: int) -> list[int | None]:
    """Earlier ranks after an entry is placed at ``new``: those at or below it move down one (or out)."""
    moved: list[int | None] = []
    for rank in ranks:
        if rank is not None and rank >= new:
            rank = rank + 1 if rank < top_n else None
        moved.append(rank)
    return moved


def watch_replay(app: App, song: Song, chart: Chart, entry: ScoreEntry, stage: str | None,
                 stage_dirs: Sequence[Path]) -> bool:
    """Play a kept score's replay on the gameplay screen (with music and stage); False, with a message, if
    its file cannot be read."""
    from game.audio.music import AudioSongClock, MusicPlayer
    from game.input.replay import ReplayError, ReplaySource, load_replay
    from game.screens.gameplay import GameplayScreen, PlaySetup

    path = app.scores.replay_path(entry)
    try:
        replay = load_replay(path)
    except ReplayError as exc:
        app.notify(str(exc))
        return False
    music = load_song_music(app, song)
    clock = AudioSongClock(music or MusicPlayer(None, 44100, 1024), user_offset_ms=app.settings.audio_offset_ms)
    setup = PlaySetup(song=song, charts=[chart], sources=[ReplaySource(replay.events)], clock=clock,
                      settings=app.settings, stage=stage, stage_dirs=stage_dirs, frame_timer=time.perf_counter)
    app.notify(f"replay of {entry.grade} {entry.percent:.2f}% ({entry.date[:10]}): {demo_command(path, song, chart)}")
    app.push(GameplayScreen(setup, lambda reports: app.pop()))
    return True
