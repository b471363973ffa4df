"""The length of an Ogg Vorbis file from its first and last pages, without decoding (libsndfile's ``info`` opens
the whole stream: ~1 ms a song, most of a song's cold scan)."""

from __future__ import annotations

from pathlib import Path

__all__ = ["vorbis_seconds"]

_TAIL = 1 << 16  # the last page starts within this many bytes of the end (a page is at most 65,307 bytes)


def vorbis_seconds(path: Path) -> float | None:
    """Seconds of a single-stream Ogg Vorbis file (its last page's granule position over its sample rate), or
    None when the file is anything else or the pages do not say (the caller asks libsndfile)."""
    try:
        with open(path, "rb") as f:
            head = f.read(27 + 255 + 30)
            if len(head) < 28 or head[:4] != b"OggS":
                return None
            packet = head[27 + head[26]:]
            if packet[:7] != b"\x01vorbis" or len(packet) < 16:
                return None
            rate = int.from_bytes(packet[12:16], "little")
            serial = head[14:18]
            size = f.seek(0, 2)
            f.seek(max(0, size - _TAIL))
            tail = f.read()
    except OSError:
        return None
    if rate <= 0:
        return None
    at = tail.rfind(b"OggS")
    while at >= 0:
        if len(tail) >= at + 27 and tail[at + 14:at + 18] == serial:
            granule = int.from_bytes(tail[at + 6:at + 14], "little", signed=True)
            return granule / rate if granule >= 0 else None
        at = tail.rfind(b"OggS", 0, at)
    return None
