#version 330 core
// One instanced quad per shape: 4 strip vertices from gl_VertexID, everything else per instance.
#include "common/pixel_space.glsl"

in vec2 i_center;    // pixels, y down
in vec2 i_size;      // width, height in pixels
in float i_rotation; // radians, clockwise on screen
in vec4 i_color;     // straight (not premultiplied) rgba
in float i_shape;    // shape id, see batch2d.frag
in float i_param;    // per-shape parameter

uniform vec2 u_viewport;
uniform vec4 u_uv_rect; // u0, v0, u1, v1 for textured quads

out vec2 v_local;
out vec2 v_size;
out vec4 v_color;
out vec2 v_uv;
flat out int v_shape;
flat out float v_param;

const float AA_MARGIN = 1.0; // pixels beyond the shape so its anti-aliased edge is not cut off

void main() {
    if (i_size.x <= 0.0 || i_size.y <= 0.0) {
        gl_Position = vec4(2.0, 2.0, 2.0, 1.0); // degenerate instance: outside the clip volume
        return;
    }
    vec2 corner = vec2(float(gl_VertexID & 1), float(gl_VertexID >> 1)) * 2.0 - 1.0;
    vec2 local = corner * (0.5 * i_size + AA_MARGIN);
    gl_Position = vec4(pixel_to_clip(i_center + rotate_screen(local, i_rotation), u_viewport), 0.0, 1.0);
    v_local = local;
    v_size = i_size;
    v_color = i_color;
    v_uv = mix(u_uv_rect.xy, u_uv_rect.zw, local / i_size + 0.5);
    v_shape = int(i_shape + 0.5);
    v_param = i_param;
}
