"""The effect registry: effect name -> ``"module:Class"``, imported only when a stage asks for the effect.

Lazy imports keep a stage that uses one effect independent of the others' modules (and their shaders). A
name that is not registered, or whose module is missing, raises ``EffectError`` naming the effect.
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from game.render.context import RenderContext
    from game.render.effects.base import Effect

__all__ = ["EffectError", "create_effect", "effect_class", "effect_names", "effect_table"]


class EffectError(Exception):
    """An effect cannot be made: unknown name, missing module, or parameters it refuses."""


def effect_table() -> dict[str, str]:
    """Every registered effect: name -> ``"package.module:ClassName"`` (a fresh dict each call)."""
    return {
        "phong": "game.render.effects.phong:PhongEffect",
        "toon": "game.render.effects.toon:ToonEffect",
        "shadow": "game.render.effects.shadow:ShadowEffect",
    }


def effect_names() -> tuple[str, ...]:
    """The registered effect names."""
    return tuple(effect_table())


def effect_class(name: str) -> type[Effect]:
    """Import and return the class registered as ``name``."""
    table = effect_table()
    if name not in table:
        raise EffectError(f"unknown effect {name!r}; registered effects: {', '.join(table)}")
    module_name, _, class_name = table[name].partition(":")
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        # the effect's own module (or a package above it) is absent, not something it imports
        if exc.name is not None and (module_name + ".").startswith(exc.name + "."):
            raise EffectError(f"effect {name!r}: its module {module_name} is not available") from exc
        raise EffectError(f"effect {name!r}: module {module_name} needs {exc.name!r}, which is missing"
                          ) from exc
    cls = getattr(module, class_name, None)
    if cls is None:
        raise EffectError(f"effect {name!r}: module {module_name} defines no class {class_name}")
    return cls


def create_effect(ctx: RenderContext, name: str, params: Mapping[str, Any] | None = None) -> Effect:
    """An instance of effect ``name`` with ``params``; a refused parameter becomes an EffectError."""
    cls = effect_class(name)
    try:
        return cls(ctx, dict(params or {}))
    except ValueError as exc:  # effects report bad parameters as ValueError
        text = str(exc)
        prefix = "" if text.startswith(f"{name} effect") else f"effect {name!r}: "
        raise EffectError(f"{prefix}{text}") from exc
