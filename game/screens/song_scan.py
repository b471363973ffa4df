"""The song scan's progress as the title screen and song select show it: one line and a bar."""

from __future__ import annotations

from typing import TYPE_CHECKING

from game.screens import ui

if TYPE_CHECKING:
    from game.screens.base import Frame
    from game.services import Services


def scan_line(services: Services) -> tuple[str, float] | None:
    """What the scan is doing and the part of the songs listed (0..1); None when no scan is running."""
    scan = services.scan
    if scan is None:
        return None
    p = scan.progress
    if p.walking:
        return "Looking for songs...", 0.0
    text = f"Reading songs: {p.listed:,} of {p.found:,} listed"
    if p.to_read:
        text += f" ({p.read:,} of {p.to_read:,} read from their files, the rest from the song cache)"
    return text, p.listed / max(p.found, 1)


def draw_scan(frame: Frame, services: Services, x: float, y: float, width: float) -> bool:
    """Draw the scan's line and bar at ``(x, y)``; False (nothing drawn) when no scan is running."""
    line = scan_line(services)
    if line is None:
        return False
    text, part = line
    h = frame.height
    frame.text.draw(text, x, y, int(h * 0.028), ui.DIM, max_width=width)
    bar_y, bar_h = y + h * 0.04, h * 0.008
    ui.rect(frame, x, bar_y, width, bar_h, ui.HIGHLIGHT)
    ui.rect(frame, x, bar_y, width * min(max(part, 0.0), 1.0), bar_h, ui.ACCENT)
    return True
