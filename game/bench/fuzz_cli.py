"""Argument fuzzing of every command: hostile option values must give one line and a non-zero exit, fast.

hypothesis picks a command of ``game.cli`` and a list of its real options (read from its parser, so a new
command or option is fuzzed without a change here) with hostile values: huge integers, nan, inf, -5, 0, empty
text, paths into missing folders, /dev/null (read only: a file to write is a FIFO, never a real device, which a
write that got through would replace, as root), a FIFO, long strings, surrogates, unknown and abbreviated options.
Each case has at least one value the parser must refuse; it is run in-process through ``game.cli.main`` with a
strict UTF-8 stdout (a few through a real ``run_game.py`` process) and passes when it exits non-zero with one
line on stderr, no traceback, within a time limit. A second set of cases passes values the parser accepts but
the command must refuse (a song, stage or file that is not there): non-zero, no traceback, short lines.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from game.bench.fuzz_core import FuzzResult

CLI_CASES = 400  # parser-level cases in the test suite (and the full bench)
COMMAND_CASES = 12  # command-level cases (each scans the songs)
PROCESS_CASES = 4  # cases run as real processes (each starts Python)
CASE_LIMIT_S = 30.0  # longer than this is a hang
ROOT = Path(__file__).resolve().parents[2]
_HOSTILE_TEXT = ("x" * 10000, "\udcff\udcfe", "caf\udce9", "\x1b[2J\x07", "\u202eevil\u202c", "\U0001f600" * 40,
                 "-1", "..", "a\tb", "?*[]")


class _Hang(Exception):
    """Raised by the watchdog in a case that runs past its limit."""


@dataclass(frozen=True)
class Outcome:
    """What one run of the command line did."""

    argv: tuple[str, ...]
    code: int | None
    stdout: str
    stderr: str
    seconds: float
    problem: str | None = None  # an exception escaped main (a traceback) or the case hung


def _exit_code(exc: SystemExit) -> int:
    if exc.code is None:
        return 0
    return exc.code if isinstance(exc.code, int) else 1


@contextlib.contextmanager
def _watchdog(limit_s: float) -> Iterator[None]:
    """Raise _Hang in the main thread after ``limit_s`` (SIGALRM; no limit where it does not exist)."""
    if not hasattr(signal, "setitimer") or limit_s <= 0:
        yield
        return

    def alarm(signum: int, frame: Any) -> None:
        raise _Hang(f"still running after {limit_s:g} s")

    old = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, limit_s)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def run_main(argv: list[str] | tuple[str, ...], limit_s: float = CASE_LIMIT_S) -> Outcome:
    """``game.cli.main(argv)`` in this process, with stdout a strict UTF-8 stream and stderr as Python's own."""
    from game.cli import main

    out = io.TextIOWrapper(io.BytesIO(), encoding="utf-8", errors="strict", write_through=True)
    err = io.TextIOWrapper(io.BytesIO(), encoding="utf-8", errors="backslashreplace", write_through=True)
    saved_env, saved_streams = dict(os.environ), (sys.stdout, sys.stderr)
    code, problem = None, None
    start = time.perf_counter()
    try:
        sys.stdout, sys.stderr = out, err
        with _watchdog(limit_s):
            code = main(list(argv))
    except SystemExit as exc:
        code = _exit_code(exc)
    except _Hang as exc:
        problem = f"hang: {exc}"
    except BaseException as exc:  # noqa: BLE001 - any escape is the failure being looked for
        problem = f"{type(exc).__name__}: {str(exc)[:200]}"
    finally:
        sys.stdout, sys.stderr = saved_streams
        os.environ.clear()
        os.environ.update(saved_env)
    seconds = time.perf_counter() - start
    texts = [stream.buffer.getvalue().decode("utf-8", "replace") for stream in (out, err)]  # type: ignore[attr-defined]
    return Outcome(tuple(argv), code, texts[0], texts[1], seconds, problem)


def run_process(argv: list[str] | tuple[str, ...], home: Path, limit_s: float = 120.0) -> Outcome:
    """``run_game.py argv`` as a real process (arguments as the OS passes them: bytes), headless."""
    env = {**os.environ, "SDL_VIDEODRIVER": "offscreen", "PYOPENGL_PLATFORM": "egl", "SDL_AUDIODRIVER": "dummy",
           "HOME": str(home), "XDG_CONFIG_HOME": str(home / "config"), "XDG_DATA_HOME": str(home / "data")}
    start = time.perf_counter()
    try:
        done = subprocess.run([sys.executable, str(ROOT / "run_game.py"), *(os.fsencode(a) for a in argv)],
                              cwd=ROOT, env=env, capture_output=True, timeout=limit_s)
    except subprocess.TimeoutExpired:
        return Outcome(tuple(argv), None, "", "", time.perf_counter() - start, f"hang: over {limit_s:g} s")
    out, err = (s.decode("utf-8", "replace") for s in (done.stdout, done.stderr))
    problem = "a traceback" if "Traceback (most recent call last)" in out + err else None
    return Outcome(tuple(argv), done.returncode, out, err, time.perf_counter() - start, problem)


def all_parsers() -> Iterator[argparse.ArgumentParser]:
    """Every parser the game builds: the CLI and its sub-commands, and the stand-alone module entry points."""
    from game.cli import build_parser
    from game.render.dancer_frames import build_parser as frames_parser

    todo = [build_parser(), frames_parser()]
    while todo:
        parser = todo.pop()
        yield parser
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                todo.extend(action.choices.values())


def commands() -> dict[str, argparse.ArgumentParser]:
    """The CLI's sub-command parsers by name."""
    from game.cli import build_parser

    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return dict(sub.choices)


def base_args(command: str, tmp: Path) -> list[str]:
    """Arguments that bound a command (tiny sizes, one frame, output into ``tmp``); a case adds to these."""
    bases = {
        "play": ["--headless", "--max-frames", "1"], "solo": ["--headless", "--max-frames", "1"],
        "demo": ["--autoplay", "--headless", "--size", "16x16", "--fps", "1"],
        "render": ["--stage", "simple", "--out", str(tmp / "r.png"), "--size", "16x16"],
        "build-assets": ["--root", str(tmp / "assets-out"), "--check"],
        "calibrate": ["--synthetic", "--out", str(tmp / "cal.json")],
        "tracker-check": ["--synthetic", "--report", str(tmp / "tc.json"), "--duration", "0.1"],
        "autochart": [str(tmp / "missing.ogg"), "--out", str(tmp / "charts")],
        "bench": ["--out", str(tmp / "bench"), "--section", "timing"],
        "tour": ["--out", str(tmp / "tour")],
    }
    return list(bases.get(command, []))


def hostile_paths(tmp: Path) -> dict[str, list[str]]:
    """Paths each kind of path option must refuse, made under ``tmp`` (a FIFO, a file, a folder)."""
    tmp.mkdir(parents=True, exist_ok=True)
    (tmp / "a-file").write_text("x")
    (tmp / "a-folder").mkdir(exist_ok=True)
    fifo = tmp / "a-fifo"
    if hasattr(os, "mkfifo") and not fifo.exists():
        os.mkfifo(fifo)
    long = str(tmp / ("n" * 300))  # a name longer than any file system allows
    missing = str(tmp / "missing" / "deeper")
    undecodable = str(tmp / "\udcff" / "gone")  # a name in bytes that are not UTF-8, in a missing folder
    return {
        "input_file": ["", long, undecodable, missing, str(tmp / "a-folder"), os.devnull, str(fifo)],
        "output_file": ["", long, f"{undecodable}/x", str(fifo), str(tmp / "a-folder"), str(tmp / "a-file" / "x"),
                        f"{missing}/x"],
        "output_dir": ["", long, os.devnull, str(tmp / "a-file"), str(tmp / "a-file" / "sub")],
        "path": ["", long],
    }


def refused_values(action: argparse.Action, paths: dict[str, list[str]]) -> list[str]:
    """Values the parser must refuse for ``action`` (empty: any text is accepted)."""
    from game.cli_args import Integer, Number, Size, input_file, output_dir, output_file, path_arg

    kind = action.type
    if kind in (int, float):  # a bare conversion (the rule is game.numeric): still nan, inf and 400 digits refused
        kind = Number()
    if isinstance(kind, Number):
        values = ["nan", "inf", "-inf", "1e309", "-1e309", "1" * 400, "-" + "9" * 400, "", "x", "\udcff", " "]
        if kind.lo != float("-inf"):
            values += [repr(kind.lo - 1.0), "-5" if kind.lo > -5 else repr(kind.lo * 2 - 1)]
            if kind.open_lo:
                values.append(repr(kind.lo))
        if kind.hi != float("inf"):
            values += [repr(kind.hi * 2 + 1), "1e300"]
        return values
    if isinstance(kind, Integer):
        return ["1" * 400, "9" * 25, "1.5", "nan", "", "0x10", "\udcff", "1e3", str(kind.lo - 1), str(kind.hi + 1)]
    if isinstance(kind, Size):
        return ["0x0", "99999x99999", "x", "16", "16x16x16", "-16x16", "nanxnan", "", "1" * 400 + "x16",
                "16x\udcff", f"{kind.lo - 1}x{kind.lo}"]
    names = {input_file: "input_file", output_file: "output_file", output_dir: "output_dir", path_arg: "path"}
    if kind in names:
        return paths[names[kind]]
    if action.choices is not None:
        return ["", "\udcff", "x" * 1000, *(str(c).upper() + "!" for c in list(action.choices)[:2])]
    return []


def extra_values(action: argparse.Action) -> list[str]:
    """Hostile values the parser may accept (text, folders to scan) for ``action``."""
    from game.cli_args import path_arg

    if action.type is path_arg:
        return ["/nonexistent/songs", "\udcff"]
    if action.type is None and action.choices is None and action.nargs != 0:
        return list(_HOSTILE_TEXT)
    return []


def _options(parser: argparse.ArgumentParser) -> list[argparse.Action]:
    return [a for a in parser._actions if a.option_strings and not isinstance(a, argparse._HelpAction)]


def _tokens(action: argparse.Action, value: str | None, joined: bool) -> list[str]:
    """The argv words giving ``action`` the ``value`` (``--opt=value`` or ``--opt value``)."""
    flag = max(action.option_strings, key=len)
    if action.nargs == 0 or value is None:
        return [flag]
    return [f"{flag}={value}"] if joined else [flag, value]


def unknown_options(parser: argparse.ArgumentParser) -> list[str]:
    """Options that are not options of ``parser``: made up ones and abbreviations of its real ones."""
    flags = {f for a in parser._actions for f in a.option_strings}
    prefixes = {f[:n] for f in flags if f.startswith("--") for n in range(3, len(f))} - flags
    return ["--bogus", "-Z", "--" + "x" * 1000, "--\udcff", *sorted(prefixes)[:40]]


def parser_cases(tmp: Path) -> Any:
    """A hypothesis strategy of argv lists that the parser must refuse (see the module docstring)."""
    from hypothesis import strategies as st

    paths = hostile_paths(tmp / "paths")
    table = commands()

    @st.composite
    def case(draw: Any) -> list[str]:
        name = draw(st.sampled_from(sorted(table)))
        parser = table[name]
        options = _options(parser)
        refusable = [(a, v) for a in options for v in refused_values(a, paths)]
        positional = [a for a in parser._actions if not a.option_strings and refused_values(a, paths)]
        refusable += [(a, v) for a in positional for v in refused_values(a, paths)]
        pick = draw(st.integers(0, 3))
        if pick == 0 or not refusable:
            bad = [draw(st.sampled_from(unknown_options(parser)))]
            if draw(st.booleans()):
                bad.append(draw(st.sampled_from(["1", "x", "\udcff"])))
        else:
            action, value = draw(st.sampled_from(refusable))
            bad = [value] if not action.option_strings else _tokens(action, value, draw(st.booleans()))
        extras: list[list[str]] = []
        for _ in range(draw(st.integers(0, 3))):
            action = draw(st.sampled_from(options)) if options else None
            if action is None:
                break
            choices = extra_values(action) + refused_values(action, paths)
            value = draw(st.sampled_from(choices)) if choices else None
            extras.append(_tokens(action, value, draw(st.booleans())))
        words = draw(st.permutations([bad, *extras]))
        return [name, *base_args(name, tmp), *(w for item in words for w in item)]

    return case()


def command_cases(tmp: Path) -> list[list[str]]:
    """Argument lists the parser accepts but the command must refuse, quickly, with one line."""
    garbage = tmp / "garbage.jsonl"
    garbage.write_bytes(b'{"format": "cam2dance-replay", "version": 1}\n{"t": 1e999, "p": ' + b"[" * 5000)
    cases = [["demo", *base_args("demo", tmp), "--song", text] for text in _HOSTILE_TEXT[:6]]
    cases += [["demo", *base_args("demo", tmp), "--difficulty", "\udcff" * 3],
              ["demo", "--headless", "--replay", str(garbage)],
              ["demo", *base_args("demo", tmp), "--songs-dir", "/nonexistent", "--song", "x" * 5000],
              ["render", "--stage", "\udcff" * 5, "--out", str(tmp / "r.png")],
              ["tracker-check", *base_args("tracker-check", tmp), "--song", "x" * 3000],
              ["autochart", str(tmp / "gone.ogg"), "--out", str(tmp / "charts")]]
    return cases


def check_parser_case(outcome: Outcome) -> str | None:
    """None when a refused case behaved: exit 2, one line on stderr, nothing on stdout, no traceback."""
    if outcome.problem is not None:
        return outcome.problem
    lines = outcome.stderr.splitlines()
    if outcome.code == 0:
        return "accepted (exit 0)"
    if len(lines) != 1 or outcome.stdout.strip():
        return f"{len(lines)} lines on stderr, {len(outcome.stdout.splitlines())} on stdout"
    return None if len(lines[0]) <= 600 else f"a line of {len(lines[0])} characters"


def check_command_case(outcome: Outcome) -> str | None:
    """None when a command refused a bad value: non-zero exit, at most one line on stderr, short lines."""
    if outcome.problem is not None:
        return outcome.problem
    if outcome.code == 0:
        return "accepted (exit 0)"
    if len(outcome.stderr.splitlines()) != 1:
        return f"{len(outcome.stderr.splitlines())} lines on stderr"
    long = [line for line in (outcome.stdout + outcome.stderr).splitlines() if len(line) > 600]
    return f"a line of {len(long[0])} characters" if long else None


def _record(result: FuzzResult, outcome: Outcome, problem: str | None) -> None:
    result.cases += 1
    result.slowest_case_ms = max(result.slowest_case_ms, 1000 * outcome.seconds)
    if problem is None:
        return
    result.failures += 1
    kind = problem.split(":")[0].split(" (")[0]
    result.failure_kinds[kind] = result.failure_kinds.get(kind, 0) + 1
    if result.first_failure is None:
        result.first_failure = f"{problem} (argv {list(outcome.argv)!r:.300}; stderr {outcome.stderr[:200]!r})"


def run_cli_campaign(tmp: Path, cases: int = CLI_CASES, processes: int = PROCESS_CASES) -> FuzzResult:
    """``cases`` parser-level cases in-process, the command-level cases, and ``processes`` real processes."""
    from hypothesis import HealthCheck, given, settings

    tmp.mkdir(parents=True, exist_ok=True)
    result = FuzzResult("cli_args")
    start = time.perf_counter()
    picked: list[list[str]] = []

    @settings(max_examples=cases, deadline=None, database=None, suppress_health_check=list(HealthCheck))
    @given(argv=parser_cases(tmp))
    def generated(argv: list[str]) -> None:
        outcome = run_main(argv)
        _record(result, outcome, check_parser_case(outcome))
        if len(picked) < processes and len(argv) % 3 == 0:
            picked.append(argv)

    home = tmp / "home"  # the commands read and write user folders: never the real player's
    saved = {k: os.environ.get(k) for k in ("HOME", "XDG_CONFIG_HOME", "XDG_DATA_HOME")}
    os.environ.update(HOME=str(home), XDG_CONFIG_HOME=str(home / "config"), XDG_DATA_HOME=str(home / "data"))
    try:
        generated()
        for argv in command_cases(tmp)[:COMMAND_CASES]:
            outcome = run_main(argv)
            _record(result, outcome, check_command_case(outcome))
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value
    for argv in picked:
        outcome = run_process(argv, home)
        _record(result, outcome, check_parser_case(outcome))
    result.seconds = time.perf_counter() - start
    return result
