"""A play: what it is made of (``PlaySetup``), how it is built (``build_play``), how it runs (``Play``).

Every play is made by ``build_play``: live from song select (``live_play``), a kept replay
(``replay_play``), the ``demo`` command and the soak bench. A play shown live follows the music
(``Services.song_clock``); a scripted, headless one counts frames (``game.clock.FrameSongClock``).
``Play`` runs one on the gameplay screen: it reads the song clock once a frame and hands that time down
(judging, the frame's ``PlaySnapshot``), and stamps input by ``game.clock.input_time``. A finished play's
scores are kept by ``keep_scores``.

No GL and no pygame at import: the audio and input modules a live play needs are imported when one is built.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

from game.clock import Clock, input_time
from game.input.controls import Debouncer
from game.input.events import InputSource, PanelEvent
from game.names import printable
from game.play import PlaySession, PlaySnapshot
from game.play.presets import judge_preset

if TYPE_CHECKING:
    from game.audio.music import MusicPlayer
    from game.chart.song import Chart, Song
    from game.config import Settings
    from game.input.keyboard import Control
    from game.input.replay import Replay, ReplayRecorder
    from game.scores import ScoreBook
    from game.services import Services

LEAD_IN_S = 1.5  # time before the first note, at least
TAIL_S = 1.0  # time after the last judgment deadline before results
LIFE_SAMPLE_S = 0.5  # the results' life graph: one sample of each player's life this often


class KeyFeeder(Protocol):
    """Turns key and pad presses into panel input (the keyboard source, the keyboard's simulated feet, or a
    debouncer in front of one)."""

    def feed(self, key: Control, pressed: bool, t: float) -> object: ...

    def flush(self, now: float) -> None:
        """Pass on what waits until ``now`` (a debouncer's held-back change); nothing for the others."""
        ...


class PlayHost(Protocol):
    """What building a play and keeping its scores need of the running game (``game.app.App`` is one)."""

    services: Services

    @property
    def settings(self) -> Settings: ...

    @property
    def music(self) -> MusicPlayer | None: ...

    @property
    def scores(self) -> ScoreBook: ...

    def notify(self, message: str) -> None: ...

    def take_warnings(self, warnings: list[str]) -> None: ...


def bundled_stage_dirs() -> list[Path]:
    """The stage folders of a play that names none: the bundled stages."""
    from game.stages.registry import BUNDLED_STAGES

    return [BUNDLED_STAGES]


@dataclass
class PlaySetup:
    """Everything one play needs; made by ``build_play``."""

    song: Song
    charts: Sequence[Chart]  # one per player
    sources: Sequence[InputSource]
    clock: Clock  # the song clock
    settings: Settings
    keyboard: KeyFeeder | None = None
    recorder: ReplayRecorder | None = None
    events: list[PanelEvent] = field(default_factory=list)  # every event judged, in order
    stage: str | None = None  # the stage drawn behind the track (None: the plain background)
    stage_dirs: Sequence[Path] = field(default_factory=bundled_stage_dirs)
    dancer: bool = True  # a dancer performs player 1's chart on the stage
    frame_timer: Callable[[], float] | None = None  # wall clock of a live play, to spot a too-slow stage


class Play:
    """One play running: its session, fed once a frame at the song time its clock gives then.

    ``tick`` is the one reader of the song clock in a frame: the time it reads is judged, kept as ``t`` and
    handed to the views in ``snapshot``. Input read between frames is stamped by ``input_time``. The setup's
    clock and sources are looked up at each use, so they may be swapped before the play starts.
    """

    def __init__(self, setup: PlaySetup) -> None:
        self.setup = setup
        settings = setup.settings
        tracks = [c.notes for c in setup.charts]
        self.session = PlaySession.for_preset(tracks, judge_preset(settings.judge_preset), settings.judge_scale,
                                              players=len(tracks), fail_enabled=settings.fail_enabled)
        firsts = [float(t.time[0]) for t in tracks if len(t)]
        self.start_s = min(0.0, min(firsts, default=0.0) - LEAD_IN_S)
        last = self.session.last_deadline
        self.end_s = (0.0 if last is None else last) + TAIL_S
        self.t = self.start_s
        self.snapshot: PlaySnapshot = self.session.snapshot(self.t)
        self.life_graph: list[list[tuple[float, float]]] = [[] for _ in tracks]  # (song time, life) per player

    def start(self) -> None:
        """Start the song clock (and its music) at the lead-in."""
        self.setup.clock.start(self.start_s)

    def stop(self) -> None:
        """Stop the song clock and its music."""
        self.setup.clock.stop()

    def input_time(self, event: object = None) -> float:
        """The song time an input event read now is stamped with (``game.clock.input_time``)."""
        return input_time(self.setup.clock, event)

    def tick(self) -> PlaySnapshot:
        """Read the song clock (this frame's time), judge every input up to it, and snapshot the play."""
        t = self.setup.clock.now()
        self.t = t
        if self.setup.keyboard is not None:
            self.setup.keyboard.flush(t)
        events = sorted((e for src in self.setup.sources for e in src.poll(t)), key=lambda e: e.t)
        self.setup.events.extend(events)
        if self.setup.recorder is not None:
            self.setup.recorder.extend(events)
        self.session.feed(events)
        self.session.advance(t)
        self.snapshot = self.session.snapshot(t)
        for graph, player in zip(self.life_graph, self.snapshot.players, strict=True):
            if not graph or t - graph[-1][0] >= LIFE_SAMPLE_S:
                graph.append((round(t, 3), round(player.life, 4)))
        return self.snapshot

    @property
    def over(self) -> bool:
        """The song has passed its end, or every player has failed."""
        return self.t >= self.end_s or all(p.failed for p in self.snapshot.players)

    def reports(self) -> list[dict]:
        """Each player's results as plain data, with the life graph over the song."""
        return [{**self.session.report(p), "life_graph": [list(point) for point in self.life_graph[p]]}
                for p in range(self.session.players)]

    def progress(self) -> float:
        """How far through the song the play is, 0..1."""
        span = max(self.end_s - self.start_s, 1e-9)
        return min(1.0, max(0.0, (self.t - self.start_s) / span))


def build_play(song: Song, chart: Chart, settings: Settings, clock: Clock, sources: Sequence[InputSource], *,
               players: int = 1, keyboard: KeyFeeder | None = None, recorder: ReplayRecorder | None = None,
               stage: str | None = None, stage_dirs: Sequence[Path] | None = None,
               live: bool = False, charts: Sequence[Chart] | None = None) -> PlaySetup:
    """The one way a play is made: ``chart`` for ``players`` players (or each player's own of ``charts``) on
    ``clock``, fed by ``sources``.

    A ``live`` play (one shown in real time) debounces its key and pad input and watches its frame rate, so a
    stage too slow for the machine gives way to the simple one.
    """
    if live and keyboard is not None:
        keyboard = Debouncer(keyboard.feed)  # pads and switches bounce; StepMania's 20 ms, first press's time
    return PlaySetup(song=song, charts=list(charts) if charts else [chart] * players, sources=list(sources),
                     clock=clock, settings=settings,
                     keyboard=keyboard, recorder=recorder, stage=stage,
                     stage_dirs=list(stage_dirs) if stage_dirs is not None else bundled_stage_dirs(),
                     frame_timer=time.perf_counter if live else None)


def live_play(host: PlayHost, song: Song, charts: Sequence[Chart], stage: str | None,
              stage_dirs: Sequence[Path] | None) -> PlaySetup:
    """``charts`` (one per player) danced on the cameras (or the keyboard's simulated feet), to the music."""
    from game.input.tracker.select import CALIBRATION_FILE, open_feet_input

    settings = host.settings
    clock = host.services.song_clock(load_song_music(host, song), settings.audio_offset_ms)
    cameras = host.services.cameras
    feet, source, note = open_feet_input(not cameras, host.services.bindings(), functools.partial(input_time, clock),
                                         host.services.dirs.config / CALIBRATION_FILE, len(charts),
                                         probe=lambda: cameras)
    if note:
        host.services.warn(note)
    return build_play(song, charts[0], settings, clock, [source], keyboard=feet, stage=stage,
                      stage_dirs=stage_dirs, live=True, charts=charts)


def replay_play(host: PlayHost, song: Song, chart: Chart, replay: Replay, stage: str | None,
                stage_dirs: Sequence[Path]) -> PlaySetup:
    """A kept ``replay`` of ``chart`` played back to the music."""
    from game.input.replay import ReplaySource

    clock = host.services.song_clock(load_song_music(host, song), host.settings.audio_offset_ms)
    return build_play(song, chart, host.settings, clock, [ReplaySource(replay.events)], stage=stage,
                      stage_dirs=stage_dirs, live=True)


def load_song_music(host: PlayHost, song: Song) -> MusicPlayer | None:
    """Load ``song``'s music into the host's player at the set volume; a decoder error is one message."""
    from game.audio.music import apply_volume

    music = host.music
    if music is not None and music.available and song.music_path is not None:
        try:
            music.load(song.music_path)
        except Exception as exc:  # noqa: BLE001 - any decoder error: play silent, say why
            host.notify(f"{printable(song.music_path)}: cannot play the music ({printable(exc)}); playing silent")
        apply_volume(music, host.settings.volume)
    return music.for_song(song.music_path) if music is not None else None


def demo_command(path: Path, song: Song, chart: Chart) -> str:
    """The command line that plays replay ``path`` back."""
    return f'demo --replay "{printable(path)}" --song "{song.display_name}" --difficulty {chart.difficulty}'


def player_events(events: Sequence[PanelEvent], player: int) -> list[PanelEvent]:
    """One player's events, as player 1's: a replay of that player's score alone."""
    return [e._replace(player=0) for e in events if e.player == player]


def keep_scores(host: PlayHost, song: Song, charts: Sequence[Chart], reports: Sequence[dict],
                events: Sequence[PanelEvent]) -> list[int | None]:
    """Enter each player's play in the score book of their chart; each one's final rank (None: not in the
    table). A failed play in which the player hit nothing (a player who did not dance) is not entered."""
    book = host.scores
    played = {"judge_preset": host.settings.judge_preset, "judge_scale": host.settings.judge_scale}
    ranks: list[int | None] = []
    for player, (chart, report) in enumerate(zip(charts, reports, strict=True)):
        if report.get("failed") and not any(report["judgments"].get(w, 0) for w in ("W1", "W2", "W3", "W4", "W5")):
            ranks.append(None)
            continue
        entered = {**report, "grade": "F"} if report.get("failed") else report
        rank = book.add(song, chart, entered, player_events(events, player), played)
        if rank is not None:
            same = [i for i in range(player) if charts[i] is chart]  # earlier entries in this table move down
            moved = _moved_down([ranks[i] for i in same], rank, book.top_n)
            for i, r in zip(same, moved, strict=True):
                ranks[i] = r
        ranks.append(rank)
    for player, rank in enumerate(ranks):
        table = book.top(song, charts[player])
        if rank is not None and not book.read_only:
            path = book.replay_path(table[rank - 1])
            print(f"score #{rank} kept, replay: {path} (watch it with: {demo_command(path, song, charts[player])})")
    host.take_warnings(book.warnings)
    return ranks


def _moved_down(ranks: list[int | None], new: int, top_n: int) -> list[int | None]:
    """Earlier ranks after an entry is placed at ``new``: those at or below it move down one (or out)."""
    moved: list[int | None] = []
    for rank in ranks:
        if rank is not None and rank >= new:
            rank = rank + 1 if rank < top_n else None
        moved.append(rank)
    return moved
