// Sky dome colour from the world-space view ray: a top / horizon / bottom gradient, with optional
// procedural clouds (value-noise fbm on a plane SKY_CLOUDS above the camera, drifting with the wind).
// u_inv_view_proj is inverse(proj * view-rotation): the camera sits at the origin, so a point on the
// pixel's ray, divided by its w, is the ray direction itself.
in vec2 v_ndc;

uniform mat4 u_inv_view_proj;
uniform vec3 u_top;
uniform vec3 u_horizon;
uniform vec3 u_bottom;

#ifdef SKY_CLOUDS
uniform float u_cloud_coverage;  // 0..1
uniform vec3 u_cloud_color;
uniform float u_cloud_scale;     // feature size, metres
uniform float u_cloud_height;    // height of the cloud plane above the camera, metres
uniform vec2 u_cloud_offset;     // wind drift so far, metres (x, z)
#endif

out vec4 frag_color;

#ifdef SKY_CLOUDS
float hash(vec2 cell) {
    // integer mix of the lattice cell (multiply by large odd constants, xor-shift), mapped to [0, 1]
    uvec2 q = uvec2(ivec2(cell));
    uint h = q.x * 0x8da6b343u ^ q.y * 0xd8163841u;
    h ^= h >> 15;
    h *= 0x2c1b3c6du;
    h ^= h >> 12;
    return float(h) * (1.0 / 4294967295.0);
}

float value_noise(vec2 p) {
    vec2 i = floor(p);
    vec2 f = fract(p);
    vec2 u = f * f * (3.0 - 2.0 * f);
    return mix(mix(hash(i), hash(i + vec2(1.0, 0.0)), u.x),
               mix(hash(i + vec2(0.0, 1.0)), hash(i + vec2(1.0, 1.0)), u.x), u.y);
}

float fbm(vec2 p) {
    float sum = 0.0;
    float amplitude = 0.5;
    for (int octave = 0; octave < 5; ++octave) {
        sum += amplitude * value_noise(p);
        p = mat2(1.6, 1.2, -1.2, 1.6) * p;  // rotate and scale between octaves: fewer grid artefacts
        amplitude *= 0.5;
    }
    return sum / 0.96875;  // normalise the 5 octaves' total amplitude to 1
}
#endif

void main() {
    vec4 h = u_inv_view_proj * vec4(v_ndc, 0.0, 1.0);
    vec3 dir = h.xyz / h.w;
    float len2 = dot(dir, dir);
    dir = len2 > 1e-24 ? dir * inversesqrt(len2) : vec3(0.0, 0.0, -1.0);
    float e = dir.y;
    vec3 color = e >= 0.0 ? mix(u_horizon, u_top, pow(e, 0.5))
                          : mix(u_horizon, u_bottom, pow(-e, 0.35));
#ifdef SKY_CLOUDS
    if (e > 0.01) {
        vec2 p = (dir.xz / e * u_cloud_height + u_cloud_offset) / u_cloud_scale;
        float n = fbm(p);
        float edge = 1.0 - u_cloud_coverage;
        float density = smoothstep(edge - 0.08, edge + 0.12, n);
        float fade = smoothstep(0.01, 0.2, e);  // thin out towards the horizon, where the plane aliases
        color = mix(color, u_cloud_color * (0.85 + 0.15 * n), density * fade * 0.9);
    }
#endif
    frag_color = vec4(color, 1.0);
}
