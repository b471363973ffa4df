"""Replays: panel events saved as JSON lines, loaded back and played as an input source.

File format (UTF-8, one JSON object a line, ``\\n`` line ends)::

    {"format": "cam2dance-replay", "version": 1, "song": "...", "chart": {"difficulty": "Hard", "meter": 9},
     "simfile_sha1": "...", "created": "2024-05-01T12:00:00+00:00", "settings": {...}}
    {"p":0,"panel":1,"down":true,"t":12.3456789}
    ...

Event times are written with Python's shortest round-trip float repr, so a
loaded replay reproduces the recorded times bit for bit. Events are in
non-decreasing time order.
"""

from __future__ import annotations

import bisect
import hashlib
import json
import math
import os
from collections.abc import Iterable
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from game.atomic import write_text_atomic
from game.chart.notes import PANELS
from game.chart.song import Chart, Song
from game.input.events import InputSource, PanelEvent
from game.names import printable
from game.numeric import NumberError, bounded_int, finite_float
from game.strict_json import dumps_exact, loads_finite
from game.userfile import read_user_bytes

FORMAT = "cam2dance-replay"
VERSION = 1
PLAYERS = 2
MAX_METER = 10**6  # a chart's meter is a difficulty rating: far below this


class ReplayError(Exception):
    """A replay file that cannot be read; the message names the file, the line and the problem."""


@dataclass(frozen=True)
class ReplayHeader:
    """What a replay was recorded against: the song, the chart, the simfile's hash and the play settings."""

    song: str
    difficulty: str
    meter: int
    simfile_sha1: str
    created: str  # ISO 8601 date and time
    settings: dict[str, Any] = field(default_factory=dict)

    @staticmethod
    def for_chart(song: Song, chart: Chart, settings: dict[str, Any] | None = None) -> ReplayHeader:
        """A header for playing ``chart`` of ``song`` now, hashing the song's simfile."""
        return ReplayHeader(
            song=song.name,
            difficulty=chart.difficulty,
            meter=chart.meter,
            simfile_sha1=file_sha1(song.simfile_path),
            created=datetime.now(UTC).isoformat(timespec="seconds"),
            settings=dict(settings or {}),
        )

    def to_json(self) -> dict[str, Any]:
        """The header line's object."""
        return {
            "format": FORMAT,
            "version": VERSION,
            "song": self.song,
            "chart": {"difficulty": self.difficulty, "meter": self.meter},
            "simfile_sha1": self.simfile_sha1,
            "created": self.created,
            "settings": self.settings,
        }


@dataclass(frozen=True)
class Replay:
    """A loaded replay: its header and its events in time order."""

    header: ReplayHeader
    events: tuple[PanelEvent, ...]


def file_sha1(path: str | os.PathLike[str]) -> str:
    """Hex SHA-1 of a file's bytes (identifies the exact simfile a replay was played on)."""
    h = hashlib.sha1()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 16), b""):
            h.update(block)
    return h.hexdigest()


def mismatch(header: ReplayHeader, song: Song, chart: Chart) -> str | None:
    """How the song, chart or simfile a replay was recorded on differ from ``song``/``chart``, in one phrase
    (None when they are the same): a replay judged against other notes scores something else."""
    differences = []
    if header.song != song.name:
        differences.append(f"song {printable(header.song)!r:.60} (this is {song.display_name!r:.60})")
    if (header.difficulty, header.meter) != (chart.difficulty, chart.meter):
        differences.append(f"chart {printable(header.difficulty)!r:.30} {header.meter} "
                           f"(this is {chart.difficulty} {chart.meter})")
    try:
        sha1 = file_sha1(song.simfile_path)
    except OSError as exc:
        differences.append(f"a simfile that cannot be read now ({exc.strerror or exc})")
    else:
        if header.simfile_sha1 != sha1:
            differences.append(f"another version of {printable(song.simfile_path.name)} (its SHA-1 differs)")
    return "; ".join(differences) or None


class ReplayRecorder:
    """Collects panel events during a play and saves them as a replay file."""

    def __init__(self, header: ReplayHeader) -> None:
        self.header = header
        self._events: list[PanelEvent] = []

    def record(self, event: PanelEvent) -> None:
        """Add one event; rejects values that could not be loaded back."""
        if not (0 <= event.player < PLAYERS and 0 <= event.panel < PANELS and math.isfinite(event.t)):
            raise ValueError(f"cannot record {event!r}")
        self._events.append(event)

    def extend(self, events: Iterable[PanelEvent]) -> None:
        """Add several events."""
        for e in events:
            self.record(e)

    @property
    def events(self) -> list[PanelEvent]:
        """The recorded events in time order (stable: equal times keep their recording order)."""
        return sorted(self._events, key=lambda e: e.t)

    def replay(self) -> Replay:
        """What :func:`load_replay` would return for the saved file."""
        return Replay(self.header, tuple(self.events))

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the replay atomically (no half-written file even if the game dies mid-save)."""
        lines = [dumps_exact(self.header.to_json())]  # a song folder's name need not be UTF-8
        lines += [
            json.dumps({"p": e.player, "panel": e.panel, "down": bool(e.pressed), "t": float(e.t)},
                       separators=(",", ":"))
            for e in self.events
        ]
        write_text_atomic(path, "\n".join(lines) + "\n")


class RecordingSource:
    """Wraps an input source and records every event it yields."""

    def __init__(self, inner: InputSource, recorder: ReplayRecorder) -> None:
        self.inner = inner
        self.recorder = recorder

    def poll(self, now: float) -> list[PanelEvent]:
        """The inner source's events, recorded on the way through."""
        events = self.inner.poll(now)
        self.recorder.extend(events)
        return events


class ReplaySource:
    """Plays recorded events back as an InputSource."""

    def __init__(self, events: Iterable[PanelEvent]) -> None:
        self._events = sorted(events, key=lambda e: e.t)
        self._times = [e.t for e in self._events]
        self._next = 0

    def poll(self, now: float) -> list[PanelEvent]:
        """Every event with ``t <= now`` not returned before."""
        end = bisect.bisect_right(self._times, now, lo=self._next)
        out = self._events[self._next : end]
        self._next = end
        return out


def load_replay(path: str | os.PathLike[str]) -> Replay:
    """Read a replay file; raises :class:`ReplayError` ("<file>: line N: <problem>") if it is corrupt."""
    try:
        data = read_user_bytes(Path(path))  # a FIFO or a device is refused, never blocks
    except OSError as e:
        raise ReplayError(f"{path}: cannot read replay: {e.strerror or e}") from None
    lines = data.split(b"\n")
    ends_cleanly = data.endswith(b"\n")
    if ends_cleanly:
        lines.pop()  # the empty string after the final newline
    if not lines or not lines[0].strip():
        raise ReplayError(f"{path}: line 1: empty file, expected a replay header")

    def fail(n: int, problem: str) -> ReplayError:
        if n == len(lines) and not ends_cleanly:
            problem = f"truncated last line ({problem})"
        return ReplayError(f"{path}: line {n}: {problem}")

    def parse(n: int) -> Any:
        try:
            return loads_finite(lines[n - 1].decode("utf-8"))
        except UnicodeDecodeError:
            raise fail(n, "not UTF-8 text") from None
        except ValueError as e:
            raise fail(n, f"bad JSON: {e}") from None
        except RecursionError:
            raise fail(n, "bad JSON: nested too deeply") from None

    try:
        header = _parse_header(parse(1))
    except _Problem as e:
        raise fail(1, str(e)) from None
    events: list[PanelEvent] = []
    last_t = -math.inf
    for n in range(2, len(lines) + 1):
        if not lines[n - 1].strip():
            continue
        try:
            event = _parse_event(parse(n))
        except _Problem as e:
            raise fail(n, str(e)) from None
        if event.t < last_t:
            raise fail(n, f"time goes backwards ({event.t!r} after {last_t!r})")
        last_t = event.t
        events.append(event)
    return Replay(header, tuple(events))


class _Problem(Exception):
    """A field-level problem, turned into a ReplayError with the file and line."""


def _field(obj: dict[str, Any], key: str, kind: type | tuple[type, ...], what: str) -> Any:
    """``obj[key]``, checked to be of ``kind`` (bools are never accepted as numbers)."""
    if key not in obj:
        raise _Problem(f"missing field {what!r}")
    value = obj[key]
    if isinstance(value, bool) and bool not in (kind if isinstance(kind, tuple) else (kind,)):
        raise _Problem(f"field {what!r} must not be a boolean")
    if not isinstance(value, kind):
        raise _Problem(f"field {what!r} has the wrong type ({type(value).__name__})")
    return value


def _number(check: Any, value: Any, what: str, *bounds: Any) -> Any:
    """``check(value, *bounds)`` (a game.numeric validator), its NumberError a problem naming the field."""
    try:
        return check(value, *bounds)
    except NumberError as exc:
        raise _Problem(f"field {what!r} {exc}") from None


def _finite_numbers(tree: Any, what: str) -> None:
    """Every number inside ``tree`` (nested objects and lists) is finite as a float (no 309-digit integer)."""
    stack = [(tree, what)]
    while stack:
        node, where = stack.pop()
        if isinstance(node, dict):
            stack.extend((value, f"{where}.{printable(key):.40}") for key, value in node.items())
        elif isinstance(node, list):
            stack.extend((value, f"{where}[{i}]") for i, value in enumerate(node))
        elif isinstance(node, int | float) and not isinstance(node, bool):
            _number(finite_float, node, where)


def _parse_header(obj: Any) -> ReplayHeader:
    if not isinstance(obj, dict) or obj.get("format") != FORMAT:
        raise _Problem(f"not a {FORMAT} file (header line has no \"format\": \"{FORMAT}\")")
    version = obj.get("version")
    try:
        bounded_int(version, VERSION, VERSION)
    except NumberError:
        raise _Problem(f"unsupported replay version {version!r:.40} (this game reads version {VERSION})") from None
    chart = _field(obj, "chart", dict, "chart")
    created = _field(obj, "created", str, "created")
    try:
        datetime.fromisoformat(created)
    except ValueError:
        raise _Problem(f"field 'created' is not an ISO date: {created!r:.60}") from None
    settings = _field(obj, "settings", dict, "settings")
    _finite_numbers(settings, "settings")
    return ReplayHeader(
        song=_field(obj, "song", str, "song"),
        difficulty=_field(chart, "difficulty", str, "chart.difficulty"),
        meter=_number(bounded_int, _field(chart, "meter", int, "chart.meter"), "chart.meter", 0, MAX_METER),
        simfile_sha1=_field(obj, "simfile_sha1", str, "simfile_sha1"),
        created=created,
        settings=settings,
    )


def _parse_event(obj: Any) -> PanelEvent:
    if not isinstance(obj, dict):
        raise _Problem(f"expected an event object, got {type(obj).__name__}")
    player = _field(obj, "p", int, "p")
    panel = _field(obj, "panel", int, "panel")
    down = _field(obj, "down", bool, "down")
    t = _field(obj, "t", (int, float), "t")
    try:
        bounded_int(player, 0, PLAYERS - 1)
    except NumberError:
        raise _Problem(f"bad player {player!r:.40} (expected 0..{PLAYERS - 1})") from None
    try:
        bounded_int(panel, 0, PANELS - 1)
    except NumberError:
        raise _Problem(f"bad panel {panel!r:.40} (expected 0..{PANELS - 1})") from None
    try:
        t = finite_float(t)
    except NumberError as exc:
        raise _Problem(f"non-finite t: {exc}") from None
    return PanelEvent(player, panel, down, t)
