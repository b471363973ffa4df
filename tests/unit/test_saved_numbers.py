"""Numbers in the player's saved files (scores.json, replays) go through game.numeric: a 309-digit integer,
1e309, NaN, a bool where a number belongs is one clear line naming the file; a corrupt scores file is set aside."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from game.input import ReplayError, load_replay
from game.scores import SCORES_FILE, ScoreBook
from game.services import UserDirs

HUGE = "9" * 309  # float() of it overflows (1e309)
HOSTILE = (HUGE, "-" + "9" * 400, "1e309", "-1e309", "NaN", "Infinity", "true", "false", "null", '"1"', "[]")

ENTRY = ('{"grade": "A", "percent": %s, "judgments": {"W1": %s}, "max_combo": %s, '
         '"date": "2024-01-01T00:00:00+00:00", "replay": "a.jsonl"}')
VALID = {"percent": "50.5", "count": "3", "combo": "3"}


def scores_text(**values: str) -> str:
    v = {**VALID, **values}
    entry = ENTRY % (v["percent"], v["count"], v["combo"])  # noqa: UP031 - JSON braces stay literal
    return f'{{"format": "cam2dance-scores", "version": {v.get("version", "1")}, "charts": {{"Pack/Song|Hard||0": ' \
           f'[{entry}]}}}}'


@pytest.mark.parametrize("field", ["percent", "count", "combo", "version"])
@pytest.mark.parametrize("value", HOSTILE + ("-0.5", "100.5", "-1", "3.5"))
def test_a_bad_number_in_scores_sets_the_file_aside(tmp_path: Path, field: str, value: str) -> None:
    if (field, value) == ("percent", "3.5"):
        pytest.skip("a valid percent")
    dirs = UserDirs(tmp_path / "config", tmp_path / "data")
    dirs.data.mkdir(parents=True)
    text = scores_text(**{field: value})
    (dirs.data / SCORES_FILE).write_text(text)
    book = ScoreBook.load(dirs)
    assert book.tables == {}
    assert len(book.warnings) == 1 and book.warnings[0].startswith(f"{dirs.data / SCORES_FILE}: scores file is "
                                                                   f"corrupt"), book.warnings
    assert len(book.warnings[0]) < 300, book.warnings[0]  # a 400-digit number is not echoed whole
    (aside,) = dirs.data.glob(f"{SCORES_FILE}.corrupt-*")
    assert aside.read_text() == text and not (dirs.data / SCORES_FILE).exists()


def test_valid_numbers_load(tmp_path: Path) -> None:
    dirs = UserDirs(tmp_path / "config", tmp_path / "data")
    dirs.data.mkdir(parents=True)
    (dirs.data / SCORES_FILE).write_text(scores_text(percent="-0.0"))
    book = ScoreBook.load(dirs)
    assert not book.warnings
    (entry,) = book.tables["Pack/Song|Hard||0"]
    assert (entry.percent, entry.judgments, entry.max_combo) == (0.0, {"W1": 3}, 3)


HEADER = {"format": "cam2dance-replay", "version": 1, "song": "Song", "chart": {"difficulty": "Hard", "meter": 9},
          "simfile_sha1": "0" * 40, "created": "2024-05-01T12:00:00+00:00",
          "settings": {"judge_preset": "itg", "judge_scale": 1.0}}
EVENT = '{"p":0,"panel":1,"down":true,"t":%s}'


def _header(path: str, value: str) -> str:
    """The header line with the JSON ``value`` (raw text) at ``path`` (dotted)."""
    marker = "@@VALUE@@"
    obj = json.loads(json.dumps(HEADER))
    *parents, last = path.split(".")
    node = obj
    for key in parents:
        node = node[key]
    node[last] = marker
    return json.dumps(obj).replace(f'"{marker}"', value)


@pytest.mark.parametrize("field", ["version", "chart.meter", "settings.judge_scale", "event.t", "event.p",
                                   "event.panel"])
@pytest.mark.parametrize("value", HOSTILE)
def test_a_bad_number_in_a_replay_is_one_line(tmp_path: Path, field: str, value: str) -> None:
    if field == "settings.judge_scale" and value in ('"1"', "[]", "null", "true", "false"):
        pytest.skip("not a number: demo's judge check says so (the header's settings are free-form)")
    if field.startswith("event."):
        key = field.split(".")[1]
        event = json.loads(EVENT % "1.5")
        event[key] = "@@"
        lines = [json.dumps(HEADER), json.dumps(event).replace('"@@"', value)]
        line = 2
    else:
        lines, line = [_header(field, value), EVENT % "1.5"], 1
    path = tmp_path / "bad.jsonl"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ReplayError) as info:
        load_replay(path)
    message = str(info.value)
    assert message.startswith(f"{path}: line {line}: ") and "\n" not in message, message
    assert len(message) < 300, message


def test_numbers_in_a_replay_are_plain_floats(tmp_path: Path) -> None:
    path = tmp_path / "ok.jsonl"
    path.write_text(_header("settings.judge_scale", "2") + "\n" + EVENT % "-0.0" + "\n" + EVENT % "3" + "\n")
    replay = load_replay(path)
    assert [e.t for e in replay.events] == [0.0, 3.0] and all(type(e.t) is float for e in replay.events)
    assert str(replay.events[0].t) == "0.0"
