#version 330 core
// Shadow-map depth pass: casters seen from the spotlight. Only depth is written (no colour attachment);
// the slope-scaled polygon offset is set on the CPU (glPolygonOffset), not here.

in vec3 in_position;

uniform mat4 u_light_mvp;  // light projection * light view * model

void main() {
    gl_Position = u_light_mvp * vec4(in_position, 1.0);
}
