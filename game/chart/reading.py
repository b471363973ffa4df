"""Read one simfile's bytes into a ``simfile`` object, within budgets that keep a hostile file cheap.

The file is read once (at most :data:`MAX_SIMFILE_BYTES`), checked for the common kinds of damage, decoded with
StepMania's encodings and parsed by ``simfile``/``msdparser``. msdparser's lexer copies the rest of the current
line for every token (``msd_buffer = msd_buffer[match.end():]``, plus two scans of it for a newline), so a long
line holding many ``#:;`` tokens is quadratic: 200,000 empty tags on one line took 21 s, 90,000 colons on one
1 MB line 13 s. Two budgets bound the parser's work before it starts: the separators in the whole file, and
separators times length of each long line. Real simfiles are far inside all three (a few hundred kB, a few
thousand separators, long lines only for #BPMS-like lists with next to no separators).
"""

from __future__ import annotations

import re
from pathlib import Path

from simfile.sm import SMSimfile
from simfile.ssc import SSCSimfile
from simfile.types import Simfile

from game.chart.msd import parse_parameters

__all__ = ["SimfileProblem", "read_simfile", "parse_simfile", "MAX_SIMFILE_BYTES", "MAX_SEPARATORS", "MAX_LINE_WORK"]

# StepMania's order (simfile.ENCODINGS), then latin-1, which decodes any byte string.
ENCODINGS = ("utf-8", "cp1252", "cp932", "cp949", "latin-1")
MAX_SIMFILE_BYTES = 4_000_000  # real simfiles are under 1 MB; StepMania caps only edits (60 kB)
MAX_SEPARATORS = 12_000  # '#', ':' and ';': 50 charts take about 2,000; a file at the cap reads in ~4 ms
MAX_LINE_WORK = 5_000_000_000  # separators x characters of one line: ~0.7 s of msdparser's copying (2 cores)
_LONG_LINE = 4096  # shorter lines cost msdparser no more than its 4096-character read buffer does


class SimfileProblem(Exception):
    """The file cannot be read as a simfile; the message is the problem (without the file name)."""


def read_simfile(path: Path) -> tuple[Simfile, str]:
    """The parsed simfile (.ssc or .sm by suffix) and the encoding that decoded it."""
    raw = _read_bounded(path)
    if not raw.strip():
        raise SimfileProblem("empty file")
    if b"\x00" in raw:
        raise SimfileProblem("binary data, not a text simfile")
    if not re.search(rb"(^|[\r\n])\s*#[A-Za-z0-9]+", raw):
        raise SimfileProblem("no #TAGS found, not a simfile")
    last_tag = raw[raw.rfind(b"#"):]
    if last_tag[:6].upper() == b"#NOTES" and not _ends_with_semicolon(last_tag):
        raise SimfileProblem("truncated note data: the file ends inside #NOTES without ';'")
    _check_parser_work(raw)
    text, encoding = _decode(raw)
    kind = SSCSimfile if path.suffix.lower() == ".ssc" else SMSimfile
    try:
        return parse_simfile(text, kind), encoding
    # e.g. "expected at least 6 chart components"; msdparser's lexer asserts on a file ending in a backslash
    except (ValueError, KeyError, IndexError, AssertionError) as exc:
        raise SimfileProblem(f"cannot parse simfile ({exc})") from None


def parse_simfile(text: str, kind: type[SSCSimfile] | type[SMSimfile]) -> Simfile:
    """``kind(string=text, strict=False)``, its parameters read by ``game.chart.msd`` (linear, msdparser's result).

    simfile 2.1's ``_parse`` (what its constructor runs on msdparser's output) builds the object from them."""
    sim = kind()
    sim._parse(parse_parameters(text))  # noqa: SLF001 - simfile's own parse step, fed our (equal) parameters
    return sim


def _read_bounded(path: Path) -> bytes:
    """The file's bytes, refused unread past the size budget (read once: no second open to race)."""
    try:
        with path.open("rb") as f:
            raw = f.read(MAX_SIMFILE_BYTES + 1)
    except OSError as exc:
        raise SimfileProblem(f"cannot read file ({exc.strerror or exc})") from None
    if len(raw) > MAX_SIMFILE_BYTES:
        try:
            size = f"{path.stat().st_size / 1e6:.1f} MB"
        except OSError:
            size = "too large"
        raise SimfileProblem(f"file is {size}; the limit is {MAX_SIMFILE_BYTES / 1e6:g} MB "
                             "(real simfiles are under 1 MB)")
    return raw


def _check_parser_work(raw: bytes) -> None:
    """Refuse files whose tokens would keep msdparser busy for seconds (see the module doc)."""
    separators = raw.count(b"#") + raw.count(b":") + raw.count(b";")
    if separators > MAX_SEPARATORS:
        raise SimfileProblem(f"{separators:,} tags and separators ('#', ':', ';'); the limit is "
                             f"{MAX_SEPARATORS:,} (real simfiles have a few thousand)")
    if len(raw) < _LONG_LINE or separators * len(raw) <= MAX_LINE_WORK:
        return  # no line can be over the budget
    for line in raw.splitlines():
        if len(line) < _LONG_LINE:
            continue
        count = line.count(b"#") + line.count(b":") + line.count(b";")
        if count * len(line) > MAX_LINE_WORK:
            row = raw.count(b"\n", 0, raw.find(line)) + 1
            raise SimfileProblem(f"line {row} has {count:,} tags and separators in {len(line):,} characters; "
                                 "the parser's time grows with the square of such a line (split it into lines)")


def _decode(raw: bytes) -> tuple[str, str]:
    """Text in the first encoding that decodes it, newlines made ``\\n`` (as a file opened as text)."""
    for encoding in ENCODINGS:
        try:
            text = raw.decode(encoding)
        except UnicodeDecodeError:
            continue
        return text.replace("\r\n", "\n").replace("\r", "\n"), encoding
    raise SimfileProblem("cannot decode the text")  # unreachable: latin-1 decodes anything


def _ends_with_semicolon(text: bytes) -> bool:
    """Whether the last non-blank, non-comment line of ``text`` ends with ';'."""
    if len(text) > 4096:  # the last lines decide: look at the end first (a cut first line only matters when every
        tail = text[-4096:]  # line after it is blank or a comment, and then the whole text is looked at)
        lines = tail.splitlines()[1:]
        if any(line.split(b"//", 1)[0].strip() for line in lines):
            text = b"\n".join(lines)
    for line in reversed(text.splitlines()):
        line = line.split(b"//", 1)[0].strip()
        if line:
            return line.endswith(b";")
    return False
