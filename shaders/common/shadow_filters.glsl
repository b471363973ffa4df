// Shadow-map visibility of a fragment for the spotlight: 1 = lit, 0 = in shadow, fractions in penumbrae.
// Include after common/lighting.glsl (uses u_light_pos_eye, u_light_dir_eye). The effect
// defines exactly one SHADOW_FILTER_{NONE,BILINEAR,GAUSS3,POISSON,PCSS}, and POISSON_TAPS.
//
// Bias against acne has two parts. The depth pass pushes stored depth away from the light with a
// slope-scaled polygon offset (set on the CPU). Here the receiver moves along its normal by
// u_normal_offset texels (a texel's world size at the receiver's distance), scaled by sin(angle to the
// light): a surface facing the light head-on has a flat depth and needs none, a grazing one the most. The
// offset also grows with the filter's radius, since a wide kernel compares against depths further away
// on a sloped receiver. Outside the light's frustum (behind the light, off the map, beyond the far plane)
// counts as lit.

uniform sampler2DShadow u_shadow_map;  // LEQUAL compare; with GL_LINEAR one tap is a 2x2 bilinear PCF
uniform sampler2D u_shadow_depth;      // the same texture through a nearest, non-compare sampler object
uniform mat4 u_eye_to_shadow;          // eye space -> shadow texture space (xy in [0,1], z = depth), times w
uniform float u_shadow_size;           // map side in texels
uniform float u_shadow_texel;          // world size of one texel per unit of distance along the light axis
uniform float u_normal_offset;         // texels
uniform float u_filter_radius;         // texels: the filter's footprint (SHADOW_FILTERS in effect_params.py)
uniform vec2 u_poisson[POISSON_TAPS];  // taps in the unit disk
uniform float u_light_size;            // pcss: world width of the (area) light
uniform float u_pcss_max_radius;       // pcss: largest search / filter radius, texels
uniform vec2 u_shadow_depth_range;     // pcss: the light's near and far distances

const float TWO_PI = 6.28318530718;

// World size of one shadow texel at the fragment (the light's frustum widens with distance).
float shadow_texel_world(vec3 pos_eye) {
    return u_shadow_texel * max(dot(pos_eye - u_light_pos_eye, u_light_dir_eye), 1e-4);
}

// Shadow texture coordinates (xyz) of the receiver pushed along its unit normal n; w < 0 marks "behind the
// light". n_dot_l is max(N.L, 0) from light_terms.
vec4 shadow_coord(vec3 pos_eye, vec3 n, float n_dot_l, float radius_texels) {
    float cos_t = min(n_dot_l, 1.0);
    float sin_t = sqrt(1.0 - cos_t * cos_t);
    float push = u_normal_offset * (1.0 + radius_texels) * sin_t * shadow_texel_world(pos_eye);
    vec4 c = u_eye_to_shadow * vec4(pos_eye + n * push, 1.0);
    return c.w > 0.0 ? vec4(c.xyz / c.w, 1.0) : vec4(0.0, 0.0, 0.0, -1.0);
}

bool outside_light(vec4 c) {
    return c.w < 0.0 || any(lessThan(c.xy, vec2(0.0))) || any(greaterThan(c.xyz, vec3(1.0)));
}

// One hardware compare: 2x2 bilinear PCF with GL_LINEAR, and lit beyond the edge (border depth 1).
// Explicit level 0 (the map has no mipmaps): lookups stay defined inside the caller's branches.
float shadow_tap(vec2 uv, float depth) {
    return textureLod(u_shadow_map, vec3(uv, depth), 0.0);
}

// A per-pixel hash in [0, 1) (integer mixing), so that the rotated disk turns banding into noise.
float shadow_hash(vec2 pixel) {
    uvec2 q = uvec2(ivec2(pixel));
    uint h = q.x * 0x8da6b343u ^ q.y * 0xd8163841u;
    h ^= h >> 16u;
    h *= 0x7feb352du;
    h ^= h >> 15u;
    h *= 0x846ca68bu;
    h ^= h >> 16u;
    return float(h) * (1.0 / 4294967296.0);
}

mat2 shadow_rotation() {
    float angle = TWO_PI * shadow_hash(gl_FragCoord.xy);
    float s = sin(angle);
    float c = cos(angle);
    return mat2(c, s, -s, c);
}

// Rotated Poisson disk of hardware taps, radius in texels.
float poisson_pcf(vec4 c, float radius_texels, mat2 rotation) {
    vec2 scale = vec2(radius_texels / u_shadow_size);
    float sum = 0.0;
    for (int i = 0; i < POISSON_TAPS; ++i) {
        sum += shadow_tap(c.xy + rotation * u_poisson[i] * scale, c.z);
    }
    return sum / float(POISSON_TAPS);
}

// Distance along the light axis of a stored (perspective) depth value.
float shadow_linear_depth(float depth) {
    float near = u_shadow_depth_range.x;
    float far = u_shadow_depth_range.y;
    return 2.0 * near * far / (far + near - (depth * 2.0 - 1.0) * (far - near));
}

// Percentage-closer soft shadows: the average blocker depth found around the receiver sets the penumbra
// width of an area light u_light_size wide, W * (d_receiver - d_blocker) / d_blocker, so shadows are hard
// where the caster touches the receiver and soften with distance.
float pcss(vec3 pos_eye, vec3 n, float n_dot_l) {
    float light_texels = u_light_size / shadow_texel_world(pos_eye);  // the light's width, texels at receiver
    vec4 c = shadow_coord(pos_eye, n, n_dot_l, 1.0);
    if (outside_light(c)) {
        return 1.0;
    }
    mat2 rotation = shadow_rotation();
    // blockers within this radius can hide part of the light from the receiver (down to a third of its depth)
    vec2 search = vec2(clamp(light_texels, 1.0, u_pcss_max_radius) / u_shadow_size);
    float blocker_sum = 0.0;
    float blockers = 0.0;
    for (int i = 0; i < POISSON_TAPS; ++i) {
        float depth = textureLod(u_shadow_depth, c.xy + rotation * u_poisson[i] * search, 0.0).r;
        if (depth < c.z) {
            blocker_sum += depth;
            blockers += 1.0;
        }
    }
    if (blockers == 0.0) {
        return 1.0;
    }
    float receiver = shadow_linear_depth(c.z);
    float blocker = shadow_linear_depth(blocker_sum / blockers);
    float radius = clamp(0.5 * light_texels * (receiver - blocker) / blocker, 1.0, u_pcss_max_radius);
    return poisson_pcf(shadow_coord(pos_eye, n, n_dot_l, radius), radius, rotation);
}

// Visibility of the receiver at pos_eye with unit normal n and n_dot_l = max(N.L, 0) (from light_terms).
float shadow_visibility(vec3 pos_eye, vec3 n, float n_dot_l) {
#if defined(SHADOW_FILTER_PCSS)
    return pcss(pos_eye, n, n_dot_l);
#else
    vec4 c = shadow_coord(pos_eye, n, n_dot_l, u_filter_radius);
    if (outside_light(c)) {
        return 1.0;
    }
#if defined(SHADOW_FILTER_NONE)
    // one nearest compare of raw depth (LEQUAL like the hardware compare)
    ivec2 texel = min(ivec2(c.xy * u_shadow_size), ivec2(int(u_shadow_size) - 1));
    return c.z <= texelFetch(u_shadow_depth, texel, 0).r ? 1.0 : 0.0;
#elif defined(SHADOW_FILTER_BILINEAR)
    return shadow_tap(c.xy, c.z);
#elif defined(SHADOW_FILTER_GAUSS3)
    // The 1-2-1 / 2-4-2 / 1-2-1 kernel over 3x3 texels in four bilinear taps: a bilinear compare half a
    // texel off-centre weighs a 2x2 block 1/4 each, and the four diagonal taps sum to exactly that kernel.
    vec2 h = vec2(0.5 / u_shadow_size);
    return 0.25 * (shadow_tap(c.xy + vec2(-h.x, -h.y), c.z) + shadow_tap(c.xy + vec2(h.x, -h.y), c.z)
                 + shadow_tap(c.xy + vec2(-h.x, h.y), c.z) + shadow_tap(c.xy + h, c.z));
#else
    return poisson_pcf(c, u_filter_radius, shadow_rotation());
#endif
#endif
}
