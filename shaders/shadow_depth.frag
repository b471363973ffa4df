#version 330 core
// Depth-only pass: the rasteriser writes gl_FragCoord.z (plus polygon offset) into the depth texture.

void main() {
}
