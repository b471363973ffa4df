// Synthetic tracker rig: the texture (markers, mat, chessboard) times a tint and the face's shade.
in vec2 v_uv;
in float v_shade;

uniform sampler2D u_texture;
uniform vec3 u_tint;

out vec4 frag_color;

void main() {
    frag_color = vec4(texture(u_texture, v_uv).rgb * u_tint * v_shade, 1.0);
}
