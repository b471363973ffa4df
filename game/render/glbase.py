"""The base of every GL object: the counting GL proxy, what an object needs of its owner, and ``GLObject``.

``RenderContext`` is the one owner; the wrappers (buffers, textures, programs, ...) see it only through
``GLOwner``, so they import nothing of the context and the render package has no import cycle.
"""

from __future__ import annotations

from collections import Counter
from typing import ClassVar, Protocol

import numpy as np
from OpenGL import GL

__all__ = ["CountingGL", "GLObject", "GLOwner", "first_name"]


class CountingGL:
    """Proxy for ``OpenGL.GL``: gl* functions are wrapped to count calls by name; constants pass through."""

    def __init__(self) -> None:
        self.counts: Counter[str] = Counter()

    def __getattr__(self, name: str) -> object:
        target = getattr(GL, name)
        if name.startswith("gl") and callable(target):
            counts = self.counts

            def call(*args: object, _fn=target, _name=name) -> object:
                counts[_name] += 1
                return _fn(*args)

            target = call
        setattr(self, name, target)  # later lookups skip __getattr__
        return target


class GLOwner(Protocol):
    """What a GL object asks of the context that made it (its calls, its registry, its state cache)."""

    gl: CountingGL
    debug: bool
    max_texture_size: int

    def track(self, obj: GLObject) -> None: ...

    def forget(self, obj: GLObject) -> None: ...

    def use_program(self, program: object | None) -> None: ...

    def bind_vertex_array(self, glo: int) -> None: ...

    def bind_buffer(self, target: int, glo: int) -> None: ...

    def bind_texture(self, unit: int, target: int, glo: int) -> None: ...

    def bind_framebuffer(self, glo: int) -> None: ...

    def invalidate_framebuffer_binding(self) -> None: ...

    def depth_mask(self, write: bool) -> None: ...

    def set_viewport(self, rect: tuple[int, int, int, int]) -> None: ...


def first_name(generated: object) -> int:
    """The single id from a glGen* result (PyOpenGL returns a scalar or a 1-element array)."""
    return int(np.ravel(generated)[0])


class GLObject:
    """A GL object name owned by one context; ``release()`` deletes it exactly once."""

    kind: ClassVar[str] = "object"

    def __init__(self, ctx: GLOwner, glo: int, label: str = ""):
        self.ctx = ctx
        self.glo = int(glo)
        self.label = label
        self.released = False
        ctx.track(self)

    def release(self) -> None:
        """Delete the GL object (idempotent) and tell the context."""
        if self.released:
            return
        self._delete()
        self.released = True
        self.ctx.forget(self)

    def _delete(self) -> None:
        raise NotImplementedError

    def __repr__(self) -> str:
        state = " released" if self.released else ""
        return f"<{type(self).__name__} {self.kind} #{self.glo} {self.label!r}{state}>"
