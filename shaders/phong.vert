// Phong effect: positions and normals to eye space, lit per fragment in phong.frag.
in vec3 in_position;
in vec3 in_normal;
in vec2 in_uv;

uniform mat4 u_model;
uniform mat4 u_view;
uniform mat4 u_proj;
uniform mat3 u_normal_matrix;  // eye space: math3d.normal_matrix(view @ model)

out vec3 v_pos_eye;
out vec3 v_normal_eye;
out vec2 v_uv;

void main() {
    vec4 pos_eye = u_view * u_model * vec4(in_position, 1.0);
    v_pos_eye = pos_eye.xyz;
    v_normal_eye = u_normal_matrix * in_normal;  // not normalised here: interpolation, then safe_normalize
    v_uv = in_uv;
    gl_Position = u_proj * pos_eye;
}
