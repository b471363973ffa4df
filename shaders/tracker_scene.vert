// Synthetic tracker rig: unlit textured geometry seen through an OpenCV-style camera (u_mvp).
in vec3 in_pos;
in vec2 in_uv;
in float in_shade;  // fixed per-face brightness, so box faces read apart

uniform mat4 u_mvp;

out vec2 v_uv;
out float v_shade;

void main() {
    gl_Position = u_mvp * vec4(in_pos, 1.0);
    v_uv = in_uv;
    v_shade = in_shade;
}
