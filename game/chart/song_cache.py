"""The song cache: one sqlite file in the user's data folder holding what the song list needs of each song folder.

A row is one song folder (its path's bytes), the songs folder it was found under, the folder's mtime and its
data: the JSON text of the stamp of its files (what must be unchanged for the row to hold: see
``game.chart.library``) and of its record (the wheel's fields and each chart's counts, or why the song is
broken). The file records the schema and the loader's version: a cache written by another version is emptied and
filled again. Every write is one transaction (WAL journal), so a kill mid-write leaves the rows of the last
finished one. A file sqlite cannot read is renamed ``song_cache.sqlite3.corrupt-<time>`` (never deleted) and a
new cache is built, said in one line.
"""

from __future__ import annotations

import os
import sqlite3
import threading
from collections.abc import Iterable
from datetime import UTC, datetime
from pathlib import Path

from game.messages import cut
from game.names import printable

__all__ = ["CACHE_FILE", "SCHEMA", "CacheRow", "SongCache"]

CACHE_FILE = "song_cache.sqlite3"
SCHEMA = 2
_SIDE_FILES = ("-wal", "-shm", "-journal")
CacheRow = tuple[bytes, bytes, int, str]  # folder key, root key, folder mtime (ns), data JSON


class SongCache:
    """An open song cache; every method is safe from any one thread at a time (a lock serialises them)."""

    def __init__(self, path: Path, connection: sqlite3.Connection) -> None:
        self.path = path
        self._db = connection
        self._lock = threading.Lock()

    @staticmethod
    def open(path: Path, version: str, warnings: list[str]) -> SongCache | None:
        """The cache at ``path`` for loader ``version``; a damaged file is set aside and a new one made (one line
        in ``warnings``); None (with one line) when no cache can be used there (no folder, no permission, the
        file locked by another game)."""
        try:
            return SongCache(path, _connect(path, version))
        except OSError as exc:
            return _without(path, exc.strerror or str(exc), warnings)
        except sqlite3.Error as exc:
            if not _damaged(exc):
                return _without(path, _problem(exc), warnings)
            problem = _problem(exc)
        stamp = datetime.now(UTC).strftime("%Y%m%dT%H%M%S%f")
        aside = path.with_name(f"{path.name}.corrupt-{stamp}")  # kept, never deleted (as the scores and settings)
        try:
            os.replace(path, aside)
            for suffix in _SIDE_FILES:
                side = path.with_name(path.name + suffix)
                if side.exists():
                    os.replace(side, aside.with_name(aside.name + suffix))
            cache = SongCache(path, _connect(path, version))
        except (OSError, sqlite3.Error) as exc:
            return _without(path, f"{problem}; {_problem(exc)}", warnings)
        warnings.append(f"{printable(path)}: the song cache could not be read ({problem}); set aside as "
                        f"{printable(aside.name)}, built again")
        return cache

    def rows(self) -> dict[bytes, tuple[bytes, int, str]]:
        """Every row: folder key -> (root key, folder mtime, data)."""
        with self._lock:
            return {key: (root, mtime, data)
                    for key, root, mtime, data in self._db.execute("SELECT key, root, mtime, data FROM songs")}

    def put(self, rows: Iterable[CacheRow]) -> None:
        """Add or replace rows, in one transaction."""
        with self._lock, self._db:
            self._db.executemany("INSERT OR REPLACE INTO songs (key, root, mtime, data) VALUES (?, ?, ?, ?)",
                                 list(rows))

    def delete(self, keys: Iterable[bytes]) -> None:
        """Drop the rows of these folders, in one transaction."""
        with self._lock, self._db:
            self._db.executemany("DELETE FROM songs WHERE key = ?", [(key,) for key in keys])

    def close(self) -> None:
        with self._lock:
            self._db.close()


def _connect(path: Path, version: str) -> sqlite3.Connection:
    """Open (or create) the cache and check it; emptied when written by another schema or loader version."""
    path.parent.mkdir(parents=True, exist_ok=True)
    db = sqlite3.connect(path, timeout=5.0, check_same_thread=False, isolation_level="DEFERRED")
    try:
        db.execute("PRAGMA journal_mode=WAL")
        db.execute("PRAGMA synchronous=NORMAL")
        check = db.execute("PRAGMA quick_check").fetchone()
        if check is None or check[0] != "ok":
            raise sqlite3.DatabaseError(f"integrity check: {check[0] if check else 'no answer'}")
        with db:
            db.execute("CREATE TABLE IF NOT EXISTS meta (name TEXT PRIMARY KEY, value TEXT NOT NULL)")
            meta = dict(db.execute("SELECT name, value FROM meta"))
            wanted = {"schema": str(SCHEMA), "loader": version}
            if meta != wanted:
                db.execute("DROP TABLE IF EXISTS songs")
            db.execute("CREATE TABLE IF NOT EXISTS songs (key BLOB PRIMARY KEY, root BLOB NOT NULL, "
                       "mtime INTEGER NOT NULL, data TEXT NOT NULL)")
            db.execute("SELECT key, root, mtime, data FROM songs LIMIT 1").fetchall()  # the columns are there
            if meta != wanted:
                db.execute("DELETE FROM meta")
                db.executemany("INSERT INTO meta (name, value) VALUES (?, ?)", wanted.items())
    except BaseException:
        db.close()
        raise
    return db


# sqlite errors that say nothing of the file's contents: the file is left alone (and no cache used this time).
_NOT_DAMAGE = ("SQLITE_BUSY", "SQLITE_LOCKED", "SQLITE_CANTOPEN", "SQLITE_READONLY", "SQLITE_PERM", "SQLITE_IOERR",
               "SQLITE_FULL", "SQLITE_AUTH", "SQLITE_NOMEM", "SQLITE_INTERRUPT")


def _damaged(exc: sqlite3.Error) -> bool:
    """Whether an error opening the cache means its file cannot be used as a cache (not sqlite, damaged pages,
    another layout), rather than that it could not be reached now."""
    name = getattr(exc, "sqlite_errorname", "") or ""
    return not name.startswith(_NOT_DAMAGE)


def _without(path: Path, problem: str, warnings: list[str]) -> None:
    warnings.append(f"{printable(path)}: cannot use the song cache ({problem}); songs are read from their files "
                    "this time")


def _problem(exc: BaseException) -> str:
    return cut(f"{type(exc).__name__}: {exc}", 160)
