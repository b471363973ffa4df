// Per-fragment Phong lighting in eye space with one spotlight (the original design's equations):
//   I = ambient * base + spot(L) * light * (base * max(N.L, 0) + specular * max(R.V, 0)^shininess)
// The specular term exists only where N.L > 0. spot(L) fades from the inner to the outer cone.
// All vectors are normalised with safe_normalize, so a zero vector never becomes NaN; each only once per
// fragment (callers pass the unit normal), which on a software rasteriser is time that shows.

uniform vec3 u_light_pos_eye;    // spotlight position, eye space
uniform vec3 u_light_dir_eye;    // direction the spotlight points to, eye space (normalised on the CPU)
uniform vec3 u_light_color;
uniform float u_light_cos_inner; // cos of the full-intensity half angle
uniform float u_light_cos_outer; // cos of the cut-off half angle (< inner)
uniform vec3 u_ambient;          // ambient light colour

vec3 safe_normalize(vec3 v) {
    float len2 = dot(v, v);
    return len2 > 1e-24 ? v * inversesqrt(len2) : vec3(0.0, 0.0, 1.0);
}

// Cone factor for the unit direction from the light to the point: 1 inside the inner cone, 0 outside the outer.
float spot_factor(vec3 light_to_point) {
    float c = dot(light_to_point, u_light_dir_eye);
    float span = max(u_light_cos_inner - u_light_cos_outer, 1e-6);
    float x = clamp((c - u_light_cos_outer) / span, 0.0, 1.0);
    return x * x * (3.0 - 2.0 * x);
}

struct LightTerms {
    float n_dot_l;   // max(N.L, 0)
    float r_dot_v;   // max(R.V, 0), 0 where N.L <= 0
    float spot;      // cone factor
};

// `n` is the unit normal (safe_normalize of the interpolated one).
LightTerms light_terms(vec3 pos_eye, vec3 n) {
    vec3 l = safe_normalize(u_light_pos_eye - pos_eye);
    vec3 v = safe_normalize(-pos_eye);
    LightTerms t;
    float nl = dot(n, l);
    t.n_dot_l = max(nl, 0.0);
    vec3 r = reflect(-l, n);
    t.r_dot_v = nl > 0.0 ? max(dot(r, v), 0.0) : 0.0;
    t.spot = spot_factor(-l);
    return t;
}

// Classic Phong colour of one fragment; `visibility` is 1 when lit, 0 in shadow (ambient stays).
vec3 phong(vec3 base, vec3 specular, float shininess, LightTerms t, float visibility) {
    float spec = t.r_dot_v > 0.0 ? pow(t.r_dot_v, max(shininess, 1.0)) : 0.0;
    vec3 direct = u_light_color * (base * t.n_dot_l + specular * spec) * t.spot * visibility;
    return u_ambient * base + direct;
}
