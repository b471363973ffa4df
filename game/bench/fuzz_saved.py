"""Fuzz targets for the player's saved files: replays and the scores file (see :mod:`game.bench.fuzz`).

Besides the random damage every target gets, each field of the valid file (every value and every key, in
the header and an event line of a replay, in a scores entry) is replaced in turn by each hostile value:
integers of 309+ digits, 1e309, NaN, -0.0, bools where numbers go, lone surrogates, very long text. A case
passes when the file loads as sound data that saves back unchanged, or gives one printable line naming the
file; a scores file refused is set aside whole, never lost.
"""

from __future__ import annotations

import copy
import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from game.bench.fuzz_core import Campaign, names_file

__all__ = ["HOSTILE_VALUES", "HOSTILE_STRINGS", "HOSTILE_TOKENS", "field_cases", "SETUPS"]

# JSON texts of strings that load as str but are not printable or are far too long.
HOSTILE_STRINGS = (b'"\\ud800"', b'"\\udc83e\\udc83X\\udc83g"', b'"a\\udfff\\ud800b"', b'"\\u202e\\u0000\\u001b[2J"',
                   b'"' + b"x" * 5000 + b'"', b'""')
# JSON texts that stand where a value goes: numbers beyond float64, non-finite, signed zero, bools, wrong kinds.
HOSTILE_VALUES = (b"9" * 309, b"-" + b"9" * 400, b"1" * 5000, b"1e309", b"-1e309", b"1e-400", b"-0.0", b"NaN",
                  b"Infinity", b"-Infinity", b"true", b"false", b"null", b"[]", b"{}", b'"\xed\xa0\x80"',
                  *HOSTILE_STRINGS)
# Raw pieces the random edits insert (numbers as any text format writes them, undecodable names).
HOSTILE_TOKENS = (b"9" * 309, b"-" + b"9" * 400, b"1e309", b"-1e309", b"nan", b"NaN", b"inf", b"Infinity",
                  b"-0.0", b"true", b"false", b"\\ud800", b"\\udc83", b"\xed\xa0\x80", b"\x83e\x83X\x83g")
_MARK = "@@fuzz-field@@"


def _nodes(tree: Any, path: tuple[Any, ...] = ()) -> Iterator[tuple[Any, ...]]:
    """The path of every value below ``tree`` (objects and lists, depth first)."""
    items = tree.items() if isinstance(tree, dict) else enumerate(tree) if isinstance(tree, list) else ()
    for key, value in items:
        yield (*path, key)
        yield from _nodes(value, (*path, key))


def _with(doc: Any, path: tuple[Any, ...], key: bool) -> Any:
    """A copy of ``doc`` with the marker at ``path``: as the value there, or as the key of that value."""
    doc = copy.deepcopy(doc)
    parent = doc
    for step in path[:-1]:
        parent = parent[step]
    if key:
        parent[_MARK] = parent.pop(path[-1])
    else:
        parent[path[-1]] = _MARK
    return doc


def field_cases(docs: list[Any], mutable: int | None = None, indent: int | None = None) -> tuple[bytes, ...]:
    """Files of the JSON documents ``docs`` (one a line when ``indent`` is None), each with one field changed:
    every value (of the first ``mutable`` documents) replaced by each of HOSTILE_VALUES, every object key by
    each of HOSTILE_STRINGS."""
    cases = []
    for i, doc in enumerate(docs[:mutable]):
        for path in _nodes(doc):
            changes = [(False, HOSTILE_VALUES)] + [(True, HOSTILE_STRINGS)] * isinstance(path[-1], str)  # keys
            for key, tokens in changes:
                changed = [*docs[:i], _with(doc, path, key), *docs[i + 1:]]
                text = "\n".join(json.dumps(d, indent=indent) for d in changed).encode() + b"\n"
                cases += [text.replace(json.dumps(_MARK).encode(), token) for token in tokens]
    return tuple(cases)


def _printable_line(text: str, path: Path, limit: int = 400) -> str | None:
    """None when ``text`` is one UTF-8 line of sensible length (the file's name aside), else the problem."""
    if "\n" in text or len(text) > len(str(path)) + limit:
        return f"not one short line: {text[:200]!r}"
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        return f"message not printable: {text[:200]!r}"
    return None


def _replay(tmp: Path) -> Campaign:
    from game.chart.loader import load_song
    from game.input.events import PanelEvent
    from game.input.replay import ReplayError, ReplayHeader, ReplayRecorder, load_replay, mismatch

    (tmp / "Song").mkdir()
    (tmp / "Song" / "Song.sm").write_text("#TITLE:Song;\n#BPMS:0=120;\n#NOTES:\n dance-single:\n :\n Hard:\n 9:\n"
                                          " 0,0,0,0,0:\n1000\n0100\n0010\n0001\n;\n")
    song = load_song(tmp / "Song")  # what a loaded header is compared with (demo --replay, the score table)
    settings = {"judge_preset": "itg", "judge_scale": 1.0, "speed": 2.0}
    recorder = ReplayRecorder(ReplayHeader("Song", "Hard", 9, "0" * 40, "2024-05-01T12:00:00+00:00", settings))
    recorder.extend(PanelEvent(i % 2, i % 4, i % 3 == 0, 0.25 * i) for i in range(12))
    recorder.save(tmp / "valid.jsonl")
    base = (tmp / "valid.jsonl").read_bytes()

    def check(path: Path) -> str | None:
        try:
            replay = load_replay(path)
        except ReplayError as exc:
            return names_file(exc, path) or _printable_line(str(exc), path)
        times = [e.t for e in replay.events]
        if times != sorted(times) or not all(type(t) is float for t in times):
            return "events out of time order or times not floats"
        differs = mismatch(replay.header, song, song.charts[0])
        if differs is not None and _printable_line(differs, path):
            return f"mismatch: {_printable_line(differs, path)}"
        again = path.with_name("again.jsonl")  # what loads saves back (a lone surrogate in a name too) ...
        saved = ReplayRecorder(replay.header)
        saved.extend(replay.events)
        saved.save(again)
        return None if load_replay(again) == replay else "saved replay reads back otherwise"  # ... unchanged

    lines = [json.loads(line) for line in base.splitlines()]
    examples = (b"[" * 100000 + b"\n",  # found by the fuzzer: RecursionError escaped json.loads
                *field_cases(lines, mutable=2))
    return Campaign("replay", tmp / "fuzzed.jsonl", base, check, examples=examples, tokens=HOSTILE_TOKENS)


SCORES = {"format": "cam2dance-scores", "version": 1, "charts": {
    "Pack/Song|Hard||0123456789abcdef": [
        {"grade": "AA", "percent": 97.25, "judgments": {"W1": 120, "W2": 3, "Miss": 0}, "max_combo": 123,
         "date": "2024-05-01T12:00:00.000001+00:00", "replay": "0123456789ab-20240501T120000000001.jsonl"},
        {"grade": "B", "percent": 80, "judgments": {"W1": 90}, "max_combo": 40,
         "date": "2024-05-02T12:00:00+00:00", "replay": "0123456789ab-20240502T120000000000.jsonl"}],
    "Pack/\udc83e\udc83X\udc83g|Easy|desc|fedcba9876543210": [
        {"grade": "C", "percent": 0.0, "judgments": {}, "max_combo": 0,
         "date": "2024-05-03T00:00:00+00:00", "replay": "fedcba987654-20240503T000000000000.jsonl"}]}}


def _scores(tmp: Path) -> Campaign:
    from game.scores import SCORES_FILE, ScoreBook
    from game.services import UserDirs

    dirs = UserDirs(tmp / "config", tmp)
    path = tmp / SCORES_FILE

    def check(path: Path) -> str | None:
        data = path.read_bytes()
        book = ScoreBook.load(dirs)  # never raises; a corrupt file is set aside with one warning
        asides = sorted(tmp.glob(f"{SCORES_FILE}.corrupt-*"))
        try:
            if book.warnings:
                problem = next(filter(None, (_printable_line(w, path) for w in book.warnings)), None)
                if problem or len(book.warnings) != 1 or not book.warnings[0].startswith(f"{path}: "):
                    return problem or f"not one warning naming the file: {book.warnings[:2]}"
                if book.tables or len(asides) != 1 or asides[0].read_bytes() != data:
                    return "a refused file was not set aside whole"
                return None
            for table in book.tables.values():
                for e in table:
                    if not (type(e.percent) is float and 0.0 <= e.percent <= 100.0 and type(e.max_combo) is int):
                        return f"entry numbers not sound: {e.percent!r:.40} {e.max_combo!r:.40}"
                    try:
                        (e.grade + e.date + "".join(e.judgments)).encode("utf-8")  # shown: printable (any length)
                    except UnicodeEncodeError:
                        return "entry text not printable"
            book.save()  # what was kept saves (a key holding lone surrogates too) and reads back unchanged
            again = ScoreBook.load(dirs)
            return None if (again.tables, again.warnings) == (book.tables, []) else "saved scores read back otherwise"
        finally:
            for aside in asides:
                aside.unlink()

    from game.strict_json import dumps_exact

    base = (dumps_exact(SCORES, indent=1) + "\n").encode()
    examples = field_cases([json.loads(base)], indent=1)
    return Campaign("scores", path, base, check, examples=examples, tokens=HOSTILE_TOKENS)


SETUPS = {"replay": _replay, "scores": _scores}
