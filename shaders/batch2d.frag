#version 330 core
// Analytic 2D shapes with anti-aliased edges, evaluated in the shape's own (unrotated) pixel frame.
#include "common/sdf2d.glsl"

#define SHAPE_RECT 0      // param: corner radius (px)
#define SHAPE_ARROW 1     // param: dark rim width (px), 0 = none
#define SHAPE_RECEPTOR 2  // param: outline width (px), 0 = 8% of the size
#define SHAPE_MINE 3      // param: number of spikes, 0 = 8
#define SHAPE_HOLD 4      // param: roll stripe period (px), 0 = plain hold
#define SHAPE_CIRCLE 5    // param: ring width (px), 0 = filled
#define SHAPE_TEXTURED 6  // u_texture over the rect, tinted by the colour

in vec2 v_local;
in vec2 v_size;
in vec4 v_color;
in vec2 v_uv;
flat in int v_shape;
flat in float v_param;

uniform sampler2D u_texture;

out vec4 frag_color;

void main() {
    vec2 p = v_local;
    float s = min(v_size.x, v_size.y);
    vec3 rgb = v_color.rgb;
    float alpha;
    if (v_shape == SHAPE_RECT) {
        alpha = coverage(sd_round_box(p, 0.5 * v_size, v_param));
    } else if (v_shape == SHAPE_ARROW || v_shape == SHAPE_RECEPTOR) {
        // one polygon evaluation for both (a software rasteriser may run every branch)
        float d = sd_arrow(p / s) * s;
        if (v_shape == SHAPE_ARROW) {
            alpha = coverage(d);
            rgb *= 1.15 - 0.35 * (p.y / s + 0.5); // lit from the arrow's top edge
            if (v_param > 0.0) {
                rgb = mix(rgb, v_color.rgb * 0.3, coverage(-d - v_param));
            }
        } else {
            float stroke = v_param > 0.0 ? v_param : 0.08 * s;
            float outline = abs(d + 0.5 * stroke) - 0.5 * stroke; // a band just inside the silhouette
            alpha = max(coverage(outline), 0.15 * coverage(d));
        }
    } else if (v_shape == SHAPE_MINE) {
        float spikes = v_param > 0.0 ? floor(v_param + 0.5) : 8.0;
        float r = length(p) / s;
        float tip = abs(fract(atan(p.y, p.x) * spikes / 6.28318531) - 0.5) * 2.0; // 1 on a spike axis
        float f = r - 0.5 * (0.72 + 0.28 * tip);
        // the polar "distance" is not exact, so its screen-space gradient sets the AA width
        alpha = clamp(0.5 - f / max(fwidth(f), 1e-5), 0.0, 1.0);
        rgb = mix(rgb, vec3(0.08), 0.85 * coverage((r - 0.30) * s));
        rgb = mix(rgb, vec3(1.0), 0.8 * coverage((r - 0.11) * s));
    } else if (v_shape == SHAPE_HOLD) {
        alpha = coverage(sd_round_box(p, 0.5 * v_size, 0.0));
        float across = abs(p.x) / max(0.5 * v_size.x, 1.0);
        rgb *= 0.75 + 0.25 * (1.0 - across * across); // a rounded-tube look
        if (v_param > 0.0) {
            float u = (p.x + p.y) * 0.70710678;                   // pixels across diagonal stripes
            float q = mod(u + 0.5 * v_param, v_param) - 0.5 * v_param; // -period/2 .. period/2
            rgb *= mix(1.0, 0.5, coverage(abs(q) - 0.25 * v_param));
        }
    } else if (v_shape == SHAPE_CIRCLE) {
        float d = length(p) - 0.5 * s;
        if (v_param > 0.0) {
            d = abs(d + 0.5 * v_param) - 0.5 * v_param;
        }
        alpha = coverage(d);
    } else if (v_shape == SHAPE_TEXTURED) {
        vec4 texel = texture(u_texture, v_uv);
        rgb *= texel.rgb;
        alpha = texel.a * coverage(sd_round_box(p, 0.5 * v_size, 0.0));
    } else {
        alpha = 0.0;
    }
    alpha *= v_color.a;
    if (alpha <= 0.0) {
        discard;
    }
    frag_color = vec4(clamp(rgb, 0.0, 1.0), alpha);
}
