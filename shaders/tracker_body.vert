// Synthetic tracker rig: the dancer's body (game.dancer's skinned mesh) seen through an OpenCV-style camera,
// lit per vertex (one directional light plus ambient) to keep llvmpipe's fragment work small.
in vec3 in_position;
in vec3 in_normal;
in vec2 in_uv;  // the vertex's texel in the figure's palette

uniform mat4 u_mvp;
uniform mat4 u_model;  // rigid: its 3x3 part turns normals too
uniform sampler2D u_palette;  // linear RGBA per material (game.render.dancer_view)
uniform vec3 u_light;  // unit direction towards the light, mat frame

out vec3 v_color;

void main() {
    gl_Position = u_mvp * vec4(in_position, 1.0);
    float lambert = max(dot(mat3(u_model) * in_normal, u_light), 0.0);
    vec3 color = textureLod(u_palette, in_uv, 0.0).rgb;
    v_color = pow(color * (0.3 + 0.7 * lambert), vec3(1.0 / 2.2));
}
