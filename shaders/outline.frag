// Toon effect, ink outline: flat ink colour.
uniform vec4 u_outline_color;

out vec4 frag_color;

void main() {
    frag_color = u_outline_color;
}
