"""Song select: songs with title, artist, BPM, length and charts, the highlighted chart's best scores;
broken songs with their reason."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import pygame

from game.commands.autochart import DEFAULT_OUT
from game.names import printable
from game.screens import ui
from game.screens.base import Frame
from game.screens.score_table import draw_score_table
from game.screens.song_scan import draw_scan

if TYPE_CHECKING:
    from game.app import App
    from game.chart.song import Chart, Song
    from game.scores import ScoreEntry
    from game.screens.stage_choice import StageChoice

VISIBLE_ROWS = 9
SCORE_ROWS = 3
# Key -> (player, whether it turns the mod to its next kind rather than stepping its speed).
SPEED_KEYS = {pygame.K_F5: (0, False), pygame.K_F6: (1, False), pygame.K_F7: (0, True), pygame.K_F8: (1, True)}


class SongSelectScreen:
    """Up/Down picks a song, Left/Right a chart, Tab the stage, Enter plays; keypad Enter adds player 2.

    F5/F6 make player 1's/2's speed mod faster (Shift: slower), F7/F8 turn it to the next kind (x, C, M); the
    change is saved at once. O opens the options; R watches the replay of the highlighted chart's best score; A
    makes charts for a music file the player names (into ``autochart_out``, the ``autochart`` command's default
    folder).
    """

    def __init__(self, stages: StageChoice, autochart_out: Path = DEFAULT_OUT) -> None:
        self.stages = stages
        self.autochart_out = autochart_out
        self.picked_stage: dict[Path, str] = {}  # song folder -> the stage the player cycled to
        self.app: App | None = None
        self.index = 0
        self.chart_index = 0
        self.chart_index_p2 = 0  # player 2's chart, when two play (keypad 4/6 choose it)
        self.two_players = False
        self._shown: tuple[int, Song | None] = (-1, None)  # (services.generation, the song at index) last frame

    def on_enter(self, app: App) -> None:
        self.app = app

    def on_exit(self) -> None:
        pass

    @property
    def songs(self) -> list[Song]:
        return self.app.services.songs if self.app else []

    def _move(self, delta: int) -> None:
        self._keep_place()
        if self.songs:
            self.index = (self.index + delta) % len(self.songs)
            self.chart_index = min(self.chart_index, len(self.songs[self.index].charts) - 1)
            self._shown = (self._shown[0], self.songs[self.index])
            self.chart_index_p2 = min(self.chart_index_p2, len(self.songs[self.index].charts) - 1)

    def handle(self, event: object) -> None:
        if getattr(event, "type", None) != pygame.KEYDOWN or self.app is None:
            return
        self._keep_place()
        key = event.key
        if key == pygame.K_ESCAPE:
            self.app.pop()
        elif key == pygame.K_UP:
            self._move(-1)
        elif key == pygame.K_DOWN:
            self._move(1)
        elif key in (pygame.K_LEFT, pygame.K_RIGHT) and self.songs:
            charts = self.songs[self.index].charts
            step = -1 if key == pygame.K_LEFT else 1
            self.chart_index = max(0, min(len(charts) - 1, self.chart_index + step))
        elif key in (pygame.K_KP4, pygame.K_KP6) and self.songs and self.two_players:
            charts = self.songs[self.index].charts
            step = -1 if key == pygame.K_KP4 else 1
            self.chart_index_p2 = max(0, min(len(charts) - 1, self.chart_index_p2 + step))
        elif key == pygame.K_TAB and self.songs:
            song = self.songs[self.index]
            step = -1 if event.mod & pygame.KMOD_SHIFT else 1
            self.picked_stage[song.folder] = self.stages.cycle(self.stage_for(song), step)
        elif key == pygame.K_KP_ENTER:
            self.two_players = not self.two_players
            self.chart_index_p2 = self.chart_index
        elif key in SPEED_KEYS:
            player, kind = SPEED_KEYS[key]
            self._change_speed(player, kind, -1 if event.mod & pygame.KMOD_SHIFT else 1)
        elif key in (pygame.K_RETURN, pygame.K_SPACE) and self.songs:
            self._start()
        elif key == pygame.K_o:
            from game.screens.options import OptionsScreen

            self.app.push(OptionsScreen(self.stages))
        elif key == pygame.K_r and self.songs:
            self._watch_best()
        elif key == pygame.K_a:
            from game.screens.autochart_prompt import AutochartPromptScreen

            self.app.push(AutochartPromptScreen(self.autochart_out, self.add_song))

    def _change_speed(self, player: int, kind: bool, direction: int) -> None:
        """One step of a player's speed mod (or its next kind), saved at once (a failure is one message)."""
        from game.config import save_settings
        from game.screens.option_rows import SpeedRow

        row = SpeedRow(player)
        settings = self.app.settings
        if kind:
            row.next_kind(settings, direction)
        else:
            row.adjust(settings, direction, False)
        path = self.app.services.dirs.settings_file
        try:
            save_settings(settings, path)
        except OSError as exc:
            self.app.notify(f"{path}: cannot save the settings ({exc.strerror or exc}); they last until you quit")

    def add_song(self, simfile: Path) -> None:
        """Load the song folder holding ``simfile`` (new or re-charted) into the list, in order, and select it."""
        services = self.app.services
        folder = simfile.parent
        index = services.read_song(folder)
        if index is None:
            broken = next((b for b in services.broken if b.folder == folder), None)
            self.app.notify(broken.reason if broken else f"{printable(folder)}: no song was written")
            self._keep_place()
            return
        self.index, self.chart_index = index, 0
        song = services.songs[index]
        self._shown = (services.generation, song)
        self.app.notify(f"charted {song.title}: {len(song.charts)} charts in {printable(song.folder)}")

    def _keep_place(self) -> None:
        """After the song list changed (a background scan adding songs, a song read again): stay on the song that
        was highlighted, wherever it now is."""
        songs = self.songs
        generation = self.app.services.generation if self.app else 0
        if generation != self._shown[0]:
            current = self._shown[1]
            if current is not None:
                self.index = next((i for i, song in enumerate(songs) if song is current), min(self.index,
                                                                                               len(songs) - 1))
            self.index = max(0, min(self.index, len(songs) - 1))
            if songs:
                self.chart_index = max(0, min(self.chart_index, len(songs[self.index].charts) - 1))
        self._shown = (generation, songs[self.index] if songs else None)

    def _loaded(self, song: Song, chart: Chart) -> bool:
        """Read the chart's notes now (a listed chart's come from its simfile); a simfile that broke or changed
        since it was listed is one line, and the song is read again (listed anew, or among the broken)."""
        from game.chart.loader import SongLoadError

        try:
            chart.load()
            return True
        except SongLoadError as exc:
            self.app.notify(str(exc))
        self.app.services.read_song(song.folder)
        self._keep_place()
        return False

    def best_scores(self, song: Song, chart: Chart) -> list[ScoreEntry]:
        """The chart's score table, best first."""
        return self.app.scores.top(song, chart) if self.app else []

    def _watch_best(self) -> None:
        from game.screens.replays import watch_replay

        song = self.songs[self.index]
        chart = song.charts[self.chart_index]
        best = self.best_scores(song, chart)
        if not best:
            self.app.notify(f"no scores yet for {song.title} ({chart.difficulty}): no replay to watch")
            return
        if not self._loaded(song, chart):
            return
        watch_replay(self.app, song, chart, best[0], self.stage_for(song), self.stages.dirs)

    def stage_for(self, song: Song) -> str | None:
        """The stage ``song`` will be played on: the player's pick, else the usual choice (None: none)."""
        return self.picked_stage.get(song.folder) or self.stages.name_for(song)

    def charts_for(self, song: Song) -> list[Chart]:
        """Each player's chart of ``song``: player 1's, and player 2's own when two play."""
        charts = [song.charts[self.chart_index]]
        if self.two_players:
            charts.append(song.charts[min(self.chart_index_p2, len(song.charts) - 1)])
        return charts

    def _start(self) -> None:
        song = self.songs[self.index]
        charts = self.charts_for(song)
        if all(self._loaded(song, chart) for chart in dict.fromkeys(charts)):
            start_live_play(self.app, song, charts, self.stage_for(song), self.stages.dirs)

    def update(self, now: float) -> None:
        if self.app is not None:
            self._keep_place()

    def draw(self, frame: Frame) -> None:
        ui.clear(frame, ui.BACKGROUND)
        w, h = frame.width, frame.height
        text = frame.text
        text.draw("Select a song", w * 0.05, h * 0.05, int(h * 0.05), ui.TEXT)
        if self.two_players:
            text.draw("2 players", w * 0.95, h * 0.05, int(h * 0.04), ui.ACCENT, anchor="topright")
        songs = self.songs
        first = max(0, min(self.index - VISIBLE_ROWS // 2, len(songs) - VISIBLE_ROWS))
        row_h = h * 0.075
        for row, song in enumerate(songs[first:first + VISIBLE_ROWS]):
            i = first + row
            y = h * 0.15 + row * row_h
            if i == self.index:
                ui.rect(frame, w * 0.03, y - row_h * 0.1, w * 0.5, row_h * 0.9, ui.HIGHLIGHT)
            text.draw(song.title, w * 0.05, y, int(row_h * 0.42), ui.TEXT, max_width=w * 0.47)
            text.draw(song.artist, w * 0.05, y + row_h * 0.5, int(row_h * 0.3), ui.DIM, max_width=w * 0.47)
        scanning = draw_scan(frame, self.app.services, w * 0.05, h * 0.1, w * 0.5) if self.app else False
        if songs:
            self._draw_details(frame, songs[self.index])
        elif not scanning:
            text.draw("No songs found. Put StepMania songs in assets/songs/ or use --songs-dir.",
                      w * 0.05, h * 0.2, int(h * 0.035), ui.DIM, max_width=w * 0.9)
        self._draw_broken(frame)
        text.draw("Up/Down song  Left/Right chart (P2: keypad 4/6)  Tab stage  Enter play  Keypad Enter: 2 players  "
                  "F5/F6 speed "
                  "(Shift slower)  F7/F8 speed type  R replay  A chart a file  O options  Esc back",
                  w / 2, h * 0.96, int(h * 0.028), ui.DIM, anchor="center", max_width=w * 0.98)

    def _draw_details(self, frame: Frame, song: Song) -> None:
        w, h = frame.width, frame.height
        text = frame.text
        x = w * 0.58
        lo, hi = song.bpm_range
        bpm = f"{lo:g}" if abs(hi - lo) < 1e-6 else f"{lo:g} - {hi:g}"
        minutes, seconds = divmod(int(song.length_s), 60)
        column = w * 0.38  # the details column, from x to the screen's right margin
        text.draw(f"BPM {bpm}   {minutes}:{seconds:02d}", x, h * 0.15, int(h * 0.04), ui.TEXT, max_width=column)
        for i, chart in enumerate(song.charts):
            y = h * 0.23 + i * h * 0.065
            color = ui.difficulty_color(chart.difficulty)
            if i == self.chart_index:
                ui.rect(frame, x - w * 0.01, y - h * 0.008, w * 0.38, h * 0.058, ui.HIGHLIGHT)
            if self.two_players and i == self.chart_index_p2:
                text.draw("P2", x - w * 0.015, y + h * 0.005, int(h * 0.03), ui.ACCENT, anchor="topright")
            text.draw(chart.difficulty, x, y, int(h * 0.04), color, max_width=w * 0.24)
            text.draw(f"{chart.meter}", x + w * 0.25, y, int(h * 0.04), color, max_width=w * 0.035)
            text.draw(f"{chart.counts.notes} notes", x + w * 0.29, y + h * 0.01, int(h * 0.025), ui.DIM,
                      max_width=column - w * 0.29)
        name = self.stage_for(song)
        title = self.stages.title(name)
        if name is None:
            label, color = "Stage: none (plain background)", ui.DIM
        elif title is None:
            label, color = f"Stage: {name} (not found: plain background)", ui.WARN
        else:
            label, color = f"Stage: {title} ({name})", ui.TEXT
        y = h * 0.25 + len(song.charts) * h * 0.065
        text.draw(label, x, y, int(h * 0.035), color, max_width=column)
        text.draw(self.speed_line(), x, y + h * 0.05, int(h * 0.03), ui.TEXT, max_width=column)
        chart = song.charts[self.chart_index]
        y += h * 0.05
        text.draw(f"Best scores ({chart.difficulty})", x, y + h * 0.06, int(h * 0.035), ui.DIM, max_width=column)
        draw_score_table(frame, self.best_scores(song, chart), x, y + h * 0.11, w * 0.38, h * 0.045, SCORE_ROWS,
                         judgments=False)

    def speed_line(self) -> str:
        """The speed mods the play will use: player 1's, and player 2's when two play."""
        from game.config import speed_mods

        mods = speed_mods(self.app.settings)
        return f"Speed P1 {mods[0]}" + (f"   P2 {mods[1]}" if self.two_players else "")

    def _draw_broken(self, frame: Frame) -> None:
        broken = self.app.services.broken if self.app else []
        if not broken:
            return
        w, h = frame.width, frame.height
        y = h * 0.84 - 0.034 * h * min(len(broken), 3)
        frame.text.draw(f"{len(broken)} song(s) could not be loaded:", w * 0.05, y, int(h * 0.028), ui.WARN,
                        max_width=w * 0.9)
        for item in broken[:3]:
            y += h * 0.034
            frame.text.draw(f"{item.display_name}: {item.reason}", w * 0.05, y, int(h * 0.024), ui.DIM,
                            max_width=w * 0.9)


def start_live_play(app: App, song: Song, charts: Sequence[Chart], stage: str | None,
                    stage_dirs: Sequence[Path]) -> None:
    """Play ``charts`` (one per player) with the keyboard and the music on ``stage`` (None: no stage), then show
    the results.

    A play that reaches its end is entered in the score book: each player's score that makes their chart's
    table is kept with its replay in the user's data folder.
    """
    from game.plays import keep_scores, live_play
    from game.screens.gameplay import GameplayScreen
    from game.screens.results import ResultsScreen

    setup = live_play(app, song, charts, stage, stage_dirs)

    def show_results(reports: list[dict]) -> None:
        ranks = keep_scores(app, song, charts, reports, setup.events)
        difficulty = " / ".join(dict.fromkeys(c.difficulty for c in charts))
        shown = [r if c is charts[0] else None for r, c in zip(ranks, charts, strict=True)]  # P1's table shown
        app.replace(ResultsScreen(song.title, difficulty, reports, song=song, chart=charts[0], ranks=shown,
                                  stage=stage, stage_dirs=stage_dirs))

    app.push(GameplayScreen(setup, show_results))
