// Toon effect, edge pass 1 (vertex stage: toon.vert): the facet normal and the linear eye depth of
// every pixel. The facet normal (from screen derivatives of the eye position) shows creases that
// smoothed vertex normals hide, e.g. a box whose corner vertices are shared.
in vec3 v_pos_eye;

out vec4 frag_data;  // xyz: eye-space facet normal, w: eye depth (> 0); cleared to 0 = no surface

void main() {
    vec3 n = cross(dFdx(v_pos_eye), dFdy(v_pos_eye));
    float len2 = dot(n, n);
    n = len2 > 1e-30 ? n * inversesqrt(len2) : vec3(0.0, 0.0, 1.0);
    frag_data = vec4(n, max(-v_pos_eye.z, 1e-6));
}
