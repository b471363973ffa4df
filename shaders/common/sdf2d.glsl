// Signed distance functions in 2D (negative inside) and pixel coverage for anti-aliased edges.

// Coverage of a pixel whose centre is `d` pixels outside an edge: a 1-pixel linear ramp.
float coverage(float d) {
    return clamp(0.5 - d, 0.0, 1.0);
}

// Box of half extents `b` with corners rounded by `r` (clamped so it never exceeds the box).
float sd_round_box(vec2 p, vec2 b, float r) {
    r = clamp(r, 0.0, min(b.x, b.y));
    vec2 q = abs(p) - b + r;
    return length(max(q, 0.0)) + min(max(q.x, q.y), 0.0) - r;
}

// A DDR arrow pointing left (-x) in the unit box [-0.5, 0.5]^2, y down: a chevron head and a shaft.
const int ARROW_POINTS = 9;
const vec2 ARROW[ARROW_POINTS] = vec2[ARROW_POINTS](
    vec2(-0.47, 0.00),                                         // tip
    vec2(-0.03, -0.44), vec2(0.11, -0.30), vec2(-0.06, -0.13),  // upper wing: outer, back, joint
    vec2(0.45, -0.13), vec2(0.45, 0.13),                        // shaft end
    vec2(-0.06, 0.13), vec2(0.11, 0.30), vec2(-0.03, 0.44)      // lower wing: joint, back, outer
);
const float ARROW_ROUNDING = 0.03;

// Exact distance to the arrow polygon: nearest edge, with the sign from an even-odd crossing count.
float sd_arrow(vec2 p) {
    float nearest = 1e9;
    bool inside = false;
    for (int i = 0; i < ARROW_POINTS; i++) {
        vec2 a = ARROW[i];
        vec2 b = ARROW[(i + 1) % ARROW_POINTS];
        vec2 edge = b - a;
        vec2 rel = p - a;
        vec2 off = rel - edge * clamp(dot(rel, edge) / dot(edge, edge), 0.0, 1.0);
        nearest = min(nearest, dot(off, off));
        // does a ray from p towards +x cross this edge?
        if ((a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * edge.x / edge.y) {
            inside = !inside;
        }
    }
    return (inside ? -1.0 : 1.0) * sqrt(nearest) - ARROW_ROUNDING;
}
