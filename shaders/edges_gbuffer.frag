// Toon effect, edge pass 1 (vertex stage: toon.vert): the facet normal and the linear eye depth of
// every pixel. The facet normal (from screen derivatives of the eye position) shows creases that
// smoothed vertex normals hide, e.g. a box whose corner vertices are shared.
in vec3 v_pos_eye;

uniform float u_ink_sign;  // +1 for items with outlines, -1 for items that take no ink (e.g. a floor)

out vec4 frag_data;  // xyz: eye-space facet normal, w: +-eye depth (sign = u_ink_sign); cleared to 0 = none

void main() {
    vec3 n = cross(dFdx(v_pos_eye), dFdy(v_pos_eye));
    float len2 = dot(n, n);
    n = len2 > 1e-30 ? n * inversesqrt(len2) : vec3(0.0, 0.0, 1.0);
    frag_data = vec4(n, u_ink_sign * max(-v_pos_eye.z, 1e-6));
}
