#version 330 core
// Lit pass of the shadow effect: Phong with the spotlight's direct term scaled by shadow visibility
// (ambient stays, so shadows are not black). SHADOW_MASK replaces the colour by data for tests:
// attachment 0 = (visibility, N.L, spot factor, 1), 1 = world position, 2 = world normal.
#include "common/lighting.glsl"
#include "common/shadow_filters.glsl"

in vec3 v_pos_eye;
in vec3 v_normal_eye;
in vec2 v_uv;

uniform vec4 u_base_color;
uniform vec3 u_specular;
uniform float u_shininess;
uniform int u_use_texture;
uniform sampler2D u_texture;
uniform mat4 u_view_inverse;  // world from eye (mask output only)

#ifdef SHADOW_MASK
layout(location = 0) out vec4 frag_color;
layout(location = 1) out vec4 frag_world;
layout(location = 2) out vec4 frag_normal;
#else
out vec4 frag_color;
#endif

void main() {
    vec3 n = safe_normalize(v_normal_eye);
    LightTerms t = light_terms(v_pos_eye, n);
#ifdef SHADOW_MASK
    float visibility = shadow_visibility(v_pos_eye, n, t.n_dot_l);
    frag_color = vec4(visibility, t.n_dot_l, t.spot, 1.0);
    frag_world = u_view_inverse * vec4(v_pos_eye, 1.0);
    frag_normal = vec4(mat3(u_view_inverse) * n, 1.0);
#else
    // where no direct light arrives the shadow lookup cannot change the colour: skip its taps
    float visibility = t.n_dot_l * t.spot > 0.0 ? shadow_visibility(v_pos_eye, n, t.n_dot_l) : 1.0;
    vec4 base = u_base_color;
    if (u_use_texture != 0) {
        base *= texture(u_texture, v_uv);
    }
    frag_color = vec4(phong(base.rgb, u_specular, u_shininess, t, visibility), base.a);
#endif
}
