"""The render subsystem: window, GL context and resources, shader loading, the 2D HUD batch and text.

Names are imported lazily (PEP 562) because importing OpenGL fixes PyOpenGL's platform: the Window must be
able to select EGL for headless runs before any submodule that touches OpenGL is loaded.
"""

from __future__ import annotations

import importlib

__all__ = [
    "Batch2D", "Buffer", "FramebufferError", "Framebuffer", "GLObject", "GLUnavailableError",
    "INSTANCE_DTYPE", "Mesh", "PANEL_ROTATIONS", "Program", "Query", "RenderContext", "Renderbuffer",
    "Shape", "ShaderError", "ShaderLibrary", "TextRenderer", "Texture", "VertexArray", "Window",
    "pack_instances",
]

_HOMES = {
    "Window": "window", "GLUnavailableError": "errors",
    "RenderContext": "context",
    "ShaderError": "shaders", "ShaderLibrary": "shaders",
    "Program": "program",
    "Buffer": "resources", "GLObject": "glbase", "Mesh": "resources", "Query": "resources",
    "VertexArray": "resources",
    "Framebuffer": "textures", "FramebufferError": "textures", "Renderbuffer": "textures",
    "Texture": "textures",
    "Batch2D": "batch2d", "INSTANCE_DTYPE": "batch2d", "PANEL_ROTATIONS": "batch2d", "Shape": "batch2d",
    "pack_instances": "batch2d",
    "TextRenderer": "text",
}


def __getattr__(name: str) -> object:
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"{__name__}.{home}"), name)


def __dir__() -> list[str]:
    return sorted(__all__)
