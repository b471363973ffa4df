"""Explicit examples for the simfile and model fuzz campaigns (``game.bench.fuzz``), and the check of a loaded song.

They are the classes issue 14 found: integers of 309+ digits, ``1e309``, ``nan``, ``-1e308`` stops, a beat whose
exact Fraction would take minutes, values finite in float64 and infinite as the float32 that is uploaded
(``1e39``), 200,000 tags, one dense line, a 3 MB note row and a file past the size budget. Each is tried before
the random cases of its campaign.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from game.chart.notes import NoteKind

__all__ = ["HUGE_INT", "check_song", "gltf_examples", "obj_examples", "simfile_examples"]

HUGE_INT = b"1" * 400  # float() of it overflows: it passed every finite-number check once (issue 14)


def simfile_examples(base: bytes) -> tuple[bytes, ...]:
    """Earlier finds and the classes of issue 14: huge and non-finite numbers in every timing tag, a stop that
    owes more time than exists, a Fraction-bomb exponent, many tags, one dense line, a huge row, a huge file."""
    def tag(name: bytes, value: bytes) -> bytes:  # the header's tag replaced, or a new one added
        start = base.find(b"#" + name + b":")
        if start < 0:
            return base.replace(b"#MUSIC:", b"#" + name + b":" + value + b";\n#MUSIC:", 1)
        return base[:start] + b"#" + name + b":" + value + base[base.index(b";", start):]

    numbers = [(b"BPMS", b"0=150,1e309=150"), (b"BPMS", b"0=" + HUGE_INT), (b"BPMS", b"0=nan"),
               (b"BPMS", b"0=120,1e-99999999=150"), (b"BPMS", b"0=120,4=0.00001"), (b"STOPS", b"2=-1e308"),
               (b"STOPS", HUGE_INT + b"=1"), (b"STOPS", b"2=-10000"), (b"DELAYS", b"2=-1,3=1e300"),
               (b"OFFSET", HUGE_INT), (b"OFFSET", b"1e309"), (b"SAMPLESTART", HUGE_INT),
               (b"DISPLAYBPM", b"nan:" + HUGE_INT), (b"WARPS", b"2=1e309"), (b"FAKES", b"nan=1")]
    if b"#VERSION" in base:
        numbers.append((b"VERSION", HUGE_INT))
    notes = base.rindex(b"#NOTES")
    return (base[:base.index(b"#MUSIC") + 6] + b"\\",  # found by the fuzzer: msdparser's lexer asserted
            *(tag(name, value) for name, value in numbers),
            base + b"#:;" * 200_000, base + b"#A:;\n" * 50_000,  # many tags: msdparser was quadratic
            base + b"#ATTACKS:" + b"TIME=1.000:" * 30_000 + b";\n",  # one dense line
            base[:notes] + b"#NOTES:" + base[notes + 7:].replace(b"1000\n", b"1" * 3_000_000 + b"\n", 1),
            base + b"// padding\n" * 400_000)  # past the size budget


def check_song(song: Any) -> str | None:
    """A loaded song's charts: notes with finite times within a day, in order, on the panels, some to hit."""
    if not song.charts:
        return "a song without charts"
    if any(len(w) > 300 or "\n" in w for w in song.warnings):
        return "a warning not one short line"
    for chart in song.charts:
        notes = chart.notes
        if not (len(notes) and np.isfinite(notes.time).all() and np.isfinite(notes.end_time).all()):
            return "no notes or times not finite"
        if not ((np.diff(notes.time) >= 0).all() and ((notes.panel >= 0) & (notes.panel < 4)).all()):
            return "notes out of order or panel out of range"
        if np.abs(notes.end_time).max() > 86_400.0:
            return "a note more than a day into the song"
        if not np.isin(notes.kind, [NoteKind.TAP, NoteKind.HOLD, NoteKind.ROLL, NoteKind.LIFT]).any():
            return "a chart with nothing to hit"
    return None


def obj_examples(obj: bytes) -> tuple[bytes, ...]:
    """Issue 14's numbers: finite in float64, infinite as the float32 that is uploaded; huge indices."""
    def far(x: bytes) -> bytes:  # the whole box scaled out: its triangles keep their area at its own scale
        data = obj
        for one, scaled in ((b"v 1 0 0", b"v X 0 0"), (b"v 1 1 0", b"v X X 0"), (b"v 0 1 0", b"v 0 X 0"),
                            (b"v 0 0 1", b"v 0 0 X")):
            data = data.replace(one, scaled.replace(b"X", x))
        return data

    return (far(b"1e39"), far(HUGE_INT[:309]), far(HUGE_INT), far(b"-3.5e38"), far(b"nan"),
            obj.replace(b"vt 1 1", b"vt 1e39 1"),
            obj.replace(b"f 1/1/1 2/2/1 3/3/1", b"f 1/1/1 2/2/1 " + HUGE_INT + b"/3/1"),
            obj.replace(b"f 1/1/1 2/2/1 3/3/1", b"f 1/1/1 2/2/1 " + b"9" * 5000 + b"/3/1"))


def gltf_examples(base: bytes) -> tuple[bytes, ...]:
    """A node transform that is finite in float64 and infinite as float32, and huge numbers in the JSON."""
    document = json.loads(base)
    out = []
    for matrix in ([1e39, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0,
                                                                       -3.5e38, 0, 0, 1]):
        document["nodes"][0]["matrix"] = matrix
        out.append(json.dumps(document).encode())
    text = json.dumps(document).encode().replace(b'"matrix": [1,', b'"matrix": [@,')
    out += [text.replace(b"@", HUGE_INT), text.replace(b"@", b"NaN"), text.replace(b"@", b"1e309")]
    return tuple(out)
