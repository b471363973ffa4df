// Sky dome: one full-screen triangle; each fragment looks up its view ray (see sky.frag).
out vec2 v_ndc;

void main() {
    // vertices 0, 1, 2 -> (-1, -1), (3, -1), (-1, 3): covers the screen with one triangle
    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2)) * 2.0 - 1.0;
    v_ndc = p;
    gl_Position = vec4(p, 0.0, 1.0);
}
