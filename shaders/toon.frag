// Toon effect, colour pass: Phong light terms quantised through two 1D ramps (NEAREST, CLAMP_TO_EDGE).
//   diffuse coordinate  u_d = max(N.L, 0) * spot
//   specular coordinate u_s = max(R.V, 0)^shininess * spot   (0 where N.L <= 0)
//   colour = ambient * base + light * (base * D(u_d) + specular * S(u_s) * lit)
// D and S are the ramps' RGB; lit is 1 only where the quantised diffuse light is non-zero (u_d > 0 and
// D(u_d) != 0), so a highlight never shows on a dark band. The ambient term always stays.
#include "common/lighting.glsl"

in vec3 v_pos_eye;
in vec3 v_normal_eye;
in vec2 v_uv;

uniform vec4 u_base_color;
uniform vec3 u_specular;
uniform float u_shininess;
uniform int u_use_texture;
uniform sampler2D u_texture;        // unit 0
uniform sampler1D u_diffuse_ramp;   // unit 1
uniform sampler1D u_specular_ramp;  // unit 2

out vec4 frag_color;

void main() {
    vec4 base = u_base_color;
    if (u_use_texture != 0) {
        base *= texture(u_texture, v_uv);
    }
    LightTerms t = light_terms(v_pos_eye, safe_normalize(v_normal_eye));
    float u_d = t.n_dot_l * t.spot;
    float spec = t.r_dot_v > 0.0 ? pow(t.r_dot_v, max(u_shininess, 1.0)) : 0.0;
    float u_s = spec * t.spot;
    // sampled unconditionally (uniform control flow), masked afterwards
    vec3 diffuse_band = texture(u_diffuse_ramp, u_d).rgb;
    vec3 specular_band = texture(u_specular_ramp, u_s).rgb;
    float lit = (u_d > 0.0 && max(diffuse_band.r, max(diffuse_band.g, diffuse_band.b)) > 0.0) ? 1.0 : 0.0;
    vec3 direct = u_light_color * (base.rgb * diffuse_band + u_specular * specular_band * lit);
    frag_color = vec4(u_ambient * base.rgb + direct, base.a);
}
