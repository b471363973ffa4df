"""Watching a kept replay in-game (keeping a finished play's score and replay is ``game.plays.keep_scores``)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from game.names import printable

if TYPE_CHECKING:
    from game.app import App
    from game.chart.song import Chart, Song
    from game.scores import ScoreEntry


def watch_replay(app: App, song: Song, chart: Chart, entry: ScoreEntry, stage: str | None,
                 stage_dirs: Sequence[Path]) -> bool:
    """Play a kept score's replay on the gameplay screen (with music and stage); False, with a message, if
    its file cannot be read or was recorded on another song, chart or simfile."""
    from game.input.replay import ReplayError, load_replay, mismatch
    from game.plays import demo_command, replay_play
    from game.screens.gameplay import GameplayScreen

    path = app.scores.replay_path(entry)
    try:
        replay = load_replay(path)
    except ReplayError as exc:
        app.notify(printable(exc))
        return False
    differs = mismatch(replay.header, song, chart)
    if differs is not None:
        app.notify(f"{printable(path)}: recorded on {differs}; not played")
        return False
    setup = replay_play(app, song, chart, replay, stage, stage_dirs)
    app.notify(f"replay of {entry.grade} {entry.percent:.2f}% ({entry.date[:10]}): {demo_command(path, song, chart)}")
    app.push(GameplayScreen(setup, lambda reports: app.pop()))
    return True
