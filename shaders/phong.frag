// Phong effect: ambient + spotlight diffuse and specular (common/lighting.glsl), no shadows, no bands.
// The material's colour is u_base_color, times the texture where the mesh has one (glTF/MTL semantics).
#include "common/lighting.glsl"

in vec3 v_pos_eye;
in vec3 v_normal_eye;
in vec2 v_uv;

uniform vec4 u_base_color;
uniform vec3 u_specular;
uniform float u_shininess;
uniform int u_use_texture;
uniform sampler2D u_texture;  // unit 0

out vec4 frag_color;

void main() {
    vec4 base = u_base_color;
    if (u_use_texture != 0) {
        base *= texture(u_texture, v_uv);
    }
    LightTerms t = light_terms(v_pos_eye, safe_normalize(v_normal_eye));
    vec3 color = phong(base.rgb, u_specular, u_shininess, t, 1.0);
    frag_color = vec4(clamp(color, 0.0, 1.0), base.a);  // clamped so float targets match 8-bit ones
}
