"""Textures (1D, 2D, depth), renderbuffers and framebuffers, including the window's default framebuffer.

Row order: a texture's row 0 is the first row uploaded (``v = 0``); images from pygame are uploaded top row
first. Framebuffer reads return the top row first, like an image file.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from OpenGL import GL

from game.render.glbase import GLObject, GLOwner, first_name
from game.render.gltypes import DEPTH_FORMATS, FILTERS, RENDERBUFFER_FORMATS, WRAPS, TextureFormat


class FramebufferError(RuntimeError):
    """A framebuffer is incomplete or its attachments disagree."""


class TextureSizeError(ValueError):
    """A texture larger than the GL limit (``RenderContext.max_texture_size``) a side."""


def check_texture_size(ctx: GLOwner, size: Sequence[int], label: str) -> None:
    """Raise TextureSizeError when a side of ``size`` is over the context's GL limit (GL would fail)."""
    limit = getattr(ctx, "max_texture_size", None)
    if limit is not None and max(size) > limit:
        shown = "x".join(str(int(s)) for s in size)
        raise TextureSizeError(f"texture {label!r}: {shown} pixels is larger than this GL's limit of {limit} "
                               f"pixels a side")


class Texture(GLObject):
    """A 1D or 2D colour texture, or a 2D depth texture (``depth=True``; compare mode for shadow maps)."""

    kind = "texture"

    def __init__(self, ctx: GLOwner, size: tuple[int, ...], fmt: TextureFormat, components: int,
                 data: np.ndarray | None = None, filter: str = "linear", wrap: str = "clamp",
                 depth: bool = False, compare: bool = False, label: str = ""):
        if len(size) not in (1, 2) or min(size) < 1:
            raise ValueError(f"texture {label!r}: size must be (w,) or (w, h), all positive, got {size}")
        check_texture_size(ctx, size, label)  # before a GL name exists: nothing to leak
        super().__init__(ctx, first_name(ctx.gl.glGenTextures(1)), label)
        self.target = GL.GL_TEXTURE_1D if len(size) == 1 else GL.GL_TEXTURE_2D
        self.size = tuple(int(s) for s in size)
        self.fmt = fmt
        self.components = components
        self.depth = depth
        self._mipmaps = False
        try:
            self._setup(data, filter, wrap, compare)
        except BaseException:
            self.release()  # a failed upload leaves no live GL object behind
            raise

    def _setup(self, data: np.ndarray | None, filter: str, wrap: str, compare: bool) -> None:
        ctx = self.ctx
        self._edit()
        self._image(None)
        self.set_filter(filter)
        self.set_wrap(wrap)
        if compare:
            ctx.gl.glTexParameteri(self.target, GL.GL_TEXTURE_COMPARE_MODE, GL.GL_COMPARE_REF_TO_TEXTURE)
            ctx.gl.glTexParameteri(self.target, GL.GL_TEXTURE_COMPARE_FUNC, GL.GL_LEQUAL)
        if data is not None:
            self.write(data)

    @property
    def width(self) -> int:
        return self.size[0]

    @property
    def height(self) -> int:
        return self.size[1] if len(self.size) > 1 else 1

    def _edit(self) -> None:
        # edits use unit 0 through the context's binding cache, so the cache stays truthful
        self.ctx.bind_texture(0, self.target, self.glo)

    def _image(self, data: np.ndarray | None) -> None:
        fmt, gl = self.fmt, self.ctx.gl
        if self.target == GL.GL_TEXTURE_1D:
            gl.glTexImage1D(self.target, 0, fmt.internal, self.width, 0, fmt.pixel_format, fmt.pixel_type,
                            data)
        else:
            gl.glTexImage2D(self.target, 0, fmt.internal, self.width, self.height, 0, fmt.pixel_format,
                            fmt.pixel_type, data)

    def write(self, data: np.ndarray) -> None:
        """Upload the whole image: shape (h, w, c), (h, w) for one component, or (w, c)/(w,) for 1D."""
        arr = np.asarray(data)
        if self.fmt.dtype == np.uint8 and arr.dtype != np.uint8:
            raise ValueError(f"texture {self.label!r}: expects uint8 data, got {arr.dtype}")
        expected = self.width * self.height * self.components
        if arr.size != expected:
            raise ValueError(f"texture {self.label!r}: data of shape {arr.shape} does not fill "
                             f"{self.size} x {self.components} components")
        self._edit()
        self._image(np.ascontiguousarray(arr, dtype=self.fmt.dtype))
        if self._mipmaps:
            self.ctx.gl.glGenerateMipmap(self.target)

    def read(self) -> np.ndarray:
        """The level-0 image in GL row order, shape (h, w, c) or (w, c) for 1D (stalls the pipeline)."""
        self._edit()
        raw = self.ctx.gl.glGetTexImage(self.target, 0, self.fmt.pixel_format, self.fmt.pixel_type)
        arr = np.frombuffer(raw, dtype=self.fmt.dtype) if isinstance(raw, bytes) else np.asarray(raw)
        shape = (self.width, self.components) if self.target == GL.GL_TEXTURE_1D else (
            self.height, self.width, self.components)
        return arr.astype(self.fmt.dtype, copy=False).reshape(shape)

    def set_filter(self, name: str) -> None:
        """"nearest", "linear" or "mipmap" (trilinear; mipmaps are rebuilt on every write)."""
        if name not in FILTERS:
            raise ValueError(f"texture filter must be one of {sorted(FILTERS)}, got {name!r}")
        minify, magnify = FILTERS[name]
        self._edit()
        self.ctx.gl.glTexParameteri(self.target, GL.GL_TEXTURE_MIN_FILTER, minify)
        self.ctx.gl.glTexParameteri(self.target, GL.GL_TEXTURE_MAG_FILTER, magnify)
        self._mipmaps = name == "mipmap"
        if self._mipmaps:
            self.ctx.gl.glGenerateMipmap(self.target)

    def set_wrap(self, name: str, border: Sequence[float] = (1.0, 1.0, 1.0, 1.0)) -> None:
        """"clamp", "repeat", "mirror" or "border" (``border`` colour; depth 1 = lit outside a shadow map)."""
        if name not in WRAPS:
            raise ValueError(f"texture wrap must be one of {sorted(WRAPS)}, got {name!r}")
        self._edit()
        for axis in (GL.GL_TEXTURE_WRAP_S, GL.GL_TEXTURE_WRAP_T)[: len(self.size)]:
            self.ctx.gl.glTexParameteri(self.target, axis, WRAPS[name])
        if name == "border":
            self.ctx.gl.glTexParameterfv(self.target, GL.GL_TEXTURE_BORDER_COLOR,
                                         np.asarray(border, dtype=np.float32))

    def use(self, unit: int = 0) -> None:
        """Bind to texture unit ``unit`` (cached: no GL call if already bound there)."""
        self.ctx.bind_texture(unit, self.target, self.glo)

    def _delete(self) -> None:
        self.ctx.gl.glDeleteTextures(1, [self.glo])


class Renderbuffer(GLObject):
    """Render-only storage (e.g. a depth buffer nobody samples, or a multisampled colour target)."""

    kind = "renderbuffer"

    def __init__(self, ctx: GLOwner, size: tuple[int, int], format: str = "depth24", samples: int = 0,
                 label: str = ""):
        if format not in RENDERBUFFER_FORMATS:
            raise ValueError(f"renderbuffer format must be one of {sorted(RENDERBUFFER_FORMATS)}, "
                             f"got {format!r}")
        super().__init__(ctx, first_name(ctx.gl.glGenRenderbuffers(1)), label)
        self.size = (int(size[0]), int(size[1]))
        self.format = format
        gl = ctx.gl
        gl.glBindRenderbuffer(GL.GL_RENDERBUFFER, self.glo)
        internal = RENDERBUFFER_FORMATS[format]
        if samples:
            gl.glRenderbufferStorageMultisample(GL.GL_RENDERBUFFER, samples, internal, *self.size)
        else:
            gl.glRenderbufferStorage(GL.GL_RENDERBUFFER, internal, *self.size)
        gl.glBindRenderbuffer(GL.GL_RENDERBUFFER, 0)

    def _delete(self) -> None:
        self.ctx.gl.glDeleteRenderbuffers(1, [self.glo])


class FramebufferOps:
    """Binding, clearing and reading shared by offscreen framebuffers and the window's default one."""

    ctx: GLOwner
    glo: int
    size: tuple[int, int]
    _read_buffer: int

    def use(self) -> None:
        """Render into this framebuffer, with a viewport covering all of it."""
        self.ctx.bind_framebuffer(self.glo)
        self.ctx.set_viewport((0, 0, *self.size))

    def clear(self, color: Sequence[float] = (0.0, 0.0, 0.0, 0.0), depth: float | None = 1.0) -> None:
        """Bind and clear colour (and depth unless ``depth`` is None)."""
        self.use()
        gl = self.ctx.gl
        gl.glClearColor(*color)
        bits = GL.GL_COLOR_BUFFER_BIT
        if depth is not None:
            self.ctx.depth_mask(True)
            gl.glClearDepth(depth)
            bits |= GL.GL_DEPTH_BUFFER_BIT
        gl.glClear(bits)

    def read(self, components: int = 3, dtype: str = "u1") -> np.ndarray:
        """Colour attachment 0 (or the back buffer) as (h, w, components), top row first."""
        formats = {1: GL.GL_RED, 3: GL.GL_RGB, 4: GL.GL_RGBA}
        pixel_type, np_type = (GL.GL_UNSIGNED_BYTE, np.uint8) if dtype == "u1" else (GL.GL_FLOAT, np.float32)
        return self._read_pixels(formats[components], pixel_type, np_type, components)

    def read_rgb(self) -> np.ndarray:
        """RGB uint8 pixels, (h, w, 3), top row first."""
        return self.read(3)

    def read_depth(self) -> np.ndarray:
        """The depth buffer as float32 (h, w) in [0, 1], top row first."""
        return self._read_pixels(GL.GL_DEPTH_COMPONENT, GL.GL_FLOAT, np.float32, 1)[..., 0]

    def _read_pixels(self, pixel_format: int, pixel_type: int, np_type: type, components: int) -> np.ndarray:
        self.ctx.bind_framebuffer(self.glo)
        gl = self.ctx.gl
        if pixel_format != GL.GL_DEPTH_COMPONENT:
            gl.glReadBuffer(self._read_buffer)
        width, height = self.size
        raw = gl.glReadPixels(0, 0, width, height, pixel_format, pixel_type)
        arr = np.frombuffer(raw, dtype=np_type) if isinstance(raw, bytes) else np.asarray(raw, dtype=np_type)
        return np.ascontiguousarray(arr.reshape(height, width, components)[::-1])

    def blit_to(self, target: FramebufferOps, depth: bool = False) -> None:
        """Copy (and resolve multisampling) colour, and depth if asked, into ``target`` at the same size."""
        gl = self.ctx.gl
        gl.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, self.glo)
        gl.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, target.glo)
        bits = GL.GL_COLOR_BUFFER_BIT | (GL.GL_DEPTH_BUFFER_BIT if depth else 0)
        gl.glBlitFramebuffer(0, 0, *self.size, 0, 0, *target.size, bits, GL.GL_NEAREST)
        self.ctx.invalidate_framebuffer_binding()


class ScreenFramebuffer(FramebufferOps):
    """The window's default framebuffer (name 0); not owned or counted by the context."""

    def __init__(self, ctx: GLOwner, size: tuple[int, int]):
        self.ctx = ctx
        self.glo = 0
        self.size = (int(size[0]), int(size[1]))
        self._read_buffer = GL.GL_BACK


class Framebuffer(GLObject, FramebufferOps):
    """An offscreen render target. Attachments are referenced, not owned: release them separately."""

    kind = "framebuffer"

    def __init__(self, ctx: GLOwner, color: Sequence[Texture | Renderbuffer] = (),
                 depth: Texture | Renderbuffer | None = None, label: str = ""):
        attachments = [*color, *([depth] if depth is not None else [])]
        if not attachments:
            raise FramebufferError(f"framebuffer {label!r}: needs at least one attachment")
        sizes = {tuple(a.size) for a in attachments}
        if len(sizes) != 1:
            raise FramebufferError(f"framebuffer {label!r}: attachment sizes differ: {sorted(sizes)}")
        super().__init__(ctx, first_name(ctx.gl.glGenFramebuffers(1)), label)
        self.size = tuple(sizes.pop())
        self.color = tuple(color)
        self.depth = depth
        gl = ctx.gl
        ctx.bind_framebuffer(self.glo)
        for index, attachment in enumerate(self.color):
            self._attach(GL.GL_COLOR_ATTACHMENT0 + index, attachment)
        if depth is not None:
            stencil = isinstance(depth, Renderbuffer) and "stencil" in depth.format
            self._attach(GL.GL_DEPTH_STENCIL_ATTACHMENT if stencil else GL.GL_DEPTH_ATTACHMENT, depth)
        if self.color:
            gl.glDrawBuffers(len(self.color), [GL.GL_COLOR_ATTACHMENT0 + i for i in range(len(self.color))])
            self._read_buffer = GL.GL_COLOR_ATTACHMENT0
        else:  # depth-only target, e.g. a shadow map
            gl.glDrawBuffer(GL.GL_NONE)
            self._read_buffer = GL.GL_NONE
        gl.glReadBuffer(self._read_buffer)
        status = gl.glCheckFramebufferStatus(GL.GL_FRAMEBUFFER)
        ctx.bind_framebuffer(0)
        if status != GL.GL_FRAMEBUFFER_COMPLETE:
            self.release()
            raise FramebufferError(f"framebuffer {label!r}: incomplete (status 0x{int(status):04x})")

    def _attach(self, point: int, attachment: Texture | Renderbuffer) -> None:
        if isinstance(attachment, Renderbuffer):
            self.ctx.gl.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, point, GL.GL_RENDERBUFFER,
                                                  attachment.glo)
        elif attachment.target == GL.GL_TEXTURE_2D:
            self.ctx.gl.glFramebufferTexture2D(GL.GL_FRAMEBUFFER, point, GL.GL_TEXTURE_2D, attachment.glo, 0)
        else:
            raise FramebufferError(f"framebuffer {self.label!r}: only 2D textures can be attached")

    def _delete(self) -> None:
        self.ctx.gl.glDeleteFramebuffers(1, [self.glo])


def depth_format(name: str) -> TextureFormat:
    """The depth texture format for "depth24" or "depth32f"."""
    if name not in DEPTH_FORMATS:
        raise ValueError(f"depth format must be one of {sorted(DEPTH_FORMATS)}, got {name!r}")
    return DEPTH_FORMATS[name]
