// The sky shaded at reduced resolution (game.render.sky), scaled up over the viewport with bilinear filtering.
in vec2 v_ndc;

uniform sampler2D u_sky;

out vec4 frag_color;

void main() {
    frag_color = vec4(texture(u_sky, v_ndc * 0.5 + 0.5).rgb, 1.0);
}
