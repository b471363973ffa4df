// Sky dome colour from the world-space view ray: a top / horizon / bottom gradient, with optional
// clouds (SKY_CLOUDS): fbm noise, baked into a tileable texture by game.render.sky.cloud_noise, on a plane
// above the camera, drifting with the wind.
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
uniform float u_cloud_height;    // height of the cloud plane above the camera, metres
uniform vec2 u_cloud_offset;     // wind drift so far, metres (x, z)
uniform sampler2D u_cloud_noise; // fbm in [0, 1], tiling the cloud plane
uniform float u_cloud_period_m;  // metres of cloud plane one texture repeat covers (feature size x cells)
#endif

out vec4 frag_color;

void main() {
    vec4 h = u_inv_view_proj * vec4(v_ndc, 0.0, 1.0);
    vec3 dir = h.xyz / h.w;
    float len2 = dot(dir, dir);
    dir = len2 > 1e-24 ? dir * inversesqrt(len2) : vec3(0.0, 0.0, -1.0);
    float e = dir.y;
    vec3 color = e >= 0.0 ? mix(u_horizon, u_top, pow(e, 0.5))
                          : mix(u_horizon, u_bottom, pow(-e, 0.35));
#ifdef SKY_CLOUDS
    // looked up for every pixel, with no branch around it: the mip level needs derivatives from all neighbours
    vec2 uv = (dir.xz / max(e, 0.01) * u_cloud_height + u_cloud_offset) / u_cloud_period_m;
    float n = texture(u_cloud_noise, uv).r;
    float edge = 1.0 - u_cloud_coverage;
    float density = smoothstep(edge - 0.08, edge + 0.12, n);
    float fade = smoothstep(0.01, 0.2, e);  // none at and below the horizon, thin towards it
    color = mix(color, u_cloud_color * (0.85 + 0.15 * n), density * fade * 0.9);
#endif
    frag_color = vec4(color, 1.0);
}
