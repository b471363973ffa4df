"""High scores: the best plays of each chart, kept in the user data folder with the replay of each.

``<data>/scores.json`` holds one table per chart, keyed by the song folder, the chart's difficulty and
description and a hash of its notes (an edited chart starts a new table). Each entry names its replay file
in ``<data>/replays/``; ``demo --replay`` plays it back. Every write is atomic. A scores file that cannot be
read is renamed ``scores.json.corrupt-<timestamp>`` (never deleted), one warning names it, and the book
starts empty. Pure data: no GL, no pygame.
"""

from __future__ import annotations

import hashlib
import re
from collections.abc import Iterable, Mapping
from dataclasses import asdict, dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from game.atomic import clean_stale_temps, write_text_atomic
from game.chart.song import Chart, Song
from game.input.events import PanelEvent
from game.input.replay import ReplayHeader, ReplayRecorder
from game.names import printable
from game.numeric import NumberError, bounded_int, finite_float
from game.services import UserDirs
from game.strict_json import dumps_exact, loads_finite
from game.userfile import read_user_text

__all__ = ["ScoreBook", "ScoreEntry", "chart_key", "notes_hash", "SCORES_FILE", "REPLAY_DIR", "TOP_N"]

FORMAT = "cam2dance-scores"
VERSION = 1
SCORES_FILE = "scores.json"
REPLAY_DIR = "replays"
TOP_N = 10
MAX_COUNT = 10**9  # no chart has more judgments or combo than this
_REPLAY_NAME = re.compile(r"^[A-Za-z0-9_.-]+\.jsonl$")


class _Corrupt(Exception):
    """Internal: the scores file does not hold what this module writes."""


@dataclass(frozen=True)
class ScoreEntry:
    """One saved play: its grade, percent, judgment counts, best combo, date and replay file name."""

    grade: str
    percent: float
    judgments: dict[str, int]
    max_combo: int
    date: str  # ISO 8601, UTC
    replay: str  # file name inside <data>/replays/

    @staticmethod
    def from_json(obj: Any) -> ScoreEntry:
        """Parse and check one entry (raises _Corrupt); its text is made printable (it is only shown)."""
        if not isinstance(obj, dict) or set(obj) != set(ScoreEntry.__dataclass_fields__):
            raise _Corrupt(f"an entry must have exactly the keys {sorted(ScoreEntry.__dataclass_fields__)}")
        judgments = obj["judgments"]
        try:
            percent = finite_float(obj["percent"], 0.0, 100.0)
        except NumberError as exc:
            raise _Corrupt(f"percent {exc}") from None
        try:
            combo = bounded_int(obj["max_combo"], 0, MAX_COUNT)
        except NumberError as exc:
            raise _Corrupt(f"max_combo {exc}") from None
        if not isinstance(judgments, dict) or not all(isinstance(k, str) for k in judgments):
            raise _Corrupt("judgments must map names to counts")
        try:
            counts = {printable(k): bounded_int(v, 0, MAX_COUNT) for k, v in judgments.items()}
        except NumberError as exc:
            raise _Corrupt(f"a judgment count {exc}") from None
        if not isinstance(obj["grade"], str) or not isinstance(obj["date"], str):
            raise _Corrupt("grade and date must be strings")
        try:
            datetime.fromisoformat(obj["date"])
        except ValueError:
            raise _Corrupt(f"date {obj['date']!r:.60} is not an ISO date") from None
        if not isinstance(obj["replay"], str) or not _REPLAY_NAME.match(obj["replay"]):
            raise _Corrupt(f"replay {obj['replay']!r:.60} is not a plain replay file name")
        return ScoreEntry(printable(obj["grade"]), percent, counts, combo, obj["date"], obj["replay"])


def _key_hash(key: str) -> str:
    """12 hex digits naming a chart's replays (of the key's real bytes: a folder name need not be UTF-8)."""
    return hashlib.sha1(key.encode("utf-8", "surrogatepass")).hexdigest()[:12]


def notes_hash(chart: Chart) -> str:
    """Hex SHA-1 of a chart's notes (times, beats, panels, kinds): it changes whenever the steps change."""
    return chart.digest


def chart_key(song: Song, chart: Chart) -> str:
    """``"<pack>/<song folder>|<difficulty>|<description>|<notes hash>"``: the table a play goes to."""
    return f"{song.folder.parent.name}/{song.folder.name}|{chart.difficulty}|{chart.description}|" \
           f"{notes_hash(chart)[:16]}"


class ScoreBook:
    """The score tables of every chart, loaded from and saved to one user data folder."""

    def __init__(self, data_dir: Path, tables: dict[str, list[ScoreEntry]] | None = None,
                 top_n: int = TOP_N) -> None:
        self.data_dir = Path(data_dir)
        self.tables: dict[str, list[ScoreEntry]] = tables or {}
        self.top_n = top_n
        self.warnings: list[str] = []  # one line per problem met (corrupt file, failed save)
        self.read_only = False  # set when the file exists but could not be read: it must not be replaced
        self._keys: dict[int, tuple[Chart, str]] = {}  # id(chart) -> (chart, key): the notes hashed once

    @property
    def path(self) -> Path:
        return self.data_dir / SCORES_FILE

    @staticmethod
    def load(dirs: UserDirs, top_n: int = TOP_N) -> ScoreBook:
        """The saved scores; a missing file is an empty book, a corrupt one is set aside with a warning.

        Temporary files left by saves that were killed (in the data and replay folders) are removed.
        """
        book = ScoreBook(dirs.data, top_n=top_n)
        clean_stale_temps(dirs.data)
        clean_stale_temps(dirs.data / REPLAY_DIR)
        try:
            text = read_user_text(book.path)  # a FIFO or a device there is refused, never blocks
        except (FileNotFoundError, NotADirectoryError):
            return book
        except OSError as exc:  # unreadable but maybe fine: never overwrite it this session
            book.read_only = True
            book.warnings.append(f"{printable(book.path)}: cannot read scores ({exc.strerror or exc}); "
                                 f"scores of this session will not be saved")
            return book
        except UnicodeDecodeError as exc:
            return book._set_aside(f"not UTF-8 text ({exc})")
        try:
            book.tables = _parse(text)
        except _Corrupt as exc:
            return book._set_aside(str(exc))
        return book

    def key(self, song: Song, chart: Chart) -> str:
        """:func:`chart_key`, remembered per chart (the chart is kept with it, so its id is never reused)."""
        known = self._keys.get(id(chart))
        if known is None or known[0] is not chart:
            known = self._keys[id(chart)] = (chart, chart_key(song, chart))
        return known[1]

    def top(self, song: Song, chart: Chart) -> list[ScoreEntry]:
        """The chart's table, best first."""
        return list(self.tables.get(self.key(song, chart), []))

    def last_played(self) -> dict[str, datetime]:
        """``"<pack>/<song folder>"`` -> the time of its latest play the book keeps (any chart; a date without a
        zone is read as UTC). A folder name holding ``|`` is cut there (the key's separator)."""
        latest: dict[str, datetime] = {}
        for key, table in self.tables.items():
            song = key.split("|", 1)[0]
            for entry in table:
                at = datetime.fromisoformat(entry.date)  # checked when the book was read
                at = at if at.tzinfo is not None else at.replace(tzinfo=UTC)
                if song not in latest or at > latest[song]:
                    latest[song] = at
        return latest

    def replay_path(self, entry: ScoreEntry) -> Path:
        """Where the entry's replay file lives (for ``demo --replay``)."""
        return self.data_dir / REPLAY_DIR / entry.replay

    def add(self, song: Song, chart: Chart, report: Mapping[str, Any],
            replay_events: Iterable[PanelEvent], played: Mapping[str, Any] | None = None) -> int | None:
        """Enter a play (a PlaySession report); its 1-based rank, or None when it misses the table.

        ``played`` (judge preset and scale) goes into the replay's header, so watching it judges alike.

        A play that makes the table has its replay written first, then the table; replays of entries that
        drop out are removed. A failed save is a warning (the score stays in memory), never an exception.
        """
        key = self.key(song, chart)
        now = datetime.now(UTC)
        entry = ScoreEntry(
            grade=str(report["grade"]),
            percent=float(report["score_percent"]),
            judgments={str(k): int(v) for k, v in report["judgments"].items()},
            max_combo=int(report["max_combo"]),
            date=now.isoformat(timespec="microseconds"),
            replay=f"{_key_hash(key)}-{now.strftime('%Y%m%dT%H%M%S%f')}.jsonl",
        )
        table = self.tables.get(key, [])
        # Best percent first; an equal score ranks below the older one (the earlier player keeps the place).
        rank = next((i for i, e in enumerate(table) if entry.percent > e.percent), len(table))
        if rank >= self.top_n:
            return None
        new_table = table[:rank] + [entry] + table[rank:]
        dropped, new_table = new_table[self.top_n:], new_table[:self.top_n]
        self.tables[key] = new_table
        if self.read_only:
            return rank + 1
        try:
            (self.data_dir / REPLAY_DIR).mkdir(parents=True, exist_ok=True)
            recorder = ReplayRecorder(ReplayHeader.for_chart(song, chart, dict(played or {})))
            recorder.extend(replay_events)
            recorder.save(self.replay_path(entry))
            self.save()
        except OSError as exc:
            self.warnings.append(f"{printable(self.path)}: cannot save the score ({exc.strerror or exc}); "
                                 f"it is kept for this session only")
            return rank + 1
        for old in dropped:
            self.replay_path(old).unlink(missing_ok=True)
        return rank + 1

    def save(self) -> None:
        """Write every table atomically (raises OSError when the folder cannot be written)."""
        self.data_dir.mkdir(parents=True, exist_ok=True)
        document = {"format": FORMAT, "version": VERSION,
                    "charts": {key: [asdict(e) for e in table] for key, table in sorted(self.tables.items())}}
        write_text_atomic(self.path, dumps_exact(document, indent=1) + "\n")

    def _set_aside(self, problem: str) -> ScoreBook:
        """Rename the unreadable file out of the way (never delete it) and warn once."""
        stamp = datetime.now(UTC).strftime("%Y%m%dT%H%M%S%f")
        aside = self.path.with_name(f"{SCORES_FILE}.corrupt-{stamp}")
        try:
            self.path.rename(aside)
            kept = f"kept as {aside.name}"
        except OSError as exc:
            kept = f"could not be renamed ({exc.strerror or exc}), left in place"
        self.warnings.append(f"{printable(self.path)}: scores file is corrupt ({problem}); {kept}; "
                             f"starting an empty table")
        return self


def _parse(text: str) -> dict[str, list[ScoreEntry]]:
    """The tables of a scores file (raises _Corrupt with the reason)."""
    try:
        document = loads_finite(text)
    except (ValueError, RecursionError) as exc:
        raise _Corrupt(f"bad JSON: {exc}") from None
    if not isinstance(document, dict) or document.get("format") != FORMAT:
        raise _Corrupt(f"not a {FORMAT} file")
    version = document.get("version")
    try:
        bounded_int(version, VERSION, VERSION)
    except NumberError:
        raise _Corrupt(f"unsupported version {version!r:.40}") from None
    charts = document.get("charts")
    if not isinstance(charts, dict):
        raise _Corrupt("'charts' must be an object")
    tables = {}
    for key, entries in charts.items():
        if not isinstance(entries, list):
            raise _Corrupt(f"chart {key!r:.60}: its table must be a list")
        tables[key] = sorted((ScoreEntry.from_json(e) for e in entries), key=lambda e: -e.percent)
    return tables

