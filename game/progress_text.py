"""Text progress bars for the command-line tools (``build-assets``, ``autochart``), redrawn in place."""

from __future__ import annotations

BAR_WIDTH = 24


def bar_text(fraction: float, width: int = BAR_WIDTH) -> str:
    """``[#########---------------]`` for ``fraction`` (0..1, clamped) of the way."""
    filled = int(round(min(max(fraction, 0.0), 1.0) * width))
    return f"[{'#' * filled}{'-' * (width - filled)}]"
