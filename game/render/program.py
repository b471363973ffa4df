"""Linked GLSL programs: compile with file/line errors, introspect inputs, set uniforms by name.

Uniform locations and types are read once at link time, so ``program["u_mvp"] = matrix`` picks the right
glUniform* call. Matrices are given in math convention (``M @ v``, row-major numpy, float64 is fine) and
uploaded transposed as float32. Setting an inactive uniform is a silent no-op (the driver optimised it out);
in a debug context, a name declared nowhere in the sources raises, which catches typos.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np
from OpenGL import GL

from game.render.glbase import CountingGL, GLObject, GLOwner
from game.render.gltypes import UNIFORM_DTYPES, UNIFORM_KINDS, UNIFORM_VECTOR_SETTERS, UniformKind
from game.render.shaders import ExpandedSource, ShaderError, map_log

STAGE_ENUMS = {"vertex": GL.GL_VERTEX_SHADER, "fragment": GL.GL_FRAGMENT_SHADER,
               "geometry": GL.GL_GEOMETRY_SHADER}
_SCALAR_SETTERS = {"f": ("glUniform1f", float), "i": ("glUniform1i", int), "u": ("glUniform1ui", int)}
_SCALARS = (int, float, np.integer, np.floating)


def _text(value: bytes | str) -> str:
    return value.decode("utf-8", errors="replace") if isinstance(value, bytes) else str(value)


def compile_stage(gl: CountingGL, stage: str, source: ExpandedSource, label: str, root: Path | None) -> int:
    """Compile one stage; on failure raise ShaderError naming the original file and line."""
    shader = gl.glCreateShader(STAGE_ENUMS[stage])
    gl.glShaderSource(shader, source.text)
    gl.glCompileShader(shader)
    if gl.glGetShaderiv(shader, GL.GL_COMPILE_STATUS):
        return shader
    log = _text(gl.glGetShaderInfoLog(shader))
    gl.glDeleteShader(shader)
    mapped, first = map_log(log, source, root)
    file, line = first if first is not None else (source.name, None)
    where = str(root / file) if root is not None and not file.startswith("<") else file
    where += f":{line}" if line is not None else ""
    headline = mapped.splitlines()[0].split(": ", 1)[-1] if mapped else "no log"
    raise ShaderError(f"{where}: {stage} shader of program {label!r} failed to compile: {headline}\n{mapped}",
                      file, line, mapped)


def _make_setter(gl: CountingGL, location: int, kind: UniformKind, size: int, name: str) -> Callable:
    """A function uploading a value of one uniform's type (scalars, vectors, arrays, matrices)."""
    n = kind.components
    if kind.family == "m":
        upload = getattr(gl, f"glUniformMatrix{n}fv")

        def set_matrix(value: object) -> None:
            arr = np.ascontiguousarray(value, dtype=np.float32)
            if arr.size % (n * n) or arr.size // (n * n) > size:
                raise ValueError(f"uniform {name!r} expects {size} mat{n}, got shape {arr.shape}")
            upload(location, arr.size // (n * n), GL.GL_TRUE, arr)

        return set_matrix
    if n == 1 and size == 1:
        call_name, convert = _SCALAR_SETTERS[kind.family]
        upload_scalar = getattr(gl, call_name)
        return lambda value: upload_scalar(location, convert(value))
    upload_vector = getattr(gl, UNIFORM_VECTOR_SETTERS[kind.family][n])
    dtype = UNIFORM_DTYPES[kind.family]

    def set_vector(value: object) -> None:
        arr = np.ascontiguousarray(value, dtype=dtype).ravel()
        if arr.size % n or not 0 < arr.size // n <= size:
            raise ValueError(f"uniform {name!r} expects {size} x {n} values, got {arr.size}")
        upload_vector(location, arr.size // n, arr)

    return set_vector


class Program(GLObject):
    """A linked program with cached uniform setters; ``program[name] = value`` sets a uniform."""

    kind = "program"

    def __init__(self, ctx: GLOwner, stages: Mapping[str, ExpandedSource], label: str = "",
                 root: Path | None = None):
        gl = ctx.gl
        shaders: list[int] = []
        try:
            for stage, source in stages.items():
                shaders.append(compile_stage(gl, stage, source, label, root))
            glo = gl.glCreateProgram()
            for shader in shaders:
                gl.glAttachShader(glo, shader)
            gl.glLinkProgram(glo)
            for shader in shaders:
                gl.glDetachShader(glo, shader)
        finally:
            for shader in shaders:
                gl.glDeleteShader(shader)
        if not gl.glGetProgramiv(glo, GL.GL_LINK_STATUS):
            log = _text(gl.glGetProgramInfoLog(glo)).strip()
            gl.glDeleteProgram(glo)
            files = ", ".join(source.name for source in stages.values())
            raise ShaderError(f"program {label!r} ({files}) failed to link: {log}", log=log)
        super().__init__(ctx, glo, label)
        self.declared = frozenset().union(*(source.declared_uniforms() for source in stages.values()))
        self.attributes = self._read_attributes()
        self._setters: dict[str, Callable] = {}
        self._read_uniforms()
        self._last: dict[str, object] = {}

    def _read_attributes(self) -> dict[str, int]:
        gl = self.ctx.gl
        attributes = {}
        for index in range(gl.glGetProgramiv(self.glo, GL.GL_ACTIVE_ATTRIBUTES)):
            name = _text(gl.glGetActiveAttrib(self.glo, index)[0])
            if not name.startswith("gl_"):
                attributes[name] = int(gl.glGetAttribLocation(self.glo, name))
        return attributes

    def _read_uniforms(self) -> None:
        gl = self.ctx.gl
        for index in range(gl.glGetProgramiv(self.glo, GL.GL_ACTIVE_UNIFORMS)):
            raw_name, size, gl_type = gl.glGetActiveUniform(self.glo, index)
            name = _text(raw_name)
            kind = UNIFORM_KINDS.get(int(gl_type))
            location = int(gl.glGetUniformLocation(self.glo, name))
            if kind is None or location < 0:
                continue  # unsupported type, or a member of a uniform block
            base = name[:-3] if name.endswith("[0]") else name
            self._setters[base] = _make_setter(gl, location, kind, int(size), base)

    @property
    def uniforms(self) -> frozenset[str]:
        """Names of the active (settable) uniforms."""
        return frozenset(self._setters)

    def set(self, name: str, value: object) -> None:
        """Set uniform ``name``; binds the program. A value equal to the one last set skips the GL call
        (scalars and tuples compared as they are, arrays by dtype, shape and bytes): items sharing a
        material or an identity model matrix cost no uniform calls after the first."""
        setter = self._setters.get(name)
        if setter is None:
            if self.ctx.debug and name not in self.declared:
                raise ShaderError(f"program {self.label!r} declares no uniform {name!r} "
                                  f"(declared: {', '.join(sorted(self.declared)) or 'none'})")
            return
        # keys lead with the value's type: comparing a tuple key with a numpy scalar one never reaches numpy
        if isinstance(value, _SCALARS) or (isinstance(value, tuple) and all(isinstance(v, _SCALARS) for v in value)):
            key = (type(value), value)
        else:
            array = np.asarray(value)
            key = (np.ndarray, array.dtype.str, array.shape, array.tobytes())
        if self._last.get(name) == key:
            return
        self.ctx.use_program(self)
        setter(value)
        self._last[name] = key

    __setitem__ = set

    def update(self, values: Mapping[str, object]) -> None:
        """Set several uniforms."""
        for name, value in values.items():
            self.set(name, value)

    def _delete(self) -> None:
        self.ctx.gl.glDeleteProgram(self.glo)
