"""The tour's scripts: what a player would press on each screen, as generators advanced once per frame.

A script runs inside the app's frame hook, after a frame is drawn: the events it posts are read by the app
at the start of the next frame, and each ``yield`` lets one frame pass. Scripts only press keys and type
text; they read the screens (the rows, the songs, the chart being played) to know what to press, and raise
:class:`game.tour.runner.TourError` when the screen they expect does not come.
"""

from __future__ import annotations

import argparse
import dataclasses
from collections.abc import Callable, Iterator
from typing import TYPE_CHECKING, Any

import pygame

from game.screens.gameplay import GIVE_UP_HOLD_S, QUIT_HOLD_S
from game.tour.record import TourError

if TYPE_CHECKING:
    from game.app import App
    from game.tour.record import TourClock, TourRecord

Steps = Iterator[None]
WAIT_FRAMES = 90  # a screen expected after a key press comes within this many frames
FAST_STEP_S = 1.0  # the clock's step while a play is fast-forwarded to its end
CALIBRATION_STEP_S = 0.25  # the clock's step during the calibration taps (the beats fall on it)
CALIBRATION_TAPS = 18
# What is typed into the autochart prompt: emoji, right-to-left, control characters, a long run of text.
TYPED = ("🎵 ダンス 💃🏽 ", "\u202eتجربة\u202c עברית ", "tab\there\x01\x7f ", "long" * 400)


class Driver:
    """What a script drives the app with: key presses and text through pygame's event queue, waits, PNGs."""

    def __init__(self, app: App, clock: TourClock, record: TourRecord, leg: str) -> None:
        self.app, self.clock, self.record, self.leg = app, clock, record, leg

    @property
    def top(self) -> Any:
        return self.app.top

    @property
    def top_name(self) -> str:
        return type(self.app.top).__name__

    def post(self, kind: int, **attrs: Any) -> None:
        pygame.event.post(pygame.event.Event(kind, **attrs))

    def down(self, key: int, mod: int = 0) -> None:
        self.post(pygame.KEYDOWN, key=key, mod=mod, unicode="", scancode=0)

    def up(self, key: int, mod: int = 0) -> None:
        self.post(pygame.KEYUP, key=key, mod=mod, unicode="", scancode=0)

    def key(self, key: int, mod: int = 0, frames: int = 1) -> Steps:
        """Press and release ``key`` (with modifiers ``mod``), then let ``frames`` frames pass."""
        self.down(key, mod)
        self.up(key, mod)
        yield from self.frames(frames)

    def hold(self, key: int, seconds: float, snap: str | None = None) -> Steps:
        """Hold ``key`` down for ``seconds`` of the app's time (a hold-to-quit), snapping halfway if asked."""
        self.down(key)
        start = self.app.clock.now()
        snapped = snap is None
        while self.app.clock.now() - start < seconds + 2 * self.clock.dt:
            yield
            if not snapped and self.app.clock.now() - start >= seconds / 2:
                self.snap(snap)
                snapped = True
        self.up(key)
        yield

    def text(self, text: str) -> Steps:
        """Type ``text`` (one TEXTINPUT event, as an input method sends it)."""
        self.post(pygame.TEXTINPUT, text=text)
        yield

    def frames(self, count: int) -> Steps:
        for _ in range(count):
            yield

    def expect(self, name: str, limit: int = WAIT_FRAMES) -> Steps:
        """Let frames pass until screen ``name`` is on top; TourError if it does not come."""
        for _ in range(limit):
            if self.top_name == name:
                return
            yield
        if self.top_name != name:
            raise TourError(f"expected the {name}, found the {self.top_name} after {limit} frames")

    def snap(self, label: str) -> None:
        """Write the frame just drawn as a PNG named after the leg and ``label``."""
        self.record.snap(self.app.window.read_rgb(), f"{self.leg}-{label}")

    def fast(self, step_s: float | None) -> None:
        """Run the clock at ``step_s`` a frame (None: the normal rate)."""
        self.clock.set_step(step_s)


# ---- title, options and calibration ----------------------------------------------------------------------

def options_leg(d: Driver, args: argparse.Namespace) -> Steps:
    """Title -> options: every row changed and changed back (binding rows bound and restored, the sync row
    opens the calibration) -> title -> quit."""
    from game.screens import option_rows as rows

    d.fast(None)
    yield from d.expect("TitleScreen")
    yield from d.frames(2)
    yield from d.key(pygame.K_o)
    yield from d.expect("OptionsScreen")
    screen = d.top
    before = dataclasses.asdict(d.app.settings)
    rebound = False
    for i, row in enumerate(list(screen.rows)):
        if screen.index != i:
            raise TourError(f"options: expected row {i}, the highlight is on row {screen.index}")
        if isinstance(row, rows.NumberRow):
            yield from change_and_back(d, 0)
            yield from change_and_back(d, pygame.KMOD_SHIFT)
        elif isinstance(row, rows.ChoiceRow | rows.ToggleRow | rows.ResolutionRow):
            yield from change_and_back(d, 0)
        elif isinstance(row, rows.ActionRow) and row.action.startswith("bind_pad_"):
            yield from bind_pad(d, row.action == "bind_pad_1")
            yield from d.expect("OptionsScreen")
        elif isinstance(row, rows.ActionRow):
            yield from d.key(pygame.K_RETURN)
            yield from calibrate(d)
            yield from d.expect("OptionsScreen")
        elif isinstance(row, rows.BindingRow):
            yield from d.key(pygame.K_RETURN)
            yield from d.key(pygame.K_ESCAPE)  # cancelled
            if not rebound:
                rebound = True
                yield from rebind_and_restore(d, row)
        yield from d.key(pygame.K_DOWN)
    if screen.index != 0:
        raise TourError(f"options: Down after the last row went to row {screen.index}, not back to the first")
    yield from d.key(pygame.K_F3)  # the frame-time overlay, over the options
    yield from d.key(pygame.K_F3)
    changed = [k for k, v in dataclasses.asdict(d.app.settings).items() if before[k] != v]
    d.record.notes["options_rows"] = len(screen.rows)
    d.record.notes["options_not_restored"] = changed
    yield from d.key(pygame.K_ESCAPE)
    yield from d.expect("TitleScreen")
    yield from d.key(pygame.K_ESCAPE)


def change_and_back(d: Driver, mod: int) -> Steps:
    """Change the highlighted row with Right and back with Left, or Left then Right where Right would stop at
    the row's top (a number row's bounds: Shift moves ten steps)."""
    row, settings = d.top.row, d.app.settings
    first, second = pygame.K_RIGHT, pygame.K_LEFT
    if hasattr(row, "high"):
        step = row.step * (10 if mod else 1)
        value = getattr(settings, row.attr)
        if value + step > row.high:
            if value - step < row.low:
                return  # no whole step fits either way
            first, second = second, first
    yield from d.key(first, mod)
    yield from d.key(second, mod)


def rebind_and_restore(d: Driver, row: Any) -> Steps:
    """Bind another key to a binding row's panel, then its old key back."""
    from game.config import key_bindings

    keys = key_bindings(d.app.settings).keys
    old = sorted(k for k, v in keys.items() if v == (row.player, row.panel))
    spare = next(k for k in (pygame.K_q, pygame.K_z, pygame.K_F7) if k not in keys)
    yield from d.key(pygame.K_RETURN)
    yield from d.key(spare)
    if key_bindings(d.app.settings).lookup(spare) != (row.player, row.panel):
        raise TourError(f"options: pressing a key did not bind it to {row.label}")
    if old:
        yield from d.key(pygame.K_RETURN)
        yield from d.key(old[0])


def bind_pad(d: Driver, learn: bool) -> Steps:
    """Open the pad binding; plug in the tour's virtual pad and step on its four panels (then Enter skips start
    and back), or leave with Escape. The bindings are put back as they were: the tour leaves no trace."""
    from game.bench.input_stamps import PAD_INSTANCE

    before = dict(d.app.settings.bindings)
    yield from d.key(pygame.K_RETURN)
    yield from d.expect("PadBindingScreen")
    if not learn:
        yield from d.key(pygame.K_ESCAPE)
        return
    if not d.app.services.pads.pads:
        d.post(pygame.JOYDEVICEADDED, device_index=0)
        yield from d.frames(2)
    d.snap("pad-binding-start")
    for button in (3, 1, 0, 2):
        d.post(pygame.JOYBUTTONDOWN, instance_id=PAD_INSTANCE, joy=0, button=button)
        yield from d.frames(1)
        d.post(pygame.JOYBUTTONUP, instance_id=PAD_INSTANCE, joy=0, button=button)
        yield from d.frames(1)
    d.snap("pad-binding-learned")
    yield from d.key(pygame.K_RETURN)
    if d.top_name == "PadBindingScreen":
        raise TourError("pad binding: Enter after the four panels did not finish")
    d.record.notes["pad_binding"] = {k: v for k, v in d.app.settings.bindings.items()}
    d.app.settings.bindings = before


def calibrate(d: Driver) -> Steps:
    """Tap a panel key on the calibration's beats; Enter takes the proposal (Escape where there is none)."""
    from game.config import key_bindings

    yield from d.expect("CalibrationScreen")
    screen = d.top
    key = next(k for k, v in key_bindings(d.app.settings).keys.items() if v[0] == 0)
    d.fast(CALIBRATION_STEP_S)
    for beat in screen.track.beats()[:CALIBRATION_TAPS]:
        while screen.clock.now() + d.clock.dt < beat - 1e-9:  # the tap is read in the frame at the beat
            yield
        yield from d.key(key)
    d.fast(None)
    d.record.notes["calibration"] = {"taps": len(screen.taps), "accepted": screen.proposal.accepted,
                                     "reason": screen.proposal.reason}
    yield from d.key(pygame.K_RETURN if screen.proposal.accepted else pygame.K_ESCAPE)


# ---- song select, its prompts and the options from there -------------------------------------------------

def song_select_leg(d: Driver, args: argparse.Namespace) -> Steps:
    """Title -> song select: its preview, search, sorts and pack jump, the whole wheel, every chart and stage
    choice of every song and the opening of its play, the best-score replay key, the options and the autochart
    prompt -> title -> quit."""
    d.fast(None)
    yield from d.expect("TitleScreen")
    yield from d.key(pygame.K_RETURN)
    yield from d.expect("SongSelectScreen")
    screen = d.top
    yield from wheel_states(d, screen)
    songs = screen.songs
    for i, song in enumerate(songs):
        if screen.index != i:
            raise TourError(f"song select: expected song {i}, the wheel is on {screen.index}")
        d.snap(f"song{i:03d}")
        for key in [pygame.K_RIGHT] * len(song.charts) + [pygame.K_LEFT] * len(song.charts):
            yield from d.key(key)
        yield from d.key(pygame.K_TAB)
        yield from d.key(pygame.K_TAB, pygame.KMOD_SHIFT)
        yield from d.key(pygame.K_RETURN)  # each song's play opens (its music, stage and dancer), then quits
        yield from d.expect("GameplayScreen")
        yield from d.frames(2)
        yield from d.hold(pygame.K_ESCAPE, QUIT_HOLD_S)
        yield from d.expect("SongSelectScreen")
        yield from d.key(pygame.K_DOWN)
    if songs and screen.index != 0:
        raise TourError(f"song select: Down after the last song went to {screen.index}, not the first")
    d.record.notes["songs_in_wheel"] = len(songs)
    yield from d.key(pygame.K_UP)
    yield from d.key(pygame.K_DOWN)
    yield from d.key(pygame.K_r, pygame.KMOD_CTRL, frames=2)  # the best score's replay, or a message: none
    if d.top_name == "GameplayScreen":
        yield from d.frames(5)
        yield from d.hold(pygame.K_ESCAPE, QUIT_HOLD_S)
        yield from d.expect("SongSelectScreen")
    yield from d.key(pygame.K_o, pygame.KMOD_CTRL)
    yield from d.expect("OptionsScreen")
    yield from d.key(pygame.K_ESCAPE)
    yield from d.expect("SongSelectScreen")
    yield from autochart_prompt(d, screen.autochart_out)
    yield from d.key(pygame.K_ESCAPE)
    yield from d.expect("TitleScreen")
    yield from d.key(pygame.K_ESCAPE)


def wheel_states(d: Driver, screen: Any) -> Steps:
    """Song select's own states, each snapped: the preview playing, a search typed (and one that finds nothing,
    cleared by Escape), every sort (F2) and a pack jump; the wheel is left as it was found (first song, by pack)."""
    from game.audio.preview import PREVIEW_DELAY_S
    from game.screens.song_wheel import SORTS

    first = screen.song
    yield from d.frames(int((PREVIEW_DELAY_S + 1.0) / d.clock.dt) + 1)
    d.record.notes["preview"] = {"audible": screen.preview.audible, "playing": screen.preview.playing}
    d.snap("preview")
    if first is None:
        return
    word = next((part for part in first.title.split() if part.isalnum()), first.title.strip()[:3] or "a")[:12]
    yield from d.text(word.lower())
    yield from d.frames(2)
    d.record.notes["search"] = {"query": screen.query, "shown": len(screen.songs), "of": len(screen.all_songs)}
    if screen.query != word.lower() or first not in screen.songs:
        raise TourError(f"song select: typing {word.lower()!r} searched {screen.query!r}, showing "
                        f"{len(screen.songs)} songs without the one it came from")
    d.snap("search")
    yield from d.text(" zzqx")
    yield from d.frames(1)
    d.snap("search-none")
    yield from d.key(pygame.K_ESCAPE)
    if screen.query or d.top is not screen:
        raise TourError(f"song select: Escape left the search {screen.query!r} (on the {d.top_name})")
    sorts = []
    for _ in SORTS:
        yield from d.key(pygame.K_F2, frames=2)
        sorts.append(screen.sort)
        d.snap(f"sort-{screen.sort}")
        if screen.song is not first:
            raise TourError(f"song select: sorting by {screen.sort} lost the highlighted song")
    d.record.notes["sorts"] = sorts
    yield from d.key(pygame.K_PAGEDOWN, frames=2)
    d.record.notes["packs"] = list(screen.wheel.labels)
    d.snap("pack-jump")
    while screen.index != 0:
        yield from d.key(pygame.K_UP)


def autochart_prompt(d: Driver, out_dir: Any) -> Steps:
    """The autochart prompt: hostile text typed and erased, a missing file and a folder tried, then back."""
    yield from d.key(pygame.K_a, pygame.KMOD_CTRL)
    yield from d.expect("AutochartPromptScreen")
    prompt = d.top
    yield from d.frames(1)
    for text in TYPED:
        yield from d.text(text)
    d.snap("typed")
    yield from d.key(pygame.K_BACKSPACE)
    yield from d.key(pygame.K_BACKSPACE, pygame.KMOD_CTRL)
    for path in (f"{d.record.out}/no such file {TYPED[0]}.ogg", str(d.record.out)):
        yield from d.text(path)
        yield from d.key(pygame.K_RETURN)
        for _ in range(1200):  # the job fails in its thread (decoding a missing file)
            if prompt.job is None:
                break
            yield
        if prompt.job is not None:
            raise TourError("autochart prompt: the job on a missing file did not end")
        if not prompt.message:
            raise TourError(f"autochart prompt: {path!r} gave no message")
        d.snap("message")
        yield from d.key(pygame.K_BACKSPACE, pygame.KMOD_CTRL)
    yield from d.key(pygame.K_ESCAPE)
    yield from d.expect("SongSelectScreen")


# ---- gameplay, results and replays -----------------------------------------------------------------------

def play(d: Driver, seconds: float) -> Steps:
    """Press every player's keys as autoplay would, at frame times, until ``seconds`` after the first note."""
    from game.config import key_bindings
    from game.input.autoplay import AutoplaySource

    yield from d.expect("GameplayScreen")
    screen = d.top
    first = min((float(c.notes.time[0]) for c in screen.setup.charts if len(c.notes)), default=0.0)
    keymap = {v: k for k, v in sorted(key_bindings(d.app.settings).keys.items(), reverse=True)}
    sources = [AutoplaySource(chart.notes, players=(p,)) for p, chart in enumerate(screen.setup.charts)]
    clock = screen.setup.clock
    d.fast(FAST_STEP_S / 4)  # the lead-in before the first note, quickly
    while d.top is screen and clock.now() + d.clock.dt < first - 1.0:
        yield
    d.fast(None)
    end = max(clock.now(), first) + seconds  # from the first note on
    while d.top is screen and clock.now() < end:
        upcoming = clock.now() + d.clock.dt  # what autoplay does up to the next frame is read in it
        events = sorted((e for s in sources for e in s.poll(upcoming)), key=lambda e: e.t)
        for event in events:
            key = keymap.get((event.player, event.panel))
            if key is not None:
                (d.down if event.pressed else d.up)(key)
        yield


def fast_forward(d: Driver, target: str, limit: int = 2000) -> Steps:
    """Run the clock fast until screen ``target`` comes (the end of a play)."""
    d.fast(FAST_STEP_S)
    try:
        yield from d.expect(target, limit)
    finally:
        d.fast(None)


def to_song_select(d: Driver) -> Steps:
    """Title -> song select, at the normal rate; TourError if it has no song to play."""
    d.fast(None)
    yield from d.expect("TitleScreen")
    yield from d.key(pygame.K_RETURN)
    yield from d.expect("SongSelectScreen")
    if not d.top.songs:
        raise TourError("song select has no songs to play")


def play_leg(d: Driver, args: argparse.Namespace) -> Steps:
    """Title -> song select -> a play quit by holding Escape -> a play given up by holding Enter, to its failed
    results -> two players on the longest title, each on their own chart, to the results -> the replay watched
    from the results -> the best replay from song select -> title -> quit."""
    yield from to_song_select(d)
    select = d.top
    yield from d.key(pygame.K_RETURN)
    yield from d.expect("GameplayScreen")
    yield from d.frames(3)
    d.snap("ready")
    yield from play(d, args.play_s)
    yield from d.key(pygame.K_F3)  # the overlay with the stage's passes, and a screenshot of it
    yield from d.key(pygame.K_F12)
    yield from d.key(pygame.K_F3)
    yield from d.hold(pygame.K_ESCAPE, QUIT_HOLD_S, snap="quit-hold")  # quit the play
    yield from d.expect("SongSelectScreen")
    yield from d.key(pygame.K_RETURN)
    yield from play(d, args.play_s / 2)
    yield from d.hold(pygame.K_RETURN, GIVE_UP_HOLD_S, snap="give-up-hold")  # give it up: failed
    yield from d.expect("ResultsScreen")
    yield from d.frames(2)
    d.record.notes["given_up"] = [r["failed"] for r in d.top.reports]
    d.snap("given-up")
    yield from d.key(pygame.K_RETURN)
    yield from d.expect("SongSelectScreen")
    yield from d.key(pygame.K_KP_ENTER)  # two players
    longest = max(range(len(select.songs)), key=lambda i: (len(select.songs[i].title), -i))
    while select.index != longest:
        yield from d.key(pygame.K_DOWN)
    yield from d.key(pygame.K_KP6)  # player 2 on the next chart
    d.snap("two-charts")
    yield from d.key(pygame.K_RETURN)
    yield from play(d, args.play_s)
    if d.top_name == "GameplayScreen":
        d.record.notes["players"] = d.top.session.players
        d.record.notes["two_charts"] = [c.difficulty for c in d.top.setup.charts]
    yield from fast_forward(d, "ResultsScreen")
    yield from d.frames(2)
    results = d.top
    d.record.notes["results"] = [{"grade": r["grade"], "failed": r["failed"], "judgments": r["judgments"]}
                                 for r in results.reports]
    d.record.notes["ranks"] = list(results.ranks)
    yield from d.key(pygame.K_r, frames=2)  # watch the replay just kept (a message if it cannot be read)
    d.record.notes["replay_watched"] = d.top_name == "GameplayScreen"
    if d.top_name == "GameplayScreen":
        yield from d.frames(int(args.play_s / d.clock.dt / 2) + 1)
        yield from fast_forward(d, "ResultsScreen")
    yield from d.key(pygame.K_RETURN)
    yield from d.expect("SongSelectScreen")
    yield from d.key(pygame.K_r, pygame.KMOD_CTRL, frames=2)  # the best score's replay from song select
    if d.top_name == "GameplayScreen":
        yield from d.frames(10)
        yield from d.hold(pygame.K_ESCAPE, QUIT_HOLD_S)
        yield from d.expect("SongSelectScreen")
    yield from d.key(pygame.K_KP_ENTER)  # back to one player
    yield from d.key(pygame.K_ESCAPE)
    yield from d.expect("TitleScreen")
    yield from d.key(pygame.K_ESCAPE)


def stages_leg(d: Driver, args: argparse.Namespace) -> Steps:
    """Title -> song select -> the first song played on every stage, one player then two (a PNG of each, in
    play), each quit by holding Escape -> title -> quit."""
    yield from to_song_select(d)
    select = d.top
    song = select.songs[select.index]
    played = []
    for name in select.stages.names():
        for _ in range(len(select.stages.names()) + 2):
            if select.stage_for(song) == name:
                break
            yield from d.key(pygame.K_TAB)
        if select.stage_for(song) != name:
            raise TourError(f"song select: Tab never reached the stage {name!r}")
        for players in (1, 2):
            if (players == 2) != select.two_players:
                yield from d.key(pygame.K_KP_ENTER)
            yield from d.key(pygame.K_RETURN)
            yield from play(d, 1.5)
            d.snap(f"{name}-{players}p")
            if d.top_name == "GameplayScreen":
                played.append({"stage": name, "players": players, "drawn": d.top.stage_info is not None})
            yield from d.hold(pygame.K_ESCAPE, QUIT_HOLD_S)
            yield from d.expect("SongSelectScreen")
    if select.two_players:
        yield from d.key(pygame.K_KP_ENTER)
    d.record.notes["stages_played"] = played
    yield from d.key(pygame.K_ESCAPE)
    yield from d.expect("TitleScreen")
    yield from d.key(pygame.K_ESCAPE)


LEGS: tuple[tuple[str, Callable[[Driver, argparse.Namespace], Steps]], ...] = (
    ("options", options_leg), ("songs", song_select_leg), ("play", play_leg), ("stages", stages_leg))
