"""Names from outside (file names, saved text): a printable form to show, the real bytes to open files with.

On POSIX a file name is bytes; Python turns bytes that are not UTF-8 into lone surrogates (``surrogateescape``),
as a Shift-JIS song folder unzipped on Linux gives. Such a str opens the file, but it cannot be printed,
drawn or written as UTF-8. :func:`printable` makes the text shown once, where a name enters (the library,
a saved file); keys and paths keep the str as it came, and :func:`native_path` hands libraries that encode
paths strictly (libsndfile, SDL) the real bytes.
"""

from __future__ import annotations

import os
import re

__all__ = ["printable", "is_printable", "native_path"]

_SURROGATES = re.compile("[\ud800-\udfff]+")
# Encodings old song packs were written in, tried on a name's escaped bytes before they are replaced.
_LEGACY = ("cp932",)


def is_printable(text: str) -> bool:
    """Whether ``text`` can be written as UTF-8 (holds no lone surrogate)."""
    return _SURROGATES.search(text) is None


def printable(value: object) -> str:
    """``str(value)`` that can be printed and written as UTF-8: a name whose bytes are Shift-JIS (cp932) reads
    as such, other undecodable bytes and lone surrogates become U+FFFD. Text without surrogates is unchanged."""
    text = os.fspath(value) if isinstance(value, os.PathLike) else value
    text = os.fsdecode(text) if isinstance(text, bytes) else text if isinstance(text, str) else str(text)
    if is_printable(text):
        return text
    try:
        data = text.encode("utf-8", "surrogateescape")  # every surrogate was an undecodable byte
    except UnicodeEncodeError:
        return _SURROGATES.sub("\ufffd", text)  # lone surrogates of another origin (JSON "\ud800")
    for encoding in _LEGACY:  # the whole name is not UTF-8: one written in a legacy encoding decodes in full
        try:
            return data.decode(encoding)
        except UnicodeDecodeError:
            pass
    return data.decode("utf-8", "replace")


def native_path(path: str | os.PathLike[str]) -> str | bytes:
    """``path`` as libraries that encode str paths strictly can open it: its real bytes on POSIX."""
    return os.fsencode(path) if os.name == "posix" else os.fspath(path)
