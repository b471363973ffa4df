"""Input sources: every one yields timestamped panel events (see :mod:`game.input.events`)."""

from game.input.autoplay import AutoplaySource
from game.input.events import InputSource, PanelEvent
from game.input.keyboard import BindingError, KeyBindings, KeyboardSource, key_code, key_name
from game.input.replay import (
    RecordingSource,
    Replay,
    ReplayError,
    ReplayHeader,
    ReplayRecorder,
    ReplaySource,
    load_replay,
)

__all__ = [
    "AutoplaySource",
    "BindingError",
    "InputSource",
    "KeyBindings",
    "KeyboardSource",
    "PanelEvent",
    "RecordingSource",
    "Replay",
    "ReplayError",
    "ReplayHeader",
    "ReplayRecorder",
    "ReplaySource",
    "key_code",
    "key_name",
    "load_replay",
]
