"""RenderContext: object ownership and counts, state caching, frame stats, 3D-ready resources."""

from __future__ import annotations

import sys

import numpy as np
import pygame
import pytest
from OpenGL import GL

from game.render.context import RenderContext
from game.render.gltypes import parse_layout
from game.render.textures import FramebufferError
from game.render.window import GLUnavailableError, Window, prepare_headless_environment

PASS_VS = """#version 330 core
in vec3 in_position;
in vec3 in_color;
out vec3 v_color;
void main() { v_color = in_color; gl_Position = vec4(in_position, 1.0); }
"""
PASS_FS = """#version 330 core
in vec3 v_color;
out vec4 frag;
void main() { frag = vec4(v_color, 1.0); }
"""
# full-screen triangle sampling a texture unit with uniform-selected lookups
SAMPLE_VS = """#version 330 core
out vec2 v_uv;
void main() {
    vec2 corner = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    v_uv = corner;
    gl_Position = vec4(corner * 2.0 - 1.0, 0.0, 1.0);
}
"""


def _two_triangles(ctx: RenderContext):
    """A red triangle at depth z=-0.5 overlapping a green one at z=+0.5 (both cover the centre)."""
    positions = np.array([[-0.9, -0.9, -0.5], [0.9, -0.9, -0.5], [0.0, 0.9, -0.5],
                          [-0.9, 0.9, 0.5], [0.9, 0.9, 0.5], [0.0, -0.9, 0.5]], dtype=np.float64)
    colors = np.repeat([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], 3, axis=0)
    indices = np.array([[0, 1, 2], [3, 4, 5]], dtype=np.int64)  # near triangle drawn first
    return ctx.mesh({"in_position": positions, "in_color": colors}, indices, label="two-triangles")


def test_stats_balance_after_release_all(ctx: RenderContext) -> None:
    own = RenderContext(screen_size=ctx.screen.size)  # a second owner on the same GL context
    program = own.program(PASS_VS, PASS_FS)
    mesh = _two_triangles(own)
    mesh.render(program)
    color = own.texture2d((8, 8))
    depth = own.depth_texture((8, 8))
    own.framebuffer([color], depth)
    own.framebuffer(depth=own.depth_texture((4, 4)))  # depth-only (shadow map) target
    own.framebuffer([own.renderbuffer((8, 8), "rgba8")], own.renderbuffer((8, 8), "depth24_stencil8"))
    own.texture1d(16, 3)
    own.query("samples_passed")
    stats = own.stats()
    expected = {"buffer": 2, "vertex_array": 1, "texture": 4, "renderbuffer": 2, "framebuffer": 3,
                "program": 1, "query": 1}
    assert {kind: counts["created"] for kind, counts in stats.items()} == expected
    assert all(counts["released"] == 0 for counts in stats.values())
    assert own.release_all() == sum(expected.values())
    assert own.live_objects() == []
    assert all(counts["created"] == counts["released"] for counts in own.stats().values())
    mesh.release()  # releasing again is a no-op, not a double count
    assert own.stats()["buffer"] == {"created": 2, "released": 2}
    assert not ctx.errors()


def test_window_close_reports_and_releases_leaks(ctx: RenderContext, monkeypatch) -> None:
    monkeypatch.setattr(pygame.display, "quit", lambda: None)  # keep the session display open
    own = RenderContext(screen_size=ctx.screen.size)
    own.texture2d((4, 4), label="forgotten")
    released = own.buffer(b"1234", label="tidy")
    released.release()
    leaks = Window(own, ctx.screen.size, headless=True).close()
    assert len(leaks) == 1 and "forgotten" in leaks[0]
    assert own.stats()["texture"] == {"created": 1, "released": 1}


def test_state_cache_skips_redundant_calls(ctx: RenderContext) -> None:
    ctx.begin_frame()
    ctx.enable(GL.GL_BLEND)  # already on after reset_state
    ctx.disable(GL.GL_DEPTH_TEST)
    ctx.set_viewport((0, 0, *ctx.screen.size))
    assert ctx.frame_stats()["gl_calls"] == 0
    ctx.enable(GL.GL_DEPTH_TEST)
    ctx.enable(GL.GL_DEPTH_TEST)
    stats = ctx.frame_stats()
    assert stats["gl_calls"] == 1 and stats["by_function"] == {"glEnable": 1}
    assert GL.glIsEnabled(GL.GL_DEPTH_TEST)


def test_depth_tested_mesh_into_framebuffer_with_depth_texture(ctx: RenderContext) -> None:
    program = ctx.program(PASS_VS, PASS_FS)
    mesh = _two_triangles(ctx)
    color, depth = ctx.texture2d((32, 32)), ctx.depth_texture((32, 32), compare=False)
    target = ctx.framebuffer([color], depth)
    target.clear((0.0, 0.0, 1.0, 1.0))
    ctx.enable(GL.GL_DEPTH_TEST)
    ctx.begin_frame()
    mesh.render(program)
    assert ctx.frame_stats()["draw_calls"] == 1
    pixels = target.read_rgb()
    assert tuple(pixels[16, 16]) == (255, 0, 0)  # the depth test keeps red over the later, farther green
    assert tuple(pixels[0, 0]) == (0, 0, 255)
    depth_values = target.read_depth()
    assert depth_values[16, 16] == pytest.approx(0.25, abs=1e-3)  # z_ndc -0.5 -> window depth 0.25
    assert depth_values[0, 0] == pytest.approx(1.0)
    assert np.array_equal(color.read()[::-1, :, :3], pixels)  # texture rows are GL order (bottom first)


def test_shadow_sampler_compares_against_depth_texture(ctx: RenderContext) -> None:
    depth = ctx.depth_texture((16, 16), compare=True, filter="nearest")
    depth.write(np.full((16, 16), 0.25, dtype=np.float32))
    shadow_fs = """#version 330 core
    uniform sampler2DShadow u_shadow;
    uniform float u_ref;
    out vec4 frag;
    void main() { frag = vec4(texture(u_shadow, vec3(0.5, 0.5, u_ref))); }
    """
    program = ctx.program(SAMPLE_VS, shadow_fs)
    target = ctx.framebuffer([ctx.texture2d((4, 4))])
    array = ctx.vertex_array(program, [])
    depth.use(3)
    program["u_shadow"] = 3
    for ref, lit in ((0.2, 255), (0.3, 0)):  # LEQUAL: lit where ref <= stored depth
        program["u_ref"] = ref
        target.clear()
        array.render(GL.GL_TRIANGLES, vertices=3)
        assert target.read_rgb()[2, 2, 0] == lit


def test_texture1d_ramp_sampled_nearest(ctx: RenderContext) -> None:
    ramp = np.array([[255, 0, 0], [0, 255, 0], [0, 0, 255], [255, 255, 255]], dtype=np.uint8)
    texture = ctx.texture1d(4, 3, data=ramp, filter="nearest")
    ramp_fs = """#version 330 core
    uniform sampler1D u_ramp;
    in vec2 v_uv;
    out vec4 frag;
    void main() { frag = texture(u_ramp, v_uv.x); }
    """
    program = ctx.program(SAMPLE_VS, ramp_fs)
    target = ctx.framebuffer([ctx.texture2d((8, 2))])
    target.clear()
    texture.use(0)
    program["u_ramp"] = 0
    ctx.vertex_array(program, []).render(GL.GL_TRIANGLES, vertices=3)
    row = target.read_rgb()[0]
    assert [tuple(row[x]) for x in (0, 3, 4, 7)] == [tuple(ramp[0]), tuple(ramp[1]), tuple(ramp[2]),
                                                       tuple(ramp[3])]
    assert np.array_equal(texture.read(), ramp)


def test_texture_write_validates_data(ctx: RenderContext) -> None:
    texture = ctx.texture2d((4, 2), 4, label="checked")
    image = np.arange(32, dtype=np.uint8).reshape(2, 4, 4)
    texture.write(image)
    assert np.array_equal(texture.read(), image)
    with pytest.raises(ValueError, match="uint8"):
        texture.write(image.astype(np.float32))
    with pytest.raises(ValueError, match="does not fill"):
        texture.write(image[:1])
    floats = ctx.texture2d((2, 2), 1, dtype="f4", data=np.array([[0.5, -1.0], [2.0, 3.5]], np.float32))
    assert floats.read()[..., 0].tolist() == [[0.5, -1.0], [2.0, 3.5]]


def test_samples_passed_query_counts_pixels(ctx: RenderContext) -> None:
    program = ctx.program(PASS_VS, PASS_FS)
    target = ctx.framebuffer([ctx.texture2d((20, 10))])
    quad = ctx.mesh({"in_position": [[-1, -1, 0], [1, -1, 0], [-1, 1, 0], [1, 1, 0]],
                     "in_color": np.ones((4, 3))}, [[0, 1, 2], [2, 1, 3]])
    target.clear()
    with ctx.query("samples_passed") as query:
        quad.render(program)
    assert query.result == 200 and query.ready


def test_framebuffer_errors(ctx: RenderContext) -> None:
    with pytest.raises(FramebufferError, match="sizes differ"):
        ctx.framebuffer([ctx.texture2d((4, 4))], ctx.renderbuffer((8, 8)))
    with pytest.raises(FramebufferError, match="at least one"):
        ctx.framebuffer()


def test_buffer_write_and_orphan_write(ctx: RenderContext) -> None:
    buffer = ctx.buffer(np.arange(4, dtype=np.float32), dynamic=True)
    buffer.write(np.array([9.0], np.float32), offset=4)
    assert np.frombuffer(buffer.read(), np.float32).tolist() == [0, 9, 2, 3]
    with pytest.raises(ValueError, match="overflows"):
        buffer.write(np.zeros(4, np.float32), offset=8)
    name = buffer.glo
    buffer.orphan_write(np.arange(1000, dtype=np.float32))
    assert buffer.glo == name and buffer.capacity == buffer.size == 4000
    assert np.array_equal(np.frombuffer(buffer.read(), np.float32), np.arange(1000))
    buffer.orphan_write(np.ones(2, np.float32))  # smaller: the storage follows the data
    assert buffer.size == 8 and np.frombuffer(buffer.read(), np.float32).tolist() == [1, 1]


def test_dynamic_mesh_takes_new_vertices_of_the_same_shape(ctx: RenderContext) -> None:
    positions = np.zeros((3, 3))
    mesh = ctx.mesh({"in_position": positions, "in_uv": np.zeros((3, 2))}, [[0, 1, 2]], dynamic=True, label="m")
    still = ctx.mesh({"in_position": positions}, [[0, 1, 2]], label="s")
    try:
        mesh.write({"in_position": np.eye(3), "in_uv": np.ones((3, 2))})
        rows = np.frombuffer(mesh.vertices.read(), np.float32).reshape(3, 5)
        assert np.array_equal(rows, np.c_[np.eye(3), np.ones((3, 2))])
        with pytest.raises(ValueError, match="layout"):
            mesh.write({"in_position": np.eye(3), "in_uv": np.ones((3, 3))})
        with pytest.raises(ValueError, match="vertices"):
            mesh.write({"in_position": np.zeros((4, 3)), "in_uv": np.ones((4, 2))})
        with pytest.raises(ValueError, match="made with"):
            mesh.write({"in_uv": np.ones((3, 2)), "in_position": np.eye(3)})
        with pytest.raises(ValueError, match="static"):
            still.write({"in_position": np.eye(3)})
        interleaved = np.arange(15, dtype=np.float32).reshape(3, 5)
        mesh.write_rows(interleaved)  # rows as the mesh holds them, no interleaving
        assert np.array_equal(np.frombuffer(mesh.vertices.read(), np.float32).reshape(3, 5), interleaved)
        for bad in (interleaved[:, :4].copy(), interleaved.astype(np.float64)):
            with pytest.raises(ValueError, match="made with float32"):
                mesh.write_rows(bad)
        with pytest.raises(ValueError, match="static"):
            still.write_rows(np.zeros((3, 3), np.float32))
    finally:
        mesh.release()
        still.release()


def test_layout_parsing() -> None:
    layout = parse_layout("3f 2f 4nu1 4x 1i /i")
    assert [(a.components, a.offset) for a in layout.attributes] == [(3, 0), (2, 12), (4, 20), (1, 28)]
    assert layout.stride == 32 and layout.divisor == 1
    assert layout.attributes[2].normalized and layout.attributes[3].integer
    for bad in ("3q", "5f", "4x"):
        with pytest.raises(ValueError):
            parse_layout(bad)


def test_window_reads_back_top_row_first(gl_window: Window, ctx: RenderContext) -> None:
    assert ctx is gl_window.ctx and gl_window.size == ctx.screen.size
    ctx.screen.clear((0.0, 0.0, 0.0, 1.0))
    ctx.gl.glEnable(GL.GL_SCISSOR_TEST)  # GL's scissor origin is the bottom-left: fill the bottom 10 rows
    ctx.gl.glScissor(0, 0, gl_window.size[0], 10)
    ctx.screen.clear((0.0, 1.0, 0.0, 1.0))
    ctx.gl.glDisable(GL.GL_SCISSOR_TEST)
    image = gl_window.read_rgb()
    assert image.shape == (gl_window.size[1], gl_window.size[0], 3) and image.dtype == np.uint8
    assert image[-10:, :, 1].min() == 255 and image[:-10, :, 1].max() == 0
    assert isinstance(gl_window.events(), list)
    gl_window.swap()


def test_headless_refuses_a_non_egl_opengl_platform(monkeypatch) -> None:
    class GLXPlatform:
        pass

    class FakePlatformModule:
        PLATFORM = GLXPlatform()

    monkeypatch.setitem(sys.modules, "OpenGL.platform", FakePlatformModule())
    with pytest.raises(GLUnavailableError, match="PYOPENGL_PLATFORM=egl before anything imports OpenGL"):
        prepare_headless_environment()


def test_the_draw_framebuffer_is_known_without_asking_gl(ctx: RenderContext) -> None:
    color = ctx.texture2d((8, 8), 4)
    target = ctx.framebuffer([color], label="fb")
    try:
        target.use()
        ctx.begin_frame()
        assert ctx.draw_framebuffer == target.glo
        assert "glGetIntegerv" not in ctx.frame_stats()["by_function"]
        ctx.invalidate_framebuffer_binding()  # e.g. after a blit bound read and draw apart
        assert ctx.draw_framebuffer == target.glo  # asked of GL once, then cached again
        assert ctx.frame_stats()["by_function"]["glGetIntegerv"] == 1
    finally:
        target.release()
        color.release()
