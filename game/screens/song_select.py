"""Song select: the wheel of songs (by pack, or sorted by title, artist, BPM, difficulty or the latest play; a
search typed over it), the highlighted song's banner over its details (BPM range, length, charts, stage, best
scores), its background dimmed behind, and its music preview; broken songs with their reason.

Typing filters the wheel by title and artist (Backspace erases, Escape clears the search before it leaves), so
the screen's other letter keys take Ctrl. Drawing is in ``game.screens.song_select_view``; the wheel's order and
sections in ``game.screens.song_wheel``; the preview in ``game.audio.preview``.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import pygame

from game.audio.preview import MusicPreview
from game.commands.autochart import DEFAULT_OUT
from game.names import printable
from game.screens.base import Frame
from game.screens.song_art import SongArt
from game.screens.song_wheel import SORTS, Wheel, build_wheel, haystacks

if TYPE_CHECKING:
    from game.app import App
    from game.chart.song import Chart, Song
    from game.scores import ScoreEntry
    from game.screens.base import Screen
    from game.screens.stage_choice import StageChoice

MAX_QUERY = 40  # characters of a search
# Key -> (player, whether it turns the mod to its next kind rather than stepping its speed).
SPEED_KEYS = {pygame.K_F5: (0, False), pygame.K_F6: (1, False), pygame.K_F7: (0, True), pygame.K_F8: (1, True)}
SORT_KEY = pygame.K_F2
# Keys whose own TEXTINPUT (a keypad digit, a space that plays) is not typing.
_KEYPAD = {pygame.K_KP0, pygame.K_KP1, pygame.K_KP2, pygame.K_KP3, pygame.K_KP4, pygame.K_KP5, pygame.K_KP6,
           pygame.K_KP7, pygame.K_KP8, pygame.K_KP9, pygame.K_KP_PERIOD, pygame.K_KP_DIVIDE,
           pygame.K_KP_MULTIPLY, pygame.K_KP_MINUS, pygame.K_KP_PLUS, pygame.K_KP_EQUALS, pygame.K_KP_ENTER}


class SongSelectScreen:
    """Up/Down picks a song, PageUp/PageDown jumps a pack (a section of the sort), Left/Right a chart, Tab the
    stage, Enter plays; keypad Enter adds player 2 (keypad 4/6 pick their chart). F2 turns the sort (Shift: back).

    Typed text searches titles and artists; Backspace erases (Ctrl: all), Escape clears the search, then leaves;
    Space plays when nothing is typed. F5/F6 make player 1's/2's speed mod faster (Shift: slower), F7/F8 turn it
    to the next kind (x, C, M); the change is saved at once. Ctrl+O opens the options; Ctrl+R watches the
    replay of the highlighted chart's best score; Ctrl+A makes charts for a music file the player names (into
    ``autochart_out``, the ``autochart`` command's default folder).
    """

    def __init__(self, stages: StageChoice, autochart_out: Path = DEFAULT_OUT) -> None:
        self.stages = stages
        self.autochart_out = autochart_out
        self.picked_stage: dict[Path, str] = {}  # song folder -> the stage the player cycled to
        self.app: App | None = None
        self.index = 0  # the highlighted song's place in ``songs`` (the wheel's songs)
        self.chart_index = 0
        self.chart_index_p2 = 0  # player 2's chart, when two play (keypad 4/6 choose it)
        self.two_players = False
        self.sort = SORTS[0]
        self.query = ""  # the search typed
        self.wheel = Wheel()
        self.preview = MusicPreview(None)
        self.art = SongArt()
        self.now = 0.0  # the UI time of the last update
        self._wheel_key: tuple | None = None  # what the wheel was built from
        self._current: Song | None = None  # the song highlighted, found again when the wheel is built anew
        self._hay: tuple[int, list[str]] = (-1, [])  # (generation, what a search looks in)
        self._epoch = 0  # counts the returns from screens that covered this one (a play adds to the score book)
        self._covered = False
        self._eat_text = False  # the next TEXTINPUT is the key's own (a keypad digit, Space that played)

    def on_enter(self, app: App) -> None:
        self.app = app
        self.art = SongArt(threaded=bool(getattr(app, "live", False)))
        pygame.key.start_text_input()

    def on_exit(self) -> None:
        self.preview.stop()
        self.art.release()

    @property
    def songs(self) -> list[Song]:
        """The songs of the wheel, in its order (the search's and the sort's), as the song list is now."""
        if self.app is not None:
            self._keep_place()
        return self.wheel.songs

    @property
    def all_songs(self) -> list[Song]:
        return self.app.services.songs if self.app else []

    # -- the wheel -----------------------------------------------------------------------------------------------

    def _keep_place(self) -> None:
        """Build the wheel again when the songs, the sort or the search changed, and stay on the song that was
        highlighted wherever it now is (a background scan adds songs, a song is read again); a song the search
        leaves out hands the highlight to the first one shown."""
        services = self.app.services if self.app else None
        key = (services.generation if services else 0, len(self.all_songs), self.sort, self.query, self._epoch)
        if key != self._wheel_key:
            self._wheel_key = key
            self.wheel = self._build()
            place = self.wheel.place_of(self._current)
            if place is None and self._current is not None:
                folder = self._current.folder
                place = next((i for i, song in enumerate(self.wheel.songs) if song.folder == folder), None)
            if place is None:
                place = 0 if self._current is not None and self.query else self.index
            self.index = place
        songs = self.wheel.songs
        self.index = max(0, min(self.index, len(songs) - 1))
        if songs:  # (a search that shows none keeps the song to come back to)
            self._current = songs[self.index]
            last = len(songs[self.index].charts) - 1
            self.chart_index = max(0, min(self.chart_index, last))
            self.chart_index_p2 = max(0, min(self.chart_index_p2, last))

    def _build(self) -> Wheel:
        services = self.app.services if self.app else None
        if services is None:
            return Wheel()
        songs = services.songs
        hay = None
        if self.query.split():
            if self._hay[0] != services.generation or len(self._hay[1]) != len(songs):
                self._hay = (services.generation, haystacks(songs))
            hay = self._hay[1]
        played = self.app.scores.last_played() if self.sort == "recent" else None
        return build_wheel(songs, services.keys(), self.sort, self.query, hay, played)

    @property
    def song(self) -> Song | None:
        """The song highlighted (None: the wheel is empty)."""
        if self.app is not None:
            self._keep_place()
        return self._current if self.wheel.songs else None

    def _move(self, delta: int) -> None:
        if self.songs:
            self.index = (self.index + delta) % len(self.wheel.songs)
            self._keep_place()

    def _jump(self, step: int) -> None:
        if self.songs:
            self.index = self.wheel.next_section(self.index, step)
            self._keep_place()

    def set_sort(self, sort: str) -> None:
        """Sort the wheel by ``sort`` (one of ``SORTS``), the highlight staying on its song."""
        self.sort = sort
        self._keep_place()

    def set_query(self, query: str) -> None:
        """Search for ``query`` (cut to ``MAX_QUERY`` characters)."""
        self.query = query[:MAX_QUERY]
        self._keep_place()

    # -- keys ----------------------------------------------------------------------------------------------------

    def handle(self, event: object) -> None:
        kind = getattr(event, "type", None)
        if self.app is None:
            return
        self._keep_place()
        if kind == pygame.TEXTINPUT:
            eaten, self._eat_text = self._eat_text, False
            if not eaten:
                typed = "".join(ch for ch in getattr(event, "text", "") if ch.isprintable())
                if typed.strip() or self.query:  # a space alone does not start a search
                    self.set_query(self.query + typed)
            return
        if kind != pygame.KEYDOWN:
            return
        key, mod = event.key, getattr(event, "mod", 0)
        self._eat_text = key in _KEYPAD or key == pygame.K_SPACE and not self.query
        if mod & pygame.KMOD_CTRL:
            self._ctrl_key(key)
        elif key == pygame.K_ESCAPE:
            if self.query:
                self.set_query("")
            else:
                self.preview.stop()
                self.app.pop()
        elif key == pygame.K_BACKSPACE:
            self.set_query(self.query[:-1])
        elif key in (pygame.K_UP, pygame.K_DOWN):
            self._move(-1 if key == pygame.K_UP else 1)
        elif key in (pygame.K_PAGEUP, pygame.K_PAGEDOWN):
            self._jump(-1 if key == pygame.K_PAGEUP else 1)
        elif key == SORT_KEY:
            step = -1 if mod & pygame.KMOD_SHIFT else 1
            self.set_sort(SORTS[(SORTS.index(self.sort) + step) % len(SORTS)])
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
            step = -1 if mod & pygame.KMOD_SHIFT else 1
            self.picked_stage[song.folder] = self.stages.cycle(self.stage_for(song), step)
        elif key == pygame.K_KP_ENTER:
            self.two_players = not self.two_players
            self.chart_index_p2 = self.chart_index
        elif key in SPEED_KEYS:
            player, kind_step = SPEED_KEYS[key]
            self._change_speed(player, kind_step, -1 if mod & pygame.KMOD_SHIFT else 1)
        elif (key == pygame.K_RETURN or key == pygame.K_SPACE and not self.query) and self.songs:
            self._start()

    def _ctrl_key(self, key: int) -> None:
        """Ctrl+O options, Ctrl+R the best score's replay, Ctrl+A chart a music file, Ctrl+Backspace clears."""
        if key == pygame.K_BACKSPACE:
            self.set_query("")
        elif key == pygame.K_o:
            from game.screens.options import OptionsScreen

            self._cover(OptionsScreen(self.stages))
        elif key == pygame.K_r and self.songs:
            self._watch_best()
        elif key == pygame.K_a:
            from game.screens.autochart_prompt import AutochartPromptScreen

            self._cover(AutochartPromptScreen(self.autochart_out, self.add_song))

    def _cover(self, screen: Screen | None = None) -> None:
        """Another screen goes over this one (or is about to, when ``screen`` is None): the preview stops, and the
        wheel is built anew when this one is back (a play may have added a score)."""
        self.preview.stop()
        self._covered = True
        if screen is not None:
            self.app.push(screen)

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
        """Load the song folder holding ``simfile`` (new or re-charted) into the list, in order, and select it (a
        search that would hide it is cleared)."""
        services = self.app.services
        folder = simfile.parent
        index = services.read_song(folder)
        if index is None:
            broken = next((b for b in services.broken if b.folder == folder), None)
            self.app.notify(broken.reason if broken else f"{printable(folder)}: no song was written")
            self._keep_place()
            return
        song = services.songs[index]
        self._current, self.chart_index, self.query = song, 0, ""
        self._keep_place()
        self.app.notify(f"charted {song.title}: {len(song.charts)} charts in {printable(song.folder)}")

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
        self._cover()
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
            self._cover()
            start_live_play(self.app, song, charts, self.stage_for(song), self.stages.dirs)

    # -- time and drawing ----------------------------------------------------------------------------------------

    def update(self, now: float) -> None:
        if self.app is None:
            return
        self.now = now
        if self._covered:  # back on top
            self._covered = False
            self._epoch += 1
        self._keep_place()
        if self.preview.player is not self.app.music:
            self.preview.stop()
            self.preview = MusicPreview(self.app.music)
        self.preview.want(self.song, now)
        line = self.preview.update(now, self.app.settings.volume)
        if line is not None:
            self.app.notify(line)

    def draw(self, frame: Frame) -> None:
        from game.screens.song_select_view import draw_song_select

        if self.app is not None:
            self._keep_place()
            for line in self.art.poll(frame.ctx):
                self.app.notify(line)
        draw_song_select(self, frame)

    def speed_line(self) -> str:
        """The speed mods the play will use: player 1's, and player 2's when two play."""
        from game.config import speed_mods

        mods = speed_mods(self.app.settings)
        return f"Speed P1 {mods[0]}" + (f"   P2 {mods[1]}" if self.two_players else "")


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
