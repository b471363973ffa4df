"""GL object wrappers owned by a RenderContext: buffers, vertex arrays, meshes, queries (the base: glbase).

Every wrapper registers itself with its context on creation and unregisters on ``release()``, so the
context can count objects and release whatever is left. All GL calls go through ``ctx.gl`` (the counting
proxy) so a frame's calls can be reported.
"""

from __future__ import annotations

import ctypes
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Protocol

import numpy as np
from OpenGL import GL
from OpenGL.raw.GL.VERSION.GL_3_3 import glGetQueryObjectui64v as raw_query_result64

from game.render.glbase import GLObject, GLOwner, first_name
from game.render.gltypes import INDEX_TYPES, QUERY_TARGETS, parse_layout

if TYPE_CHECKING:
    from game.render.program import Program

__all__ = ["Buffer", "GLObject", "Mesh", "MeshOwner", "Query", "VertexArray", "first_name"]


class MeshOwner(GLOwner, Protocol):
    """A mesh also asks its owner for buffers and a vertex array."""

    def buffer(self, data: np.ndarray | bytes | None = None, reserve: int = 0, dynamic: bool = False,
               label: str = "") -> Buffer: ...

    def vertex_array(self, program: Program, content: Sequence[tuple], index_buffer: Buffer | None = None,
                     index_dtype: str = "u4", mode: int = GL.GL_TRIANGLES, label: str = "") -> VertexArray: ...



class Buffer(GLObject):
    """A buffer object. Uploads bind GL_COPY_WRITE_BUFFER so they never disturb a vertex array's state."""

    kind = "buffer"
    _EDIT = GL.GL_COPY_WRITE_BUFFER

    def __init__(self, ctx: GLOwner, data: np.ndarray | bytes | None = None, reserve: int = 0,
                 dynamic: bool = False, label: str = ""):
        super().__init__(ctx, first_name(ctx.gl.glGenBuffers(1)), label)
        self.usage = GL.GL_DYNAMIC_DRAW if dynamic else GL.GL_STATIC_DRAW
        self.capacity = 0  # bytes of storage
        self.size = 0  # bytes of meaningful data
        if data is not None:
            self.write(data)
        elif reserve:
            self._allocate(reserve, None)

    def _allocate(self, nbytes: int, data: np.ndarray | None) -> None:
        self.ctx.bind_buffer(self._EDIT, self.glo)
        self.ctx.gl.glBufferData(self._EDIT, nbytes, data, self.usage)
        self.capacity = nbytes

    def write(self, data: np.ndarray | bytes, offset: int = 0) -> None:
        """Write ``data`` at ``offset``; storage is (re)allocated when it does not fit."""
        arr = _as_bytes_array(data)
        end = offset + arr.nbytes
        if end > self.capacity:
            if offset:
                raise ValueError(f"buffer {self.label!r}: write of {arr.nbytes} bytes at {offset} overflows "
                                 f"its {self.capacity} bytes")
            self._allocate(arr.nbytes, arr)
        elif arr.nbytes:
            self.ctx.bind_buffer(self._EDIT, self.glo)
            self.ctx.gl.glBufferSubData(self._EDIT, offset, arr.nbytes, arr)
        self.size = max(self.size, end) if offset else arr.nbytes

    def orphan_write(self, data: np.ndarray | bytes) -> None:
        """Replace the contents with new storage of the data's size (the GPU may still read the old one):
        one glBufferData call that orphans and uploads."""
        arr = _as_bytes_array(data)
        self._allocate(arr.nbytes, arr)
        self.size = arr.nbytes

    def read(self) -> bytes:
        """The first ``size`` bytes (for tests and debugging; stalls the pipeline)."""
        self.ctx.bind_buffer(self._EDIT, self.glo)
        return bytes(self.ctx.gl.glGetBufferSubData(self._EDIT, 0, self.size))

    def _delete(self) -> None:
        self.ctx.gl.glDeleteBuffers(1, [self.glo])


def _as_bytes_array(data: np.ndarray | bytes) -> np.ndarray:
    if isinstance(data, bytes | bytearray | memoryview):
        return np.frombuffer(data, dtype=np.uint8)
    return np.ascontiguousarray(data)


class VertexArray(GLObject):
    """Attribute bindings of buffers to one program's inputs, plus an optional index buffer.

    ``content`` is a sequence of ``(buffer, layout, *attribute_names)``; see ``gltypes.parse_layout``.
    Names the program does not use (optimised out) are skipped, so one layout serves several programs.
    """

    kind = "vertex_array"

    def __init__(self, ctx: GLOwner, program: Program, content: Sequence[tuple], index_buffer:
                 Buffer | None = None, index_dtype: str = "u4", mode: int = GL.GL_TRIANGLES, label: str = ""):
        super().__init__(ctx, first_name(ctx.gl.glGenVertexArrays(1)), label)
        self.program = program
        self.mode = mode
        self.index_buffer = index_buffer
        self.index_type = INDEX_TYPES[np.dtype(index_dtype)]
        self.index_size = np.dtype(index_dtype).itemsize
        self.vertex_count = 0
        gl = ctx.gl
        ctx.bind_vertex_array(self.glo)
        for buffer, layout, *names in content:
            parsed = parse_layout(layout)
            if len(names) != len(parsed.attributes):
                raise ValueError(f"vertex array {label!r}: layout {layout!r} has {len(parsed.attributes)} "
                                 f"attributes but {len(names)} names")
            if not parsed.divisor and not self.vertex_count:
                self.vertex_count = buffer.size // parsed.stride
            gl.glBindBuffer(GL.GL_ARRAY_BUFFER, buffer.glo)
            for name, attr in zip(names, parsed.attributes, strict=True):
                location = program.attributes.get(name)
                if location is None:
                    continue
                gl.glEnableVertexAttribArray(location)
                pointer = ctypes.c_void_p(attr.offset)
                if attr.integer:
                    gl.glVertexAttribIPointer(location, attr.components, attr.gl_type, parsed.stride, pointer)
                else:
                    gl.glVertexAttribPointer(location, attr.components, attr.gl_type, attr.normalized,
                                             parsed.stride, pointer)
                gl.glVertexAttribDivisor(location, parsed.divisor)
        if index_buffer is not None:
            gl.glBindBuffer(GL.GL_ELEMENT_ARRAY_BUFFER, index_buffer.glo)
            self.vertex_count = index_buffer.size // self.index_size
        ctx.bind_vertex_array(0)
        gl.glBindBuffer(GL.GL_ARRAY_BUFFER, 0)

    def render(self, mode: int | None = None, vertices: int | None = None, first: int = 0,
               instances: int = 1) -> None:
        """Draw with the vertex array's program: ``vertices`` from ``first`` (default: all), instanced."""
        ctx = self.ctx
        ctx.use_program(self.program)
        ctx.bind_vertex_array(self.glo)
        mode = self.mode if mode is None else mode
        count = self.vertex_count - first if vertices is None else vertices
        if self.index_buffer is not None:
            offset = ctypes.c_void_p(first * self.index_size)
            if instances == 1:
                ctx.gl.glDrawElements(mode, count, self.index_type, offset)
            else:
                ctx.gl.glDrawElementsInstanced(mode, count, self.index_type, offset, instances)
        elif instances == 1:
            ctx.gl.glDrawArrays(mode, first, count)
        else:
            ctx.gl.glDrawArraysInstanced(mode, first, count, instances)

    def _delete(self) -> None:
        self.ctx.gl.glDeleteVertexArrays(1, [self.glo])


def interleave(attributes: Mapping[str, np.ndarray], label: str = "") -> tuple[np.ndarray, list[int]]:
    """(vertices, floats per attribute): the attributes side by side as float32 rows, as a Mesh holds them."""
    columns = [np.asarray(a, dtype=np.float32) for a in attributes.values()]
    columns = [c[:, None] if c.ndim == 1 else c.reshape(c.shape[0], -1) for c in columns]
    if any(c.shape[0] != columns[0].shape[0] for c in columns):
        raise ValueError(f"mesh {label!r}: attribute arrays differ in length")
    return np.hstack(columns), [c.shape[1] for c in columns]


class Mesh:
    """Vertex attributes from numpy arrays, interleaved into one float32 buffer, plus optional indices.

    ``attributes`` maps shader input names to (N,) or (N, k) arrays (e.g. trimesh ``vertices``,
    ``vertex_normals``); ``indices`` is any integer array (e.g. trimesh ``faces``), stored as uint32.
    A vertex array is made per program on first ``render(program)``. A ``dynamic`` mesh takes new vertex
    data every frame through ``write`` (same attributes and count; the triangles stay).
    """

    def __init__(self, ctx: MeshOwner, attributes: Mapping[str, np.ndarray],
                 indices: np.ndarray | None = None, mode: int = GL.GL_TRIANGLES, label: str = "",
                 dynamic: bool = False):
        if not attributes:
            raise ValueError(f"mesh {label!r}: no vertex attributes")
        self.ctx = ctx
        self.label = label
        self.mode = mode
        self.dynamic = dynamic
        self.names = tuple(attributes)
        rows, widths = interleave(attributes, label)
        self.layout = " ".join(f"{width}f" for width in widths)
        self.floats = sum(widths)  # per vertex
        ends = np.cumsum(widths).tolist()
        # where each attribute lies in a vertex row
        self.columns = {name: slice(end - width, end) for name, width, end in zip(self.names, widths, ends,
                                                                                   strict=True)}
        self.vertex_count = count = len(rows)
        self.vertices = ctx.buffer(rows, dynamic=dynamic, label=f"{label}:vertices")
        self.indices: Buffer | None = None
        if indices is not None:
            flat = np.ascontiguousarray(indices, dtype=np.uint32).ravel()
            if flat.size and int(flat.max()) >= count:
                raise ValueError(f"mesh {label!r}: index {int(flat.max())} out of range for {count} vertices")
            self.indices = ctx.buffer(flat, label=f"{label}:indices")
        self._arrays: dict[Program, VertexArray] = {}

    def write(self, attributes: Mapping[str, np.ndarray]) -> None:
        """New vertex data for a dynamic mesh: the same attribute names, shapes and vertex count."""
        if tuple(attributes) != self.names:
            raise ValueError(f"mesh {self.label!r}: write of {tuple(attributes)}, made with {self.names}")
        rows, widths = interleave(attributes, self.label)
        layout = " ".join(f"{width}f" for width in widths)
        if len(rows) != self.vertex_count or layout != self.layout:
            raise ValueError(f"mesh {self.label!r}: write of {len(rows)} vertices of layout {layout!r}, made with "
                             f"{self.vertex_count} of {self.layout!r}")
        self.write_rows(rows)

    def write_rows(self, rows: np.ndarray) -> None:
        """New vertex data for a dynamic mesh, already interleaved: float32 (vertex_count, floats per vertex)
        in the attribute order the mesh was made with (``columns``; skinning writes into such rows in place).
        New storage each time: the GPU may still be drawing last frame's vertices."""
        if not self.dynamic:
            raise ValueError(f"mesh {self.label!r}: write to a static mesh")
        if rows.dtype != np.float32 or rows.shape != (self.vertex_count, self.floats):
            raise ValueError(f"mesh {self.label!r}: rows of {rows.dtype} {rows.shape}, made with float32 "
                             f"({self.vertex_count}, {self.floats})")
        self.vertices.orphan_write(rows)

    def vertex_array(self, program: Program) -> VertexArray:
        """The (cached) vertex array binding this mesh to ``program``."""
        array = self._arrays.get(program)
        if array is None or array.released:
            content = [(self.vertices, self.layout, *self.names)]
            array = self.ctx.vertex_array(program, content, index_buffer=self.indices, mode=self.mode,
                                          label=f"{self.label}:vao")
            self._arrays[program] = array
        return array

    def render(self, program: Program, instances: int = 1) -> None:
        """Draw the whole mesh with ``program``."""
        self.vertex_array(program).render(instances=instances)

    def release(self) -> None:
        """Release the buffers and every vertex array made for this mesh."""
        for array in self._arrays.values():
            array.release()
        self._arrays.clear()
        self.vertices.release()
        if self.indices is not None:
            self.indices.release()


class Query(GLObject):
    """A GL query ("time_elapsed", "samples_passed", ...): ``with query: draw()`` then ``query.result``."""

    kind = "query"

    def __init__(self, ctx: GLOwner, target: str = "time_elapsed", label: str = ""):
        if target not in QUERY_TARGETS:
            raise ValueError(f"query target must be one of {sorted(QUERY_TARGETS)}, got {target!r}")
        super().__init__(ctx, first_name(ctx.gl.glGenQueries(1)), label)
        self.target = QUERY_TARGETS[target]

    def __enter__(self) -> Query:
        self.ctx.gl.glBeginQuery(self.target, self.glo)
        return self

    def __exit__(self, *exc: object) -> None:
        self.ctx.gl.glEndQuery(self.target)

    @property
    def ready(self) -> bool:
        """Whether the result is available without waiting."""
        return bool(self.ctx.gl.glGetQueryObjectuiv(self.glo, GL.GL_QUERY_RESULT_AVAILABLE))

    @property
    def result(self) -> int:
        """The query's value (nanoseconds, samples, primitives); waits for the GPU."""
        # PyOpenGL's wrapped 64-bit getter has no output type for GL_UNSIGNED_INT64; the raw entry point works
        value = ctypes.c_uint64()
        raw_query_result64(self.glo, GL.GL_QUERY_RESULT, ctypes.byref(value))
        self.ctx.gl.counts["glGetQueryObjectui64v"] += 1
        return int(value.value)

    def _delete(self) -> None:
        self.ctx.gl.glDeleteQueries(1, [self.glo])
