"""A hypothesis strategy for damaged files: a valid file with bytes deleted, replaced, repeated or cut off."""

from __future__ import annotations

from hypothesis import strategies as st

# Bytes that matter to the formats under test (separators, quotes, signs, digits), mixed with random ones.
_SPECIAL = list(b"#:;,=.-+0123456789/\\[]{}\"'\n\r\t ") + [0, 0xFF, 0xC3]
_PAYLOAD = st.binary(max_size=12) | st.lists(st.sampled_from(_SPECIAL), max_size=12).map(bytes)


@st.composite
def _edit(draw: st.DrawFn, data: bytes, nest: bool) -> bytes:
    """One edit at a random place (``nest``: deep nesting is one of the edits)."""
    at = draw(st.integers(0, len(data)))
    span = draw(st.integers(0, 16))
    kinds = ("delete", "insert", "replace", "repeat", "truncate", "swap") + (("nest",) if nest else ())
    kind = draw(st.sampled_from(kinds))
    if kind == "delete":
        return data[:at] + data[at + span:]
    if kind == "insert":
        return data[:at] + draw(_PAYLOAD) + data[at:]
    if kind == "replace":
        return data[:at] + draw(_PAYLOAD) + data[at + span:]
    if kind == "repeat":
        return data[:at] + data[at:at + span] * draw(st.integers(2, 50)) + data[at:]
    if kind == "nest":  # deep nesting: recursive parsers must not overflow the stack
        opener = draw(st.sampled_from((b"[", b"{", b'{"a":', b"a=[", b"{a=")))
        return data[:at] + opener * draw(st.integers(100, 5000)) + data[at:]
    if kind == "truncate":
        return data[:at]
    other = draw(st.integers(0, len(data)))  # swap two spans
    a, b = sorted((at, other))
    return data[:a] + data[b:b + span] + data[a + span:b] + data[a:a + span] + data[b + span:]


@st.composite
def mutated(draw: st.DrawFn, base: bytes, max_edits: int = 6, nest: bool = True) -> bytes:
    """``base`` after 1..max_edits random edits."""
    data = base
    for _ in range(draw(st.integers(1, max_edits))):
        data = draw(_edit(data, nest))
    return data


def damaged(base: bytes, max_edits: int = 6, nest: bool = True) -> st.SearchStrategy[bytes]:
    """Mostly edits of ``base``; now and then random bytes or random printable text."""
    edited = mutated(base, max_edits, nest)
    return st.one_of(
        edited,
        edited,
        edited,
        st.binary(max_size=200),
        st.text(max_size=200).map(lambda s: s.encode("utf-8", "surrogatepass")),
    )
