"""Size limits for images read from outside (model textures, toon ramps), checked from the file's header
before a pixel is decoded (PIL's ``Image.open`` reads the header only).

Two limits: a side no longer than ``MAX_SIDE`` (the texture limit GL 3.3 drivers commonly give, llvmpipe's
included; the uploader also checks the driver's own ``GL_MAX_TEXTURE_SIZE``), and at most ``MAX_PIXELS``
decoded pixels (a 345 kB 12000x12000 PNG decodes to 576 MB of RGBA and took 1.9 GB and 6.6 s to load).
GL-free: the ``stages`` command checks what ``render`` and play would upload.
"""

from __future__ import annotations

import struct
import warnings
import zlib
from pathlib import Path
from typing import BinaryIO

MAX_SIDE = 16384
MAX_PIXELS = 8192 * 4096  # 128 MiB as RGBA: an 8k x 4k texture fits, a 12000x12000 one does not
# What PIL raises while decoding a damaged image file (its PNG reader says "broken PNG file" as a SyntaxError)
DECODE_ERRORS = (OSError, ValueError, SyntaxError, EOFError, struct.error, zlib.error)


def size_problem(width: int, height: int, max_side: int = MAX_SIDE, max_pixels: int = MAX_PIXELS) -> str | None:
    """What is wrong with an image of ``width`` x ``height`` pixels, or None when it fits both limits."""
    if max(width, height) > max_side:
        return f"is {width}x{height} pixels, larger than the texture limit of {max_side} pixels a side"
    if width * height > max_pixels:
        return (f"is {width}x{height} pixels ({width * height / 1e6:.0f} million), over the budget of "
                f"{max_pixels / 1e6:.1f} million decoded pixels")
    return None


def image_size(source: Path | str | BinaryIO) -> tuple[int, int] | None:
    """The (width, height) an image's header gives, or None when it is not a readable image (nothing decoded)."""
    from PIL import Image

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            with Image.open(source) as image:
                return int(image.size[0]), int(image.size[1])
    except Image.DecompressionBombError:  # past twice PIL's own limit: far too large to be shown anyway
        return None
    except Exception:  # noqa: BLE001 - not an image, truncated, unreadable
        return None


def header_problem(source: Path | str | BinaryIO) -> str | None:
    """:func:`size_problem` of the image in ``source``, read from its header only; None when it fits or is
    not a readable image (decoding errors are for the caller's decoder to report)."""
    from PIL import Image

    try:
        with warnings.catch_warnings():  # PIL warns past its own bomb limit: the line below says it instead
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            with Image.open(source) as image:
                return size_problem(*image.size)
    except Image.DecompressionBombError as exc:  # PIL refuses to even open it (over twice its own limit)
        return f"is over the budget of {MAX_PIXELS / 1e6:.1f} million decoded pixels ({exc})"
    except Exception:  # noqa: BLE001 - not an image, truncated, ...: the decoder reports it
        return None
