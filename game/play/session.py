"""A play session: one judge and one score keeper per player, fed by panel events.

Outside ``game.play`` the session is read through ``snapshot(t)`` (the views), ``live`` and ``report``;
only this package touches a judge or a score keeper.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any, NamedTuple

from game.chart.notes import NoteTrack
from game.input.events import PanelEvent
from game.play.judge import Judge, JudgmentEvent
from game.play.presets import JudgePreset
from game.play.scoring import ScoreKeeper, ScoringRules
from game.play.snapshot import PlayerSnapshot, PlaySnapshot, read_only, read_only_track
from game.play.windows import Judgment, TimingWindows

# The judgment counts of a report, in report order, named as StepMania names them (TapNoteScore and
# HoldNoteScore): W1..W5 and Miss per note in "judgments" and per row in "row_judgments"; holds and mines
# are per hold and per mine in both.
REPORT_NAMES = (
    (Judgment.W1, "W1"),
    (Judgment.W2, "W2"),
    (Judgment.W3, "W3"),
    (Judgment.W4, "W4"),
    (Judgment.W5, "W5"),
    (Judgment.MISS, "Miss"),
    (Judgment.HOLD_OK, "Held"),
    (Judgment.HOLD_NG, "LetGo"),
    (Judgment.HOLD_MISSED, "MissedHold"),
    (Judgment.MINE_HIT, "HitMine"),
)


class LiveState(NamedTuple):
    """What the HUD shows for one player right now."""

    combo: int
    life: float
    score_percent: float
    last_judgment: Judgment | None
    last_judgment_t: float | None
    failed: bool


class PlaySession:
    """Judges and scores one chart for one or two players.

    ``notes`` is one track both players play, or one track per player. Events for a
    player the session does not have are ignored (a binding table may map keys for
    a second player nobody joined).
    """

    def __init__(
        self,
        notes: NoteTrack | Sequence[NoteTrack],
        windows: TimingWindows,
        players: int = 1,
        fail_enabled: bool = True,
        scoring: ScoringRules | None = None,
        vanish_worst: Judgment = Judgment.W3,
        mines_on_press: bool = True,
        preset: str | None = None,
    ) -> None:
        if players not in (1, 2):
            raise ValueError(f"a play session has 1 or 2 players, got {players}")
        tracks = [notes] * players if isinstance(notes, NoteTrack) else list(notes)
        if len(tracks) != players:
            raise ValueError(f"{players} player(s) need {players} note track(s), got {len(tracks)}")
        self.players = players
        self.preset = preset  # the judging preset's name, for the reports (None: rules given by hand)
        self.windows = windows
        self.judges = tuple(Judge(track, windows, vanish_worst, mines_on_press) for track in tracks)
        self.keepers = tuple(ScoreKeeper(track, scoring, fail_enabled) for track in tracks)
        # Read-only views of each judge's per-note state, made once and shared by every snapshot.
        self._views = tuple((read_only_track(j.notes), read_only(j.judgment), read_only(j.vanished),
                             read_only(j.hold_result)) for j in self.judges)

    @classmethod
    def for_preset(cls, notes: NoteTrack | Sequence[NoteTrack], preset: JudgePreset, judge_scale: float = 1.0,
                   players: int = 1, fail_enabled: bool = True) -> PlaySession:
        """A session judged, scored, graded and with life as the judging ``preset`` says."""
        return cls(notes, preset.windows(judge_scale), players, fail_enabled, preset.scoring, preset.vanish_worst,
                   preset.mines_on_press, preset.name)

    @property
    def last_deadline(self) -> float | None:
        """The latest instant at which anything can still be judged, over the players with notes (None when
        no player has any)."""
        return max((j.last_deadline for j in self.judges if len(j.notes)), default=None)

    def feed(self, events: Iterable[PanelEvent]) -> list[tuple[int, JudgmentEvent]]:
        """Judge a batch of events (sorted by time first); return (player, judgment) pairs."""
        out: list[tuple[int, JudgmentEvent]] = []
        for event in sorted(events, key=lambda e: e.t):
            if 0 <= event.player < self.players:
                self._score(event.player, self.judges[event.player].process(event), out)
        return out

    def advance(self, now: float) -> list[tuple[int, JudgmentEvent]]:
        """Settle what time has decided before ``now``; return the new (player, judgment) pairs."""
        out: list[tuple[int, JudgmentEvent]] = []
        for player, judge in enumerate(self.judges):
            self._score(player, judge.advance(now), out)
        return out

    def finished(self, now: float) -> bool:
        """True when every player has failed or has nothing left to judge at ``now``.

        Reports are complete once ``advance(now)`` has run for such a ``now``.
        """
        return all(k.failed or j.done(now) for j, k in zip(self.judges, self.keepers, strict=True))

    def live(self, player: int) -> LiveState:
        """The HUD's view of ``player``."""
        k = self.keepers[player]
        last = k.last
        return LiveState(
            k.combo.count,
            k.life.value,
            k.percent,
            None if last is None else last.judgment,
            None if last is None else last.t,
            k.failed,
        )

    def snapshot(self, t: float) -> PlaySnapshot:
        """What the views show at song time ``t`` (after ``advance(t)``): see ``game.play.snapshot``."""
        players = []
        for judge, keeper, (notes, judgment, hidden, outcome) in zip(self.judges, self.keepers, self._views,
                                                                     strict=True):
            last = keeper.last
            players.append(PlayerSnapshot(
                notes, judgment, hidden, outcome, tuple(judge.active_holds(t)), judge.panels_down,
                keeper.life.value, keeper.combo.count, keeper.percent,
                None if last is None else last.judgment, None if last is None else last.t,
                None if last is None else last.offset, keeper.failed))
        return PlaySnapshot(t, tuple(players))

    def give_up(self) -> None:
        """Every player gives the song up (StepMania's held Start): failed from here, as at empty life."""
        for keeper in self.keepers:
            keeper.life.failed = True

    def report(self, player: int) -> dict[str, Any]:
        """The results of ``player`` as plain data (for the results screen and saved scores)."""
        k = self.keepers[player]
        timing = k.timing()
        return {
            "preset": self.preset,
            "judgments": {name: k.counts[j] for j, name in REPORT_NAMES},
            "row_judgments": {name: k.rows[j] for j, name in REPORT_NAMES},
            "dance_points": {"actual": k.points, "possible": k.possible},
            "score_percent": k.percent,
            "grade_percent": round(k.grade_percent, 6),
            "grade": k.grade(),
            "max_combo": k.combo.best,
            "failed": k.failed,
            "timing_error_ms": {"mean": timing.mean_ms, "std": timing.std_ms, "max_abs": timing.max_abs_ms},
            "offsets_ms": [round(o * 1000.0, 3) for o in k.offsets],  # every timed hit, + = late, in order
        }

    def _score(self, player: int, events: list[JudgmentEvent], out: list[tuple[int, JudgmentEvent]]) -> None:
        keeper = self.keepers[player]
        for ev in events:
            keeper.apply(ev)
            out.append((player, ev))
