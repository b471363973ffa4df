"""Shader files: includes, defines, errors mapped to the original file and line, uniform setting."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from OpenGL import GL

from game.render.context import RenderContext
from game.render.shaders import ExpandedSource, ShaderError, ShaderLibrary, map_log

FULLSCREEN_VS = """#version 330 core
#include "common/screen.glsl"
void main() { gl_Position = vec4(fullscreen_corner(gl_VertexID), 0.0, 1.0); }
"""
SCREEN_GLSL = """// a triangle covering the viewport
vec2 fullscreen_corner(int id) {
    return vec2(float((id << 1) & 2), float(id & 2)) * 2.0 - 1.0;
}
"""
COLOR_GLSL = """#include "common/scale.glsl"
vec3 base_color() {
#ifdef USE_RED
    return vec3(1.0, 0.0, 0.0) * COLOR_SCALE;
#else
    return vec3(0.0, 1.0, 0.0);
#endif
}
"""
SCALE_GLSL = """float scaled(float x) { return x * COLOR_SCALE; }
"""
COLOR_FS = """#version 330 core
#include "common/color.glsl"
#include "common/scale.glsl"
out vec4 frag;
void main() { frag = vec4(base_color() + vec3(0.0, 0.0, scaled(1.0)), 1.0); }
"""


def write_tree(root: Path, files: dict[str, str]) -> None:
    for name, text in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)


@pytest.fixture
def shader_dir(tmp_path: Path) -> Path:
    write_tree(tmp_path, {"common/screen.glsl": SCREEN_GLSL, "common/color.glsl": COLOR_GLSL,
                          "common/scale.glsl": SCALE_GLSL, "tinted.vert": FULLSCREEN_VS,
                          "tinted.frag": COLOR_FS})
    return tmp_path


def draw_fullscreen(ctx: RenderContext, program) -> tuple[int, ...]:
    target = ctx.framebuffer([ctx.texture2d((4, 4))])
    target.clear()
    ctx.vertex_array(program, []).render(GL.GL_TRIANGLES, vertices=3)
    return tuple(int(v) for v in target.read_rgb()[1, 1])


def test_program_with_includes_and_defines_compiles_and_runs(ctx: RenderContext, shader_dir: Path) -> None:
    own = RenderContext(shader_dir=shader_dir, screen_size=ctx.screen.size)
    red = own.load_program("tinted", defines={"USE_RED": True, "COLOR_SCALE": 0.5, "UNUSED": False})
    green = own.load_program("tinted", defines={"COLOR_SCALE": "1.0"})
    assert draw_fullscreen(own, red) == (128, 0, 128)
    assert draw_fullscreen(own, green) == (0, 255, 255)
    write_tree(shader_dir, {"variants/blue.frag": "out vec4 f;\nvoid main() { f = vec4(0, 0, 1, 1); }\n"})
    blue = own.load_program("variants/blue", vertex="tinted")  # a subfolder, sharing tinted.vert
    assert draw_fullscreen(own, blue) == (0, 0, 255) and blue.label == "variants/blue"
    assert red.label == "tinted{COLOR_SCALE=0.5,UNUSED=False,USE_RED=True}"
    own.release_all()


def test_expansion_includes_once_and_tracks_origins(shader_dir: Path) -> None:
    source = ShaderLibrary(shader_dir).expand("tinted.frag", {"COLOR_SCALE": 2})
    lines = source.text.splitlines()
    assert lines[0] == "#version 330 core" and lines[1] == "#define COLOR_SCALE 2"
    assert source.text.count("float scaled(") == 1  # scale.glsl is included twice, expanded once
    line_of = {text: number for number, text in enumerate(lines, start=1)}
    assert source.origin(line_of[SCALE_GLSL.strip()]) == ("common/scale.glsl", 1)
    assert source.origin(line_of["out vec4 frag;"]) == ("tinted.frag", 4)
    assert source.origin(2) == ("<defines>", 1)


def test_missing_version_gets_the_default(tmp_path: Path) -> None:
    write_tree(tmp_path, {"bare.frag": "out vec4 f;\nvoid main() { f = vec4(1.0); }\n"})
    source = ShaderLibrary(tmp_path).expand("bare.frag", {"A": 1})
    assert source.text.splitlines()[:2] == ["#version 330 core", "#define A 1"]
    assert source.origin(3) == ("bare.frag", 1)


def test_error_in_included_file_names_that_file_and_line(ctx: RenderContext, shader_dir: Path) -> None:
    write_tree(shader_dir, {
        "common/broken.glsl": "// helpers\nfloat helper(float x) {\n    return x * undefined_name;\n}\n",
        "broken.vert": FULLSCREEN_VS,
        "broken.frag": "#version 330 core\n#include \"common/broken.glsl\"\nout vec4 f;\n"
                       "void main() { f = vec4(helper(1.0)); }\n",
    })
    own = RenderContext(shader_dir=shader_dir, screen_size=ctx.screen.size)
    with pytest.raises(ShaderError) as caught:
        own.load_program("broken", defines={"X": 1, "Y": 2})
    assert (caught.value.file, caught.value.line) == ("common/broken.glsl", 3)
    assert str(caught.value).startswith(f"{shader_dir / 'common/broken.glsl'}:3: fragment shader")
    assert "undefined_name" in str(caught.value)
    assert own.live_objects() == []


def test_include_cycle_is_reported(tmp_path: Path) -> None:
    write_tree(tmp_path, {"a.frag": '#version 330 core\n#include "common/x.glsl"\n',
                          "common/x.glsl": '#include "common/y.glsl"\n',
                          "common/y.glsl": '#include "common/x.glsl"\n'})
    chain = r"a\.frag -> common/x\.glsl -> common/y\.glsl -> common/x\.glsl"
    with pytest.raises(ShaderError, match=rf"common/y\.glsl:1: #include cycle: {chain}"):
        ShaderLibrary(tmp_path).expand("a.frag")


def test_missing_files_are_named(tmp_path: Path) -> None:
    write_tree(tmp_path, {"a.frag": '#version 330 core\n\n#include "common/nope.glsl"\n'})
    with pytest.raises(ShaderError, match=r"a\.frag:3: cannot include 'common/nope\.glsl': file not found"):
        ShaderLibrary(tmp_path).expand("a.frag")
    with pytest.raises(ShaderError, match=r"missing\.vert: cannot read shader: file not found"):
        ShaderLibrary(tmp_path).expand("missing.vert")


def test_bad_defines_and_versions_rejected(tmp_path: Path) -> None:
    write_tree(tmp_path, {"a.frag": "#version 330 core\n", "b.frag": '#version 330 core\n#include "c.glsl"\n',
                          "c.glsl": "#version 330 core\n"})
    with pytest.raises(ShaderError, match="not an identifier"):
        ShaderLibrary(tmp_path).expand("a.frag", {"BAD NAME": 1})
    with pytest.raises(ShaderError, match=r"c\.glsl:1: included files must not declare #version"):
        ShaderLibrary(tmp_path).expand("b.frag")


@pytest.mark.parametrize("log", [
    "0:3(12): error: `x' undeclared",  # Mesa
    "0(3) : error C1008: undefined variable \"x\"",  # NVIDIA
    "ERROR: 0:3: 'x' : undeclared identifier",  # AMD, Intel, Apple
])
def test_driver_log_formats_are_mapped(log: str) -> None:
    source = ExpandedSource("main.frag", "a\nb\nc\n", (("main.frag", 1), ("inc.glsl", 1), ("inc.glsl", 7)))
    mapped, first = map_log(log, source)
    assert first == ("inc.glsl", 7) and mapped.startswith("inc.glsl:7: ")


UNIFORM_VS = """#version 330 core
uniform float u_float;
uniform int u_int;
uniform vec2 u_vec2;
uniform vec3 u_vec3;
uniform vec4 u_vec4;
uniform mat3 u_mat3;
uniform mat4 u_mat4;
uniform float u_weights[3];
uniform float u_unused;
void main() {
    vec4 p = u_mat4 * vec4(u_mat3 * u_vec3, u_float) + vec4(u_vec2, float(u_int), 0.0) + u_vec4;
    gl_Position = p + vec4(u_weights[0] + u_weights[1] + u_weights[2]);
}
"""
UNIFORM_FS = """#version 330 core
uniform sampler2D u_tex;
out vec4 f;
void main() { f = texture(u_tex, vec2(0.5)); }
"""


def read_uniform(program, name: str, count: int) -> list[float]:
    location = GL.glGetUniformLocation(program.glo, name)
    out = np.zeros(count, dtype=np.float32)
    GL.glGetUniformfv(program.glo, location, out)
    return out.tolist()


def test_uniforms_set_by_name_with_the_right_type(ctx: RenderContext) -> None:
    program = ctx.program(UNIFORM_VS, UNIFORM_FS)
    m4 = np.arange(16, dtype=np.float64).reshape(4, 4)  # math convention: row-major, M @ v
    m3 = np.arange(9, dtype=np.float64).reshape(3, 3)
    program.update({"u_float": 1.5, "u_int": 3, "u_vec2": (1, 2), "u_vec3": np.array([1.0, 2.0, 3.0]),
                    "u_vec4": [4, 5, 6, 7], "u_mat3": m3, "u_mat4": m4, "u_weights": [0.25, 0.5, 0.75],
                    "u_tex": 2})
    assert read_uniform(program, "u_float", 1) == [1.5]
    out = np.zeros(1, dtype=np.int32)
    GL.glGetUniformiv(program.glo, GL.glGetUniformLocation(program.glo, "u_int"), out)
    assert out[0] == 3
    assert read_uniform(program, "u_vec3", 3) == [1, 2, 3]
    assert read_uniform(program, "u_vec4", 4) == [4, 5, 6, 7]
    assert read_uniform(program, "u_mat4", 16) == m4.T.ravel().tolist()  # GL stores columns
    assert read_uniform(program, "u_mat3", 9) == m3.T.ravel().tolist()
    assert [read_uniform(program, f"u_weights[{i}]", 1)[0] for i in range(3)] == [0.25, 0.5, 0.75]
    with pytest.raises(ValueError, match="u_vec3"):
        program["u_vec3"] = (1.0, 2.0)


def test_repeated_scalar_values_skip_the_upload(ctx: RenderContext) -> None:
    program = ctx.program(UNIFORM_VS, UNIFORM_FS)
    ctx.begin_frame()
    for _ in range(3):
        program["u_float"] = 2.0
        program["u_vec2"] = (1.0, 2.0)
    assert ctx.frame_stats()["uniform_calls"] == 2


def test_repeated_array_values_skip_the_upload_and_changes_do_not(ctx: RenderContext) -> None:
    program = ctx.program(UNIFORM_VS, UNIFORM_FS)
    m4 = np.arange(16, dtype=np.float64).reshape(4, 4)
    ctx.begin_frame()
    program["u_mat4"] = m4
    program["u_mat4"] = m4.copy()  # equal values: no call
    assert ctx.frame_stats()["uniform_calls"] == 1
    m4[0, 0] = 9.0  # changed in place: uploaded again
    program["u_mat4"] = m4
    program["u_mat4"] = m4.astype(np.float32)  # another dtype: uploaded again (the bytes differ)
    assert ctx.frame_stats()["uniform_calls"] == 3
    assert read_uniform(program, "u_mat4", 16)[0] == 9.0
    program["u_float"] = np.array(1.5)  # an array, then scalars of other types: each compared safely
    program["u_float"] = np.float64(1.5)
    program["u_float"] = 1.5
    assert ctx.frame_stats()["uniform_calls"] == 6 and read_uniform(program, "u_float", 1) == [1.5]


def test_unknown_uniforms_ignored_but_typos_caught_in_debug(ctx: RenderContext) -> None:
    quiet = RenderContext(screen_size=ctx.screen.size, debug=False)
    program = quiet.program(UNIFORM_VS, UNIFORM_FS)
    program["u_flaot"] = 1.0  # typo: silently ignored without debug
    program["u_unused"] = 1.0  # declared, optimised out
    quiet.release_all()
    assert ctx.debug
    program = ctx.program(UNIFORM_VS, UNIFORM_FS)
    assert "u_unused" not in program.uniforms and "u_float" in program.uniforms
    program["u_unused"] = 1.0  # still fine: declared in the source
    with pytest.raises(ShaderError, match="declares no uniform 'u_flaot'"):
        program["u_flaot"] = 1.0
