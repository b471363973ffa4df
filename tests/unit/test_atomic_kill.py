"""Kill a process mid-save, many times: the scores and settings files are always the old or the new one, and
what a kill mid-write leaves is gone when the scores are next loaded."""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

from game.config import load_settings
from game.scores import SCORES_FILE, ScoreBook, ScoreEntry
from game.services import UserDirs

ROOT = Path(__file__).resolve().parents[2]
KILLS = 25  # at least this many kills ...
INTERRUPTED = 3  # ... and until this many of them hit a save mid-write
MAX_KILLS = 400  # (a mid-write kill is a matter of timing: keep going until enough happened)
CHARTS = 600  # about 370 kB of scores JSON per write

# The writer: saves generation after generation of a large score book and a settings file until killed.
WRITER = """
import sys
from pathlib import Path
from game.config import Settings, save_settings
from game.scores import ScoreBook
from game.services import UserDirs
from tests.unit.test_atomic_kill import generation, tables
dirs = UserDirs(Path(sys.argv[1]), Path(sys.argv[2]))
gen = generation(dirs)
book = ScoreBook(dirs.data)
print("ready", flush=True)
while True:
    gen += 1
    book.tables = tables(gen)
    book.save()
    save_settings(Settings(speed_p1=f"{1 + gen % 19}x", volume=(gen % 10) / 10), dirs.settings_file)
"""


def tables(gen: int) -> dict[str, list[ScoreEntry]]:
    """The score tables of generation ``gen``: every entry carries it, so a mixed file would show."""
    entry = ScoreEntry("A", float(gen % 101), {"W1": gen, "Miss": 0}, gen, "2024-01-01T00:00:00+00:00",
                       f"r{gen}.jsonl")
    return {f"Pack/Song{i:05d}|Hard||{gen:016x}": [entry] * 3 for i in range(CHARTS)}


def generation(dirs: UserDirs) -> int:
    """The generation in the saved scores (0 when there are none); asserts the file is whole."""
    book = ScoreBook.load(dirs)
    assert not book.warnings, book.warnings
    if not book.tables:
        return 0
    gen = next(iter(book.tables.values()))[0].max_combo  # the percent is checked to 0..100: the combo counts
    assert book.tables == tables(gen), "scores file mixes generations"
    return gen


def test_kill_mid_save_never_leaves_a_broken_file(tmp_path: Path) -> None:
    dirs = UserDirs(tmp_path / "config", tmp_path / "data")
    dirs.config.mkdir()
    dirs.data.mkdir()
    rng = random.Random(9)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    last = kills = settings_gen = interrupted = 0
    while kills < KILLS or interrupted < INTERRUPTED and kills < MAX_KILLS:
        kills += 1
        child = subprocess.Popen([sys.executable, "-c", WRITER, str(dirs.config), str(dirs.data)], cwd=ROOT,
                                 env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        assert child.stdout.readline().strip() == "ready", child.stderr.read()
        time.sleep(rng.uniform(0.0, 0.5))
        os.kill(child.pid, signal.SIGKILL)
        child.wait()
        child.stdout.close()
        child.stderr.close()
        interrupted += bool(list(dirs.data.glob(f".{SCORES_FILE}.*.tmp")))  # a kill in mid-write leaves one
        gen = generation(dirs)  # the next load: intact, never a mix, whatever temporary files are left
        assert not list(dirs.data.glob(".*.tmp")), "the load left a killed write's temporary file"
        assert gen >= last, "the file went back to an older generation"
        settings, warnings = load_settings(dirs.settings_file)
        assert not warnings, warnings
        if gen:
            # each file is whole, old or new; the settings may lag the scores by one generation per kill
            # that fell between the two saves, and never go back
            written = [g for g in range(settings_gen, gen + 1) if settings.speed_p1 == f"{1 + g % 19}x"]
            assert written, f"settings {settings.speed_p1} match no generation in {settings_gen}..{gen}"
            settings_gen = written[-1]
        last = gen
    assert last >= 3 and interrupted, "no save finished or none was interrupted: nothing was exercised"
    print(f"{kills} kills, final generation {last}, {interrupted} kills mid-write, their temporary files removed")
