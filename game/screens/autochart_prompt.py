"""Chart a music file from inside the game: type (or paste, or drop) its path, watch the progress, play it.

The analysis runs in a worker thread (it is pure numpy/librosa, no GL), so the main loop keeps drawing;
the screen polls the job each frame. Escape while it runs cancels it: the job stops at its next stage
(the stage under way is not interruptible) and writes nothing, unless it had begun writing.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import pygame

from game.render.text import MAX_CHARS
from game.screens import ui
from game.screens.base import Frame

if TYPE_CHECKING:
    from game.app import App

__all__ = ["AutochartJob", "AutochartPromptScreen"]

YIELD_S = 0.004  # each frame gives the worker thread this long while it runs


class _Cancelled(Exception):
    """Raised from the progress callback to stop a cancelled job between stages."""


class AutochartJob:
    """``autochart_file(path, out_dir)`` in a daemon thread; read ``progress``, ``result`` and ``error``."""

    def __init__(self, path: Path, out_dir: Path) -> None:
        self.path = path
        self.out_dir = out_dir
        self.progress: tuple[float, str] = (0.0, "starting")  # replaced whole, so reads are consistent
        self.result: Path | None = None  # the .ssc written
        self.error: str | None = None  # one line naming the file
        self._cancel = threading.Event()
        self._thread = threading.Thread(target=self._run, name=f"autochart {path.name}", daemon=True)

    def start(self) -> AutochartJob:
        self._thread.start()
        return self

    @property
    def finished(self) -> bool:
        return not self._thread.is_alive() and (self.result is not None or self.error is not None)

    def cancel(self) -> None:
        """Stop at the next stage; nothing is written unless writing had already begun."""
        self._cancel.set()

    def wait(self, timeout: float | None = None) -> bool:
        """Block until the thread ends (tests and shutdown only); whether it did."""
        self._thread.join(timeout)
        return not self._thread.is_alive()

    def _report(self, done: float, what: str) -> None:
        if self._cancel.is_set() and done < 1.0:
            raise _Cancelled
        self.progress = (done, what)

    def _run(self) -> None:
        from game.chart.autochart_song import autochart_file, failure_message

        try:
            self.result = autochart_file(self.path, self.out_dir, progress=self._report)
        except _Cancelled:
            self.error = f"autochart: {self.path}: cancelled"
        except Exception as exc:  # noqa: BLE001 - the thread's failures become one line, never a traceback
            self.error = failure_message(self.path, exc)


def _clipboard_text() -> str:
    """The clipboard's text (first line), or raise pygame.error where there is no clipboard."""
    import pygame.scrap as scrap

    if not scrap.get_init():
        scrap.init()
    data = scrap.get(pygame.SCRAP_TEXT) or b""
    text = data.decode("utf-8", "replace").replace("\0", "").strip()
    return text.splitlines()[0] if text else ""


class AutochartPromptScreen:
    """Type a music file's path; Enter charts it into ``out_dir``; Escape cancels or goes back.

    ``on_done(ssc)`` is called on success, before the screen leaves. Ctrl+V pastes, a dropped file fills in.
    """

    def __init__(self, out_dir: Path, on_done: Callable[[Path], None]) -> None:
        self.out_dir = Path(out_dir)
        self.on_done = on_done
        self.app: App | None = None
        self.text = ""
        self.message = ""
        self.job: AutochartJob | None = None
        self.t = 0.0
        self._fresh = True  # events of the frame that opened us (the key's own TEXTINPUT) are not typing

    def on_enter(self, app: App) -> None:
        self.app = app
        pygame.key.start_text_input()

    def on_exit(self) -> None:
        if self.job is not None and not self.job.finished:
            self.job.cancel()

    @property
    def path(self) -> Path:
        """The typed path, quotes stripped and ``~`` expanded."""
        return Path(self.text.strip().strip("'\"")).expanduser()

    def handle(self, event: object) -> None:
        kind = getattr(event, "type", None)
        if self.app is None or self._fresh:
            return
        if kind == pygame.KEYDOWN and event.key == pygame.K_ESCAPE:
            self._leave()
        elif self.job is not None:
            return  # while charting only Escape counts
        elif kind == pygame.TEXTINPUT:
            self.text += event.text
            self.message = ""
        elif kind == pygame.DROPFILE:
            self.text = event.file
            self.message = ""
        elif kind == pygame.KEYDOWN:
            self._key(event.key, getattr(event, "mod", 0))

    def _key(self, key: int, mod: int) -> None:
        if key == pygame.K_BACKSPACE:
            self.text = "" if mod & pygame.KMOD_CTRL else self.text[:-1]
        elif key in (pygame.K_RETURN, pygame.K_KP_ENTER):
            self._start()
        elif key == pygame.K_v and mod & pygame.KMOD_CTRL:
            try:
                self.text += _clipboard_text()
            except pygame.error as exc:
                self.message = f"cannot paste: {exc}"

    def _leave(self) -> None:
        if self.job is not None and self.job.finished:
            self._collect()  # it ended this very frame: a written song is still listed
            if self.app.top is not self:
                return
        if self.job is not None:
            self.job.cancel()
            self.app.notify(f"autochart of {self.job.path.name} cancelled (it stops after the current stage)")
            self.job = None
        self.app.pop()

    def _start(self) -> None:
        if not self.text.strip():
            self.message = "type the path of a music file (OGG, MP3, WAV, FLAC) first"
            return
        path = self.path
        if path.is_dir():
            self.message = f"autochart: {path}: is a folder; name a music file in it"
            return
        self.message = ""
        self.job = AutochartJob(path, self.out_dir).start()

    def update(self, now: float) -> None:
        self._fresh = False
        self.t = now
        job = self.job
        if job is None:
            return
        if not job.finished:
            time.sleep(YIELD_S)  # a loop without vsync would otherwise take the worker's share of the GIL
            return
        self._collect()

    def _collect(self) -> None:
        """Take the finished job's outcome: the error shown here, or the new song handed on and back we go."""
        job, self.job = self.job, None
        if job.error is not None:
            self.message = job.error
            self.app.services.warn(job.error)
            return
        self.on_done(job.result)
        if self.app.top is self:
            self.app.pop()

    def draw(self, frame: Frame) -> None:
        ui.clear(frame, ui.BACKGROUND)
        w, h = frame.width, frame.height
        text = frame.text
        text.draw("Make a chart from a music file", w * 0.05, h * 0.05, int(h * 0.05), ui.TEXT)
        text.draw("Path of an OGG, MP3, WAV or FLAC file:", w * 0.05, h * 0.2, int(h * 0.035), ui.DIM)
        box_x, box_y, box_w, box_h = w * 0.05, h * 0.27, w * 0.9, h * 0.08
        ui.rect(frame, box_x, box_y, box_w, box_h, ui.HIGHLIGHT)
        size = int(box_h * 0.55)
        room = box_w * 0.96
        shown = text.fit(self.text, size, room - text.measure("|", size)[0], cut="start")  # the file name stays
        cursor = "|" if self.job is None and int(self.t * 2) % 2 == 0 else ""
        text.draw(shown + cursor, box_x + box_w * 0.02, box_y + box_h / 2, size, ui.TEXT, anchor="midleft",
                  max_width=room, cut="start")
        if self.job is not None:
            self._draw_progress(frame, *self.job.progress)
        if self.message:
            size = int(h * 0.03)
            for i, line in enumerate(self._wrap(frame, self.message, size, w * 0.9)):
                text.draw(line, w / 2, h * 0.6 + i * size * 1.3, size, ui.WARN, anchor="midtop", max_width=w * 0.9)
        text.draw(f"Songs are saved in {self.out_dir}", w / 2, h * 0.82, int(h * 0.026), ui.DIM,
                  anchor="center", max_width=w * 0.96, cut="start")
        hint = "Esc cancel" if self.job is not None else "Enter make the chart   Ctrl+V paste   Esc back"
        text.draw(hint, w / 2, h * 0.94, int(h * 0.03), ui.DIM, anchor="center", max_width=w * 0.98)

    def _draw_progress(self, frame: Frame, done: float, what: str) -> None:
        w, h = frame.width, frame.height
        x, y, bar_w, bar_h = w * 0.05, h * 0.45, w * 0.9, h * 0.05
        ui.rect(frame, x, y, bar_w, bar_h, (0.15, 0.16, 0.25, 1.0))
        if done > 0:
            ui.rect(frame, x, y, bar_w * min(done, 1.0), bar_h, ui.ACCENT)
        label = f"{self.job.path.name}: {what}... {done * 100:.0f}%"
        frame.text.draw(label, w / 2, y + bar_h * 1.4, int(h * 0.035), ui.TEXT, anchor="midtop", max_width=bar_w,
                        cut="start")

    @staticmethod
    def _wrap(frame: Frame, line: str, size: int, width: float, max_lines: int = 3) -> list[str]:
        """``line`` broken at spaces into lines that fit ``width`` pixels (a word too long is cut at its start)."""
        lines: list[str] = []
        for word in line[:MAX_CHARS].split(" "):  # three lines never hold more
            if len(lines) > max_lines:  # the rest is not shown: do not lay it out
                break
            joined = f"{lines[-1]} {word}" if lines else word
            if lines and frame.text.measure(joined, size)[0] <= width:
                lines[-1] = joined
            else:
                lines.append(word)
        lines = [frame.text.fit(part, size, width, cut="start") for part in lines]
        return lines[:max_lines]
