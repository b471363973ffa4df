"""GL enum tables and small pure helpers: texture formats, vertex layouts, uniform kinds.

Kept free of GL calls so the parsing rules (``"3f 2f /i"``) can be tested without a context.
"""

from __future__ import annotations

import re
from typing import NamedTuple

import numpy as np
from OpenGL import GL


class TextureFormat(NamedTuple):
    """How a (components, dtype) texel is stored and uploaded."""

    internal: int
    pixel_format: int
    pixel_type: int
    dtype: np.dtype


_PIXEL_FORMATS = (GL.GL_RED, GL.GL_RG, GL.GL_RGB, GL.GL_RGBA)
_INTERNAL = {
    "u1": (GL.GL_R8, GL.GL_RG8, GL.GL_RGB8, GL.GL_RGBA8),
    "f2": (GL.GL_R16F, GL.GL_RG16F, GL.GL_RGB16F, GL.GL_RGBA16F),
    "f4": (GL.GL_R32F, GL.GL_RG32F, GL.GL_RGB32F, GL.GL_RGBA32F),
}
# f2 textures are uploaded from float32 data; the driver converts to half floats.
_UPLOAD = {"u1": (GL.GL_UNSIGNED_BYTE, "u1"), "f2": (GL.GL_FLOAT, "f4"), "f4": (GL.GL_FLOAT, "f4")}


def texture_format(components: int, dtype: str) -> TextureFormat:
    """The GL formats for a colour texture of 1-4 ``components`` of ``dtype`` ("u1", "f2", "f4")."""
    if dtype not in _INTERNAL:
        raise ValueError(f"texture dtype must be one of {sorted(_INTERNAL)}, got {dtype!r}")
    if not 1 <= components <= 4:
        raise ValueError(f"texture components must be 1..4, got {components}")
    pixel_type, upload = _UPLOAD[dtype]
    return TextureFormat(_INTERNAL[dtype][components - 1], _PIXEL_FORMATS[components - 1], pixel_type,
                         np.dtype(upload))


DEPTH_FORMATS = {
    "depth24": TextureFormat(GL.GL_DEPTH_COMPONENT24, GL.GL_DEPTH_COMPONENT, GL.GL_FLOAT, np.dtype("f4")),
    "depth32f": TextureFormat(GL.GL_DEPTH_COMPONENT32F, GL.GL_DEPTH_COMPONENT, GL.GL_FLOAT, np.dtype("f4")),
}

RENDERBUFFER_FORMATS = {
    "rgba8": GL.GL_RGBA8,
    "rgb8": GL.GL_RGB8,
    "rgba16f": GL.GL_RGBA16F,
    "depth24": GL.GL_DEPTH_COMPONENT24,
    "depth32f": GL.GL_DEPTH_COMPONENT32F,
    "depth24_stencil8": GL.GL_DEPTH24_STENCIL8,
}

FILTERS = {
    "nearest": (GL.GL_NEAREST, GL.GL_NEAREST),
    "linear": (GL.GL_LINEAR, GL.GL_LINEAR),
    "mipmap": (GL.GL_LINEAR_MIPMAP_LINEAR, GL.GL_LINEAR),
}

WRAPS = {
    "clamp": GL.GL_CLAMP_TO_EDGE,
    "repeat": GL.GL_REPEAT,
    "mirror": GL.GL_MIRRORED_REPEAT,
    "border": GL.GL_CLAMP_TO_BORDER,
}


class AttribFormat(NamedTuple):
    """One vertex attribute of a layout: ``components`` values of ``gl_type`` at ``offset`` bytes."""

    components: int
    gl_type: int
    normalized: bool
    integer: bool  # uploaded with glVertexAttribIPointer (ivec/uvec inputs)
    offset: int


class VertexLayout(NamedTuple):
    """A parsed layout string: the attributes, the byte stride and the instance divisor."""

    attributes: tuple[AttribFormat, ...]
    stride: int
    divisor: int


# token -> (gl type, bytes per component, normalized, integer); "x" is padding
_ATTRIB_TYPES = {
    "f": (GL.GL_FLOAT, 4, False, False),
    "i": (GL.GL_INT, 4, False, True),
    "u": (GL.GL_UNSIGNED_INT, 4, False, True),
    "nu1": (GL.GL_UNSIGNED_BYTE, 1, True, False),
    "x": (None, 1, False, False),
}
_TOKEN = re.compile(r"^(\d*)(f|i|u|nu1|x)$")


def parse_layout(layout: str) -> VertexLayout:
    """Parse a layout such as ``"3f 3f 2f"`` or ``"2f 4nu1 8x /i"`` (``/i`` = one value per instance).

    Tokens: ``Nf`` float32, ``Ni``/``Nu`` int32/uint32 (integer inputs), ``Nnu1`` normalised bytes,
    ``Nx`` N padding bytes (no attribute).
    """
    tokens = layout.split()
    divisor = 0
    if tokens and tokens[-1] in ("/i", "/v"):
        divisor = 1 if tokens.pop() == "/i" else 0
    attributes: list[AttribFormat] = []
    offset = 0
    for token in tokens:
        match = _TOKEN.match(token)
        if match is None:
            raise ValueError(f"bad vertex layout token {token!r} in {layout!r}")
        count = int(match.group(1) or 1)
        gl_type, nbytes, normalized, integer = _ATTRIB_TYPES[match.group(2)]
        if gl_type is not None:
            if not 1 <= count <= 4:
                raise ValueError(f"attribute {token!r} in {layout!r} must have 1-4 components")
            attributes.append(AttribFormat(count, gl_type, normalized, integer, offset))
        offset += count * nbytes
    if not attributes:
        raise ValueError(f"vertex layout {layout!r} names no attribute")
    return VertexLayout(tuple(attributes), offset, divisor)


class UniformKind(NamedTuple):
    """How a uniform of one GL type is set: ``"f"``, ``"i"``, ``"u"`` vectors or ``"m"`` square matrices."""

    family: str
    components: int  # vector length, or matrix order for "m"


_SAMPLER_TYPES = (
    "SAMPLER_1D", "SAMPLER_2D", "SAMPLER_3D", "SAMPLER_CUBE", "SAMPLER_1D_SHADOW", "SAMPLER_2D_SHADOW",
    "SAMPLER_1D_ARRAY", "SAMPLER_2D_ARRAY", "SAMPLER_2D_ARRAY_SHADOW", "SAMPLER_CUBE_SHADOW",
    "SAMPLER_2D_MULTISAMPLE", "SAMPLER_BUFFER", "SAMPLER_2D_RECT", "INT_SAMPLER_2D", "INT_SAMPLER_3D",
    "UNSIGNED_INT_SAMPLER_2D", "UNSIGNED_INT_SAMPLER_3D",
)

UNIFORM_KINDS: dict[int, UniformKind] = {
    GL.GL_FLOAT: UniformKind("f", 1),
    GL.GL_FLOAT_VEC2: UniformKind("f", 2),
    GL.GL_FLOAT_VEC3: UniformKind("f", 3),
    GL.GL_FLOAT_VEC4: UniformKind("f", 4),
    GL.GL_INT: UniformKind("i", 1),
    GL.GL_INT_VEC2: UniformKind("i", 2),
    GL.GL_INT_VEC3: UniformKind("i", 3),
    GL.GL_INT_VEC4: UniformKind("i", 4),
    GL.GL_UNSIGNED_INT: UniformKind("u", 1),
    GL.GL_BOOL: UniformKind("i", 1),
    GL.GL_BOOL_VEC2: UniformKind("i", 2),
    GL.GL_BOOL_VEC3: UniformKind("i", 3),
    GL.GL_BOOL_VEC4: UniformKind("i", 4),
    GL.GL_FLOAT_MAT2: UniformKind("m", 2),
    GL.GL_FLOAT_MAT3: UniformKind("m", 3),
    GL.GL_FLOAT_MAT4: UniformKind("m", 4),
    **{getattr(GL, "GL_" + name): UniformKind("i", 1) for name in _SAMPLER_TYPES},
}

# names of the GL vector setters, indexed [family][components]; resolved through the counting GL proxy
UNIFORM_VECTOR_SETTERS = {
    family: (None, *(f"glUniform{n}{suffix}v" for n in range(1, 5)))
    for family, suffix in (("f", "f"), ("i", "i"), ("u", "ui"))
}
UNIFORM_DTYPES = {"f": np.float32, "i": np.int32, "u": np.uint32, "m": np.float32}

QUERY_TARGETS = {
    "time_elapsed": GL.GL_TIME_ELAPSED,
    "samples_passed": GL.GL_SAMPLES_PASSED,
    "any_samples_passed": GL.GL_ANY_SAMPLES_PASSED,
    "primitives_generated": GL.GL_PRIMITIVES_GENERATED,
}

INDEX_TYPES = {np.dtype("u1"): GL.GL_UNSIGNED_BYTE, np.dtype("u2"): GL.GL_UNSIGNED_SHORT,
               np.dtype("u4"): GL.GL_UNSIGNED_INT}
