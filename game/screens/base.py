"""The screen protocol and the per-frame drawing bundle every screen receives."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

if TYPE_CHECKING:
    from game.audio.music import MusicPlayer
    from game.config import Settings
    from game.render.batch2d import Batch2D
    from game.render.context import RenderContext
    from game.render.text import TextRenderer
    from game.render.window import Window
    from game.scores import ScoreBook
    from game.services import Services


@dataclass
class Frame:
    """What a screen draws with: the GL context, the 2D batch, text, and the frame size."""

    ctx: RenderContext
    batch: Batch2D
    text: TextRenderer
    width: int
    height: int


class ScreenHost(Protocol):
    """What a screen may ask of the app that runs it (``game.app.App`` is the one host)."""

    window: Window
    services: Services
    stack: list[Screen]

    @property
    def settings(self) -> Settings: ...

    @property
    def music(self) -> MusicPlayer | None: ...

    @property
    def scores(self) -> ScoreBook: ...

    @property
    def top(self) -> Screen | None: ...

    def push(self, screen: Screen) -> None: ...

    def pop(self) -> None: ...

    def replace(self, screen: Screen) -> None: ...

    def notify(self, message: str) -> None: ...


class Screen(Protocol):
    """One layer of the app's screen stack. The app owns the loop; screens never loop."""

    def on_enter(self, app: ScreenHost) -> None: ...

    def on_exit(self) -> None: ...

    def handle(self, event: object) -> None: ...

    def update(self, now: float) -> None:
        """Advance to the app's UI time ``now`` (read once a frame); a play screen reads its song clock."""
        ...

    def draw(self, frame: Frame) -> None: ...
