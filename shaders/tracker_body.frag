// Synthetic tracker rig: a body part's linear colour, lit by one directional light plus ambient, to sRGB.
in vec3 v_normal;

uniform vec3 u_color;
uniform vec3 u_light;  // unit direction towards the light, mat frame

out vec4 frag_color;

void main() {
    float lambert = max(dot(normalize(v_normal), u_light), 0.0);
    frag_color = vec4(pow(u_color * (0.3 + 0.7 * lambert), vec3(1.0 / 2.2)), 1.0);
}
