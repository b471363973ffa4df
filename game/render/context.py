"""RenderContext: the one owner of GL objects, a small GL state cache, and per-frame GL call counts.

The context wraps whatever GL context is current (the Window makes one). Every buffer, vertex array,
texture, renderbuffer, framebuffer, program and query is created here and released either by its owner or
by ``release_all()``; ``stats()`` shows created/released counts per kind. Several RenderContexts may share
one GL context (tests do), each counting its own objects.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from OpenGL import GL

from game.paths import SHADERS
from game.render.errors import GL_NEEDED, GLVersionError, check_gl_version
from game.render.glbase import CountingGL, GLObject
from game.render.gltypes import texture_format
from game.render.program import Program
from game.render.resources import Buffer, Mesh, Query, VertexArray
from game.render.shaders import ExpandedSource, ShaderLibrary
from game.render.textures import Framebuffer, Renderbuffer, ScreenFramebuffer, Texture, depth_format

DEFAULT_SHADER_DIR = SHADERS
KINDS = ("buffer", "vertex_array", "texture", "renderbuffer", "framebuffer", "program", "query")
STRAIGHT_ALPHA = (GL.GL_SRC_ALPHA, GL.GL_ONE_MINUS_SRC_ALPHA, GL.GL_ONE, GL.GL_ONE_MINUS_SRC_ALPHA)
_DEFAULT_OFF = (GL.GL_DEPTH_TEST, GL.GL_CULL_FACE, GL.GL_SCISSOR_TEST, GL.GL_STENCIL_TEST)


class RenderContext:
    """Creates, tracks and releases GL objects; caches bindings and capabilities to skip redundant calls."""

    def __init__(self, shader_dir: Path | str | None = None, debug: bool = False,
                 screen_size: tuple[int, int] | None = None):
        self.gl = CountingGL()
        self.debug = debug
        self.shaders = ShaderLibrary(shader_dir or DEFAULT_SHADER_DIR)
        self.info = {key: (GL.glGetString(enum) or b"").decode(errors="replace") for key, enum in (
            ("vendor", GL.GL_VENDOR), ("renderer", GL.GL_RENDERER), ("version", GL.GL_VERSION),
            ("glsl", GL.GL_SHADING_LANGUAGE_VERSION))}
        check_gl_version(self.info["version"], self.info["renderer"])  # before asking GL 3.0's GL_MAJOR_VERSION
        self.version = (int(GL.glGetIntegerv(GL.GL_MAJOR_VERSION)),
                        int(GL.glGetIntegerv(GL.GL_MINOR_VERSION)))
        if self.version < GL_NEEDED:
            raise GLVersionError(self.info["version"], self.info["renderer"])
        self.max_texture_size = int(GL.glGetIntegerv(GL.GL_MAX_TEXTURE_SIZE))  # pixels a side, read once
        if screen_size is None:
            screen_size = tuple(int(v) for v in GL.glGetIntegerv(GL.GL_VIEWPORT)[2:4])
        self.screen = ScreenFramebuffer(self, screen_size)
        self._live: dict[GLObject, None] = {}  # insertion-ordered set
        self._created: Counter[str] = Counter()
        self._released: Counter[str] = Counter()
        self.reset_state()

    # ---- object factories -------------------------------------------------------------------------------

    def buffer(self, data: np.ndarray | bytes | None = None, reserve: int = 0, dynamic: bool = False,
               label: str = "") -> Buffer:
        """A buffer filled with ``data`` or with ``reserve`` bytes of storage."""
        return Buffer(self, data, reserve, dynamic, label)

    def vertex_array(self, program: Program, content: Sequence[tuple], index_buffer: Buffer | None = None,
                     index_dtype: str = "u4", mode: int = GL.GL_TRIANGLES, label: str = "") -> VertexArray:
        """Bind ``(buffer, "3f 2f", "in_pos", "in_uv")`` entries to ``program``'s inputs."""
        return VertexArray(self, program, content, index_buffer, index_dtype, mode, label)

    def mesh(self, attributes: Mapping[str, np.ndarray], indices: np.ndarray | None = None,
             mode: int = GL.GL_TRIANGLES, label: str = "", dynamic: bool = False) -> Mesh:
        """A drawable mesh from numpy arrays keyed by shader input name (``dynamic``: rewritten per frame)."""
        return Mesh(self, attributes, indices, mode, label, dynamic)

    def texture2d(self, size: tuple[int, int], components: int = 4, dtype: str = "u1",
                  data: np.ndarray | None = None, filter: str = "linear", wrap: str = "clamp",
                  label: str = "") -> Texture:
        """A 2D colour texture; ``data`` is (h, w, c), row 0 first."""
        return Texture(self, size, texture_format(components, dtype), components, data, filter, wrap,
                       label=label)

    def texture1d(self, width: int, components: int = 4, dtype: str = "u1", data: np.ndarray | None = None,
                  filter: str = "linear", wrap: str = "clamp", label: str = "") -> Texture:
        """A 1D texture, e.g. a toon shading ramp."""
        return Texture(self, (width,), texture_format(components, dtype), components, data, filter, wrap,
                       label=label)

    def depth_texture(self, size: tuple[int, int], compare: bool = True, format: str = "depth24",
                      filter: str = "linear", wrap: str = "border", label: str = "") -> Texture:
        """A depth texture; ``compare`` makes it a ``sampler2DShadow`` (LEQUAL, linear = 2x2 PCF)."""
        return Texture(self, size, depth_format(format), 1, None, filter, wrap, depth=True, compare=compare,
                       label=label)

    def renderbuffer(self, size: tuple[int, int], format: str = "depth24", samples: int = 0,
                     label: str = "") -> Renderbuffer:
        """Render-only storage, e.g. the depth buffer of an offscreen colour target."""
        return Renderbuffer(self, size, format, samples, label)

    def framebuffer(self, color: Sequence[Texture | Renderbuffer] = (),
                    depth: Texture | Renderbuffer | None = None, label: str = "") -> Framebuffer:
        """An offscreen target with colour attachments and/or a depth attachment."""
        return Framebuffer(self, color, depth, label)

    def program(self, vertex_shader: str, fragment_shader: str, geometry_shader: str | None = None,
                label: str = "inline") -> Program:
        """A program from inline GLSL (tests); game code uses ``load_program``."""
        sources = {"vertex": vertex_shader, "fragment": fragment_shader, "geometry": geometry_shader}
        stages = {}
        for stage, text in sources.items():
            if text is not None:
                lines = text.splitlines()
                origins = tuple((f"<{label}.{stage}>", i + 1) for i in range(len(lines)))
                stages[stage] = ExpandedSource(f"<{label}.{stage}>", text, origins)
        return Program(self, stages, label)

    def load_program(self, name: str, defines: Mapping[str, object] | None = None, vertex: str | None = None,
                     fragment: str | None = None, geometry: str | None = None) -> Program:
        """Program ``name`` from ``<shader_dir>/name.vert|.frag`` (+ ``.geom`` if present), with defines.

        ``vertex``/``fragment``/``geometry`` override a stage's program name (e.g. share a vertex shader).
        """
        library = self.shaders
        chosen = {"vertex": vertex or name, "fragment": fragment or name, "geometry": geometry}
        if geometry is None and library.has_stage(name, "geometry"):
            chosen["geometry"] = name
        stages = {stage: library.expand(library.stage_file(base, stage), defines)
                  for stage, base in chosen.items() if base is not None}
        variant = ",".join(f"{key}={value}" for key, value in sorted((defines or {}).items()))
        label = f"{name}{{{variant}}}" if variant else name
        return Program(self, stages, label, root=library.root)

    def query(self, target: str = "time_elapsed", label: str = "") -> Query:
        """A query object; see ``Query``."""
        return Query(self, target, label)

    # ---- ownership ----------------------------------------------------------------------------------------

    def track(self, obj: GLObject) -> None:
        """Register a newly created object (called by GLObject)."""
        self._live[obj] = None
        self._created[obj.kind] += 1

    def forget(self, obj: GLObject) -> None:
        """Unregister a released object and drop cached bindings of its name (called by GLObject)."""
        self._live.pop(obj, None)
        self._released[obj.kind] += 1
        if obj.kind == "program" and self._program is obj:
            self._program = None
        elif obj.kind == "vertex_array" and self._vertex_array == obj.glo:
            self._vertex_array = 0
        elif obj.kind == "framebuffer" and self._framebuffer == obj.glo:
            self._framebuffer = 0  # GL reverts to the default framebuffer
        elif obj.kind == "buffer":
            self._buffers = {t: b for t, b in self._buffers.items() if b != obj.glo}
        elif obj.kind == "texture":
            self._textures = {u: b for u, b in self._textures.items() if b[1] != obj.glo}

    def stats(self) -> dict[str, dict[str, int]]:
        """Objects created and released so far, per kind."""
        kinds = dict.fromkeys(KINDS) | dict.fromkeys(self._created)
        return {kind: {"created": self._created[kind], "released": self._released[kind]} for kind in kinds}

    def live_objects(self) -> list[GLObject]:
        """Objects created and not yet released, oldest first."""
        return list(self._live)

    def release_all(self) -> int:
        """Release every live object (newest first); returns how many were released."""
        objects = self.live_objects()
        for obj in reversed(objects):
            obj.release()
        return len(objects)

    # ---- frame statistics ---------------------------------------------------------------------------------

    def clear(self, color: Sequence[float]) -> None:
        """Clear the bound framebuffer's colour (to ``color``) and depth."""
        self.gl.glClearColor(*color)
        self.gl.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)

    def begin_frame(self) -> None:
        """Start counting GL calls for a new frame."""
        self.gl.counts.clear()

    def frame_stats(self) -> dict[str, object]:
        """GL calls since ``begin_frame``: totals, draw and uniform calls, and counts per function."""
        counts = self.gl.counts
        return {
            "gl_calls": sum(counts.values()),
            "draw_calls": sum(n for name, n in counts.items() if name.startswith("glDraw")),
            "uniform_calls": sum(n for name, n in counts.items() if name.startswith("glUniform")),
            "by_function": dict(counts),
        }

    # ---- cached state -------------------------------------------------------------------------------------

    def reset_state(self) -> None:
        """Put GL in the known default state (2D: blending on, depth off) and forget every cached binding."""
        gl = self.gl
        gl.glBindFramebuffer(GL.GL_FRAMEBUFFER, 0)
        gl.glUseProgram(0)
        gl.glBindVertexArray(0)
        for target in (GL.GL_ARRAY_BUFFER, GL.GL_COPY_WRITE_BUFFER):
            gl.glBindBuffer(target, 0)
        gl.glActiveTexture(GL.GL_TEXTURE0)
        gl.glPixelStorei(GL.GL_UNPACK_ALIGNMENT, 1)
        gl.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
        gl.glDepthFunc(GL.GL_LESS)
        gl.glColorMask(True, True, True, True)
        gl.glEnable(GL.GL_TEXTURE_CUBE_MAP_SEAMLESS)
        self._framebuffer = 0
        self._program: Program | None = None
        self._vertex_array = 0
        self._buffers: dict[int, int] = {}
        self._textures: dict[int, tuple[int, int]] = {}
        self._active_unit = 0
        self._caps: dict[int, bool] = {}
        self._blend: tuple[int, ...] | None = None
        self._depth_mask: bool | None = None
        self._viewport: tuple[int, int, int, int] | None = None
        self.enable(GL.GL_BLEND)
        self.disable(*_DEFAULT_OFF)
        self.blend_func(*STRAIGHT_ALPHA)
        self.depth_mask(True)
        self.set_viewport((0, 0, *self.screen.size))

    def enable(self, *caps: int) -> None:
        """glEnable each capability not already known to be on."""
        for cap in caps:
            if self._caps.get(cap) is not True:
                self.gl.glEnable(cap)
                self._caps[cap] = True

    def disable(self, *caps: int) -> None:
        """glDisable each capability not already known to be off."""
        for cap in caps:
            if self._caps.get(cap) is not False:
                self.gl.glDisable(cap)
                self._caps[cap] = False

    def blend_func(self, src: int, dst: int, src_alpha: int | None = None,
                   dst_alpha: int | None = None) -> None:
        """Set the blend factors (alpha factors default to the colour ones)."""
        key = (src, dst, src if src_alpha is None else src_alpha, dst if dst_alpha is None else dst_alpha)
        if key != self._blend:
            self.gl.glBlendFuncSeparate(*key)
            self._blend = key

    def depth_mask(self, write: bool) -> None:
        """Enable or disable depth writes."""
        if write is not self._depth_mask:
            self.gl.glDepthMask(write)
            self._depth_mask = write

    def set_viewport(self, rect: tuple[int, int, int, int]) -> None:
        """Set the viewport (x, y, w, h) in pixels."""
        rect = tuple(int(v) for v in rect)
        if rect != self._viewport:
            self.gl.glViewport(*rect)
            self._viewport = rect

    @property
    def viewport(self) -> tuple[int, int, int, int]:
        """The current viewport (x, y, w, h)."""
        return self._viewport

    def use_program(self, program: Program | None) -> None:
        """Make ``program`` current (None unbinds)."""
        if program is not self._program:
            self.gl.glUseProgram(0 if program is None else program.glo)
            self._program = program

    def bind_vertex_array(self, glo: int) -> None:
        """Bind a vertex array name (0 unbinds)."""
        if glo != self._vertex_array:
            self.gl.glBindVertexArray(glo)
            self._vertex_array = glo

    def bind_buffer(self, target: int, glo: int) -> None:
        """Bind a buffer to a target that is not vertex-array state (copy/uniform targets)."""
        if self._buffers.get(target) != glo:
            self.gl.glBindBuffer(target, glo)
            self._buffers[target] = glo

    def bind_texture(self, unit: int, target: int, glo: int) -> None:
        """Bind texture ``glo`` to ``unit``."""
        if self._textures.get(unit) == (target, glo):
            return
        if unit != self._active_unit:
            self.gl.glActiveTexture(GL.GL_TEXTURE0 + unit)
            self._active_unit = unit
        self.gl.glBindTexture(target, glo)
        self._textures[unit] = (target, glo)

    def bind_framebuffer(self, glo: int) -> None:
        """Bind a framebuffer name for drawing and reading (0 = the window)."""
        if glo != self._framebuffer:
            self.gl.glBindFramebuffer(GL.GL_FRAMEBUFFER, glo)
            self._framebuffer = glo

    @property
    def draw_framebuffer(self) -> int:
        """The framebuffer bound for drawing: the cached binding, asked of GL only when it is not known (a
        glGet in the frame loop can make a threaded driver wait for its queue)."""
        if self._framebuffer < 0:
            self._framebuffer = int(self.gl.glGetIntegerv(GL.GL_DRAW_FRAMEBUFFER_BINDING))
        return self._framebuffer

    def invalidate_framebuffer_binding(self) -> None:
        """Forget the cached framebuffer binding after read/draw targets were bound separately."""
        self._framebuffer = -1

    def errors(self) -> list[int]:
        """Drain and return pending glGetError codes (empty when all is well)."""
        codes = []
        while (code := GL.glGetError()) != GL.GL_NO_ERROR:
            codes.append(int(code))
        return codes
