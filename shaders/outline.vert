// Toon effect, ink outline: the inverted hull. Each vertex is pushed out along its normal's direction
// on screen, by a fixed number of pixels, in clip space (offset * w), so the ink line keeps the same
// width at any distance and viewport size. Front faces are culled by the caller: only the hull's back
// faces remain, and the depth test hides them wherever the object itself covers them.
in vec3 in_position;
in vec3 in_normal;

uniform mat4 u_model;
uniform mat4 u_view;
uniform mat4 u_proj;
uniform mat3 u_normal_matrix;
uniform vec2 u_viewport;          // pixels
uniform float u_outline_width_px;

void main() {
    vec4 pos_eye = u_view * u_model * vec4(in_position, 1.0);
    vec4 clip = u_proj * pos_eye;
    vec4 clip_n = u_proj * vec4(u_normal_matrix * in_normal, 0.0);
    // Screen direction of the normal: the derivative of ndc = clip.xy / clip.w along n, times w^2 (> 0),
    // then scaled to pixels so the aspect ratio does not bend it.
    vec2 dir_px = (clip_n.xy * clip.w - clip.xy * clip_n.w) * u_viewport;
    float len2 = dot(dir_px, dir_px);
    // a zero normal (or one pointing straight at the camera) gives no direction: no offset, no NaN
    vec2 dir = len2 > 1e-30 ? dir_px * inversesqrt(len2) : vec2(0.0);
    clip.xy += dir * (2.0 * u_outline_width_px / u_viewport) * clip.w;
    gl_Position = clip;
}
