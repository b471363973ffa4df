"""Which of a song folder's images is its banner and which its background, as StepMania picks them.

StepMania (src/Song.cpp, ``Song::TidyUpData``) keeps #BANNER and #BACKGROUND when their files are there. For
each that is not, it takes the first image whose name (lower case, without its extension) contains "banner" or
ends in " bn" (not "abnormal", not "numbness"), and for the background the first that contains "background" or
ends in "bg". Images still unclaimed -- not the jacket, CD image, disc or CD title, named by their tags or found
by their own name rules -- are then classified by size, in folder order: the first of at least 320x240 is the
background; the first of 100..320 x 50..240, or wider than 200 pixels and more than twice as wide as high, is
the banner. Its name rules (``FindFirstFilenameContaining``, src/RageUtil.cpp) test, for each file in turn,
"starts with", then "ends with", then "contains". This module follows those rules; its code is its own.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

from game.image_limits import image_size

__all__ = ["IMAGE_SUFFIXES", "NAME_RULES", "first_named", "song_images"]

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".gif", ".bmp")  # StepMania's bitmap types (ActorUtil, FT_Bitmap)
# kind -> (starts with, contains, ends with), on the lower-case name without its extension
NAME_RULES: dict[str, tuple[tuple[str, ...], tuple[str, ...], tuple[str, ...]]] = {
    "banner": ((), ("banner",), (" bn",)),
    "background": ((), ("background",), ("bg",)),
    "jacket": (("jk_",), ("jacket", "albumart"), ()),
    "cdimage": ((), (), ("-cd",)),
    "disc": ((), (), (" disc", " title")),
    "cdtitle": ((), ("cdtitle",), ()),
}
SizeOf = Callable[[Path], tuple[int, int] | None]


def images_of(files: Sequence[Path]) -> list[Path]:
    """The image files among ``files``, in their order (hidden files left out)."""
    return [p for p in files if p.suffix.lower() in IMAGE_SUFFIXES and not p.name.startswith(".")]


def first_named(images: Sequence[Path], kind: str) -> Path | None:
    """The first image whose name follows the name rule of ``kind`` (a key of ``NAME_RULES``)."""
    starts, contains, ends = NAME_RULES[kind]
    for path in images:
        stem = Path(path.name).stem.lower()
        if stem.startswith(starts) or stem.endswith(ends) or any(word in stem for word in contains):
            return path
    return None


def song_images(files: Sequence[Path], tagged: dict[str, Path | None],
                size_of: SizeOf = image_size) -> tuple[Path | None, Path | None]:
    """(banner, background) of a song folder whose files are ``files`` (in folder order); ``tagged`` holds the
    files the simfile's tags name and that are there (``banner``, ``background``, ``jacket``, ``cdimage``,
    ``disc``, ``cdtitle``; a missing key or None: no such tag or no such file)."""
    images = images_of(files)
    found = {kind: tagged.get(kind) or first_named(images, kind) for kind in NAME_RULES}
    banner, background = found["banner"], found["background"]
    claimed = {path for path in found.values() if path is not None}
    for path in images:
        if banner is not None and background is not None:
            break
        if path in claimed:
            continue
        size = size_of(path)
        if size is None:  # not a readable image (StepMania logs it and goes on)
            continue
        width, height = size
        if background is None and width >= 320 and height >= 240:
            background = path
        elif banner is None and (100 <= width <= 320 and 50 <= height <= 240 or width > 200 and width > 2 * height):
            banner = path
    return banner, background
