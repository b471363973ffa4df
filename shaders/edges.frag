// Toon effect, edge pass 2: ink where the normal+depth buffer has a crease or a depth discontinuity.
//   crease:        dot(N, N_neighbour) < cos(crease angle)
//   discontinuity: |1/d_left + 1/d_right - 2/d| > threshold / d   (likewise vertically); 1/d is affine
//                  across any plane on screen, so flat or slanted planes never trigger it
//   silhouette:    a neighbour with no surface
// Only pixels of items with outlines (depth > 0 in the buffer) take ink; items without (depth < 0)
// still occlude. Pixels without an edge are discarded, so the toon colour shows through.
uniform sampler2D u_gbuffer;
uniform ivec2 u_origin;            // viewport origin in the target framebuffer
uniform vec4 u_edge_color;
uniform float u_cos_crease;
uniform float u_depth_threshold;

out vec4 frag_color;

vec4 texel(ivec2 p) {
    return texelFetch(u_gbuffer, clamp(p, ivec2(0), textureSize(u_gbuffer, 0) - 1), 0);
}

// normal and unsigned depth (0 = no surface)
vec4 fetch(ivec2 p) {
    vec4 t = texel(p);
    return vec4(t.xyz, abs(t.w));
}

bool edge_along(vec4 c, vec4 a, vec4 b) {
    if (a.w <= 0.0 || b.w <= 0.0) {
        return true;
    }
    if (dot(c.xyz, a.xyz) < u_cos_crease || dot(c.xyz, b.xyz) < u_cos_crease) {
        return true;
    }
    float second = 1.0 / a.w + 1.0 / b.w - 2.0 / c.w;
    return abs(second) * c.w > u_depth_threshold;
}

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy) - u_origin;
    vec4 c = texel(p);
    if (c.w <= 0.0) {
        discard;  // no surface, or an item that takes no ink
    }
    bool edge = edge_along(c, fetch(p + ivec2(-1, 0)), fetch(p + ivec2(1, 0)))
             || edge_along(c, fetch(p + ivec2(0, -1)), fetch(p + ivec2(0, 1)));
    if (!edge) {
        discard;
    }
    frag_color = u_edge_color;
}
