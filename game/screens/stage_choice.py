"""Which stage a play shows, and opening it for drawing.

The choice, in order: ``--stage`` (or the song select's pick), the song's own stage (``#CAM2DANCESTAGE``
in its .ssc), the settings' ``default_stage``; ``--no-stage`` shows none. A stage that is unknown or fails
to load gives one line naming its file (or the stage folders) and the problem; the play goes on with the
plain background.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from game.stages import BUNDLED_STAGES, BrokenStage, StageDescriptor, StageError, find_stage, scan_stages

if TYPE_CHECKING:
    from game.chart.song import Song
    from game.render.context import RenderContext
    from game.render.stage_renderer import StageRenderer

FALLBACK_NOTE = "playing on the plain background"


def stage_dirs(extra: Sequence[Path] = ()) -> list[Path]:
    """The bundled stages first, then every ``--stages-dir`` given."""
    return [BUNDLED_STAGES, *extra]


@dataclass
class StageChoice:
    """The stage folders, the default stage and an optional override, shared by every play of a run."""

    dirs: list[Path] = field(default_factory=stage_dirs)
    default: str = "simple"
    override: str | None = None
    off: bool = False  # --no-stage: the plain background unless the player picks a stage
    _scan: tuple[list[StageDescriptor], list[BrokenStage]] | None = field(default=None, init=False, repr=False)

    def name_for(self, song: Song) -> str | None:
        """The stage a play of ``song`` asks for (None: no stage)."""
        if self.off:
            return None
        return self.override or song.stage or self.default

    def _scanned(self) -> tuple[list[StageDescriptor], list[BrokenStage]]:
        if self._scan is None:  # scanned once a run: song select cycles through this list
            self._scan = scan_stages(self.dirs)
        return self._scan

    def names(self) -> list[str]:
        """Names of the stages that parsed, in folder order."""
        return [stage.name for stage in self._scanned()[0]]

    def title(self, name: str | None) -> str | None:
        """The stage's display title, or None when no stage has that name."""
        return next((s.title for s in self._scanned()[0] if s.name == name), None)

    def cycle(self, name: str | None, step: int) -> str | None:
        """The stage ``step`` places after ``name`` in :meth:`names` (wrapping); ``name`` if there is none."""
        names = self.names()
        if not names:
            return name
        index = names.index(name) if name in names else (-1 if step > 0 else 0)
        return names[(index + step) % len(names)]

    def problems(self) -> list[str]:
        """One line per broken stage file or missing stage folder."""
        return [f"{item.path}: {item.reason}" for item in self._scanned()[1]]


def open_stage(ctx: RenderContext, name: str, dirs: Sequence[Path],
               overrides: Mapping[str, Mapping[str, Any]] | None = None) -> tuple[StageRenderer | None, str | None]:
    """A renderer for stage ``name``, or None and one line saying which file failed and why.

    ``overrides`` maps an effect name to parameters replacing the stage's own (the graphics settings).
    """
    from game.render.stage_renderer import StageRenderer

    try:
        descriptor = find_stage(name, dirs)
    except StageError as exc:
        return None, f"stage {name!r}: {first_line(exc)}; {FALLBACK_NOTE}"
    try:
        return StageRenderer(ctx, descriptor,
                             effect_params_override=(overrides or {}).get(descriptor.effect)), None
    except Exception as exc:  # noqa: BLE001 - a broken model, shader or effect must not stop the song
        return None, f"{descriptor.path}: stage {name!r} cannot be drawn: {first_line(exc)}; {FALLBACK_NOTE}"


def first_line(exc: BaseException) -> str:
    """The headline of an error (shader errors append the compiler log)."""
    text = str(exc).strip() or type(exc).__name__
    return text.splitlines()[0]
