"""How song select looks: the song's background dimmed behind everything; on the left the sort and search line
over the wheel (section headers among the songs), the scan and the broken songs; on the right the banner over
the details (BPM range, length, the preview, the charts, stage, speed, best scores); two help lines below.

``screen`` is the ``SongSelectScreen`` drawn (typed loosely: that module imports this one).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from game.names import printable
from game.screens import ui
from game.screens.score_table import draw_score_table
from game.screens.song_scan import draw_scan
from game.screens.song_wheel import SORT_NAMES

if TYPE_CHECKING:
    from game.chart.song import Song
    from game.render.textures import Texture
    from game.screens.base import Frame

DIMMED = (0.3, 0.3, 0.36, 1.0)  # the background image's tint: the text over it stays readable
BANNER_RATIO = 3.2  # StepMania's banners are 256x80 (its _fallback theme's BannerWidth/Height)
MAX_CHART_ROWS = 6
HEADER = (0.16, 0.18, 0.34, 0.9)
PANEL = (0.02, 0.02, 0.06, 0.62)  # under the text, over a background image
VISIBLE_ROWS = 9  # rows of the wheel: songs and section headers


def draw_song_select(screen: Any, frame: Frame) -> None:
    """Draw the whole screen."""
    ui.clear(frame, ui.BACKGROUND)
    w, h = frame.width, frame.height
    song = screen.song
    if song is not None and screen.app is not None:
        _draw_background(frame, screen.art.texture(frame.ctx, song.background, "background"))
    text = frame.text
    text.draw("Select a song", w * 0.04, h * 0.035, int(h * 0.05), ui.TEXT)
    if screen.two_players:
        text.draw("2 players", w * 0.54, h * 0.045, int(h * 0.035), ui.ACCENT, anchor="topright")
    _draw_search_line(screen, frame)
    _draw_wheel(screen, frame)
    y = h * 0.8
    if screen.app is not None and draw_scan(frame, screen.app.services, w * 0.04, y, w * 0.5):
        y += h * 0.055
    if song is not None:
        _draw_details(screen, frame, song)
    elif screen.query and screen.all_songs:
        text.draw(f"No title or artist holds \"{screen.query}\"", w * 0.04, h * 0.16, int(h * 0.032), ui.DIM,
                  max_width=w * 0.5)
        text.draw("Backspace erases, Escape clears the search", w * 0.04, h * 0.21, int(h * 0.028), ui.DIM,
                  max_width=w * 0.5)
    elif screen.app is None or screen.app.services.scan is None:
        text.draw("No songs found. Put StepMania songs in assets/songs/ or use --songs-dir.",
                  w * 0.04, h * 0.2, int(h * 0.035), ui.DIM, max_width=w * 0.9)
    _draw_broken(screen, frame, y)
    jump = "pack" if screen.sort == "pack" else "section"
    size = int(h * 0.025)
    for i, line in enumerate((f"Up/Down song  PgUp/PgDn {jump}  Left/Right chart  Enter play  Tab stage  "
                              "Keypad Enter: 2 players (keypad 4/6: P2's chart)",
                              "Type to search  Backspace erase  Esc clears the search, then goes back  "
                              "F2 sort (Shift: back)",
                              "F5/F6 speed (Shift slower)  F7/F8 speed type  Ctrl+R replay  Ctrl+A chart a file  "
                              "Ctrl+O options")):
        text.draw(line, w / 2, h * (0.91 + 0.031 * i), size, ui.DIM, anchor="center", max_width=w * 0.98)


def _draw_background(frame: Frame, texture: Texture | None) -> None:
    """The song's background over the whole frame, cropped to its shape, dimmed, with a darker panel under each
    column of text (cheaper than outlining every text)."""
    if texture is None:
        return
    w, h = frame.width, frame.height
    image, screen = texture.width / max(texture.height, 1), w / max(h, 1)
    if image > screen:
        span = screen / image
        uv = ((1 - span) / 2, 0.0, (1 + span) / 2, 1.0)
    else:
        span = image / screen
        uv = (0.0, (1 - span) / 2, 1.0, (1 + span) / 2)
    frame.batch.draw_textured(texture, (0.0, 0.0, float(w), float(h)), color=DIMMED, uv=uv)
    for x0, x1 in ((0.02, 0.555), (0.565, 0.985)):
        ui.rect(frame, w * x0, h * 0.02, w * (x1 - x0), h * 0.87, PANEL, radius=6.0)
    ui.rect(frame, w * 0.02, h * 0.895, w * 0.965, h * 0.1, PANEL, radius=6.0)


def _draw_search_line(screen: Any, frame: Frame) -> None:
    w, h = frame.width, frame.height
    text = frame.text
    size = int(h * 0.03)
    y = h * 0.105
    sort = f"Sort: {SORT_NAMES[screen.sort]} (F2)"
    shown = text.draw(sort, w * 0.04, y, size, ui.ACCENT, max_width=w * 0.28)
    x = w * 0.04 + shown[2] + size
    room = w * 0.54 - x
    if screen.query:
        count = f"   {len(screen.songs):,} of {len(screen.all_songs):,}"
        text.draw(f"Search: {screen.query}_{count}", x, y, size, ui.TEXT, max_width=room, cut="start")
    else:
        text.draw("Type to search", x, y, size, ui.DIM, max_width=room)


def wheel_rows(screen: Any) -> tuple[int, list[int]]:
    """The first row drawn and the rows drawn (``Wheel.rows`` entries): the highlight's row kept in the middle."""
    rows = screen.wheel.rows
    if not screen.songs:
        return 0, []
    here = screen.wheel.row_of(screen.index)
    first = max(0, min(here - VISIBLE_ROWS // 2, len(rows) - VISIBLE_ROWS))
    return first, rows[first:first + VISIBLE_ROWS]


def _draw_wheel(screen: Any, frame: Frame) -> None:
    w, h = frame.width, frame.height
    text = frame.text
    wheel = screen.wheel
    row_h = h * 0.07
    _, rows = wheel_rows(screen)
    for row, item in enumerate(rows):
        y = h * 0.15 + row * row_h
        if item < 0:
            section = -1 - item
            ui.rect(frame, w * 0.03, y - row_h * 0.05, w * 0.51, row_h * 0.8, HEADER, radius=3.0)
            count = f"{wheel.size_of(section):,}"
            size = int(row_h * 0.42)
            shown = text.draw(count, w * 0.53, y + row_h * 0.08, int(size * 0.8), ui.DIM, anchor="topright")
            text.draw(wheel.labels[section], w * 0.045, y + row_h * 0.05, size, ui.ACCENT,
                      max_width=w * 0.47 - shown[2])
            continue
        song = wheel.songs[item]
        if item == screen.index:
            ui.rect(frame, w * 0.03, y - row_h * 0.1, w * 0.51, row_h * 0.9, ui.HIGHLIGHT)
        room = w * 0.47
        if screen.sort != "pack":  # the pack says which of two songs of one name this is
            pack = text.draw(printable(song.folder.parent.name), w * 0.53, y + row_h * 0.5, int(row_h * 0.28),
                             ui.DIM, anchor="topright", max_width=w * 0.16)
            room = w * 0.46 - pack[2]
        text.draw(song.title, w * 0.06, y, int(row_h * 0.4), ui.TEXT, max_width=w * 0.47)
        text.draw(song.artist, w * 0.06, y + row_h * 0.5, int(row_h * 0.3), ui.DIM, max_width=room)


def _banner_rect(frame: Frame) -> tuple[float, float, float, float]:
    w, h = frame.width, frame.height
    width = w * 0.38
    return w * 0.58, h * 0.035, width, min(width / BANNER_RATIO, h * 0.2)


def _draw_banner(screen: Any, frame: Frame, song: Song) -> float:
    """The banner (fitted into its box, centred), else the title written in the box; the box's bottom."""
    x, y, bw, bh = _banner_rect(frame)
    texture = screen.art.texture(frame.ctx, song.banner, "banner")
    ui.rect(frame, x, y, bw, bh, ui.HIGHLIGHT, radius=4.0)
    if texture is not None:
        scale = min(bw / texture.width, bh / texture.height)
        tw, th = texture.width * scale, texture.height * scale
        frame.batch.draw_textured(texture, (x + (bw - tw) / 2, y + (bh - th) / 2, tw, th))
    else:
        text = frame.text
        text.draw(song.title, x + bw / 2, y + bh * 0.42, int(bh * 0.3), ui.TEXT, anchor="center",
                  max_width=bw * 0.92)
        text.draw(song.artist, x + bw / 2, y + bh * 0.75, int(bh * 0.16), ui.DIM, anchor="center",
                  max_width=bw * 0.92)
    return y + bh


def _time(seconds: float) -> str:
    minutes, rest = divmod(int(max(0.0, seconds)), 60)
    return f"{minutes}:{rest:02d}"


def preview_line(screen: Any, song: Song) -> str:
    """What the preview does: its window, and whether it waits, plays (how far in) or cannot be heard."""
    window = f"Preview {_time(song.sample_start)}-{_time(song.sample_start + song.sample_length)}"
    preview = screen.preview
    if not preview.audible:
        return f"{window} (no sound)"
    at = preview.position(screen.now)
    if at is None or preview.song is not song:
        return window  # it starts once the highlight rests
    loop = f", loop {preview.loops + 1}" if preview.loops else ""
    return f"{window}: playing {_time(at)}{loop}"


def _draw_details(screen: Any, frame: Frame, song: Song) -> None:
    w, h = frame.width, frame.height
    text = frame.text
    x = w * 0.58
    column = w * 0.38  # the details column, from x to the screen's right margin
    y = _draw_banner(screen, frame, song) + h * 0.02
    lo, hi = song.bpm_range
    bpm = f"{lo:g}" if abs(hi - lo) < 1e-6 else f"{lo:g} - {hi:g}"
    text.draw(f"BPM {bpm}   {_time(song.length_s)}", x, y, int(h * 0.04), ui.TEXT, max_width=column)
    text.draw(preview_line(screen, song), x, y + h * 0.05, int(h * 0.027), ui.DIM, max_width=column)
    y += h * 0.095
    charts = song.charts
    first = max(0, min(screen.chart_index - MAX_CHART_ROWS // 2, len(charts) - MAX_CHART_ROWS))
    for row, i in enumerate(range(first, min(len(charts), first + MAX_CHART_ROWS))):
        chart = charts[i]
        top = y + row * h * 0.055
        color = ui.difficulty_color(chart.difficulty)
        if i == screen.chart_index:
            ui.rect(frame, x - w * 0.01, top - h * 0.006, column, h * 0.05, ui.HIGHLIGHT)
        if screen.two_players and i == screen.chart_index_p2:
            text.draw("P2", x - w * 0.015, top + h * 0.004, int(h * 0.028), ui.ACCENT, anchor="topright")
        text.draw(chart.difficulty, x, top, int(h * 0.036), color, max_width=w * 0.24)
        text.draw(f"{chart.meter}", x + w * 0.25, top, int(h * 0.036), color, max_width=w * 0.035)
        text.draw(f"{chart.counts.notes} notes", x + w * 0.29, top + h * 0.008, int(h * 0.024), ui.DIM,
                  max_width=column - w * 0.29)
    y += min(len(charts), MAX_CHART_ROWS) * h * 0.055 + h * 0.01
    name = screen.stage_for(song)
    title = screen.stages.title(name)
    if name is None:
        label, color = "Stage: none (plain background)", ui.DIM
    elif title is None:
        label, color = f"Stage: {name} (not found: plain background)", ui.WARN
    else:
        label, color = f"Stage: {title} ({name})", ui.TEXT
    text.draw(label, x, y, int(h * 0.032), color, max_width=column)
    text.draw(screen.speed_line(), x, y + h * 0.045, int(h * 0.028), ui.TEXT, max_width=column)
    chart = charts[screen.chart_index]
    y += h * 0.095
    text.draw(f"Best scores ({chart.difficulty})", x, y, int(h * 0.032), ui.DIM, max_width=column)
    rows = max(1, min(3, int((h * 0.92 - y - h * 0.045) / (h * 0.04))))
    draw_score_table(frame, screen.best_scores(song, chart), x, y + h * 0.045, column, h * 0.04, rows,
                     judgments=False)


def _draw_broken(screen: Any, frame: Frame, y: float) -> None:
    broken = screen.app.services.broken if screen.app else []
    if not broken:
        return
    w, h = frame.width, frame.height
    frame.text.draw(f"{len(broken)} song(s) could not be loaded:", w * 0.04, y, int(h * 0.026), ui.WARN,
                    max_width=w * 0.5)
    for item in broken:
        y += h * 0.031
        if y > h * 0.87:
            break
        frame.text.draw(f"{item.display_name}: {item.reason}", w * 0.04, y, int(h * 0.022), ui.DIM,
                        max_width=w * 0.5)
