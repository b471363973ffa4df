// Synthetic tracker rig: the dancer's body parts (game.dancer meshes) seen through an OpenCV-style camera.
in vec3 in_position;
in vec3 in_normal;

uniform mat4 u_mvp;
uniform mat4 u_model;  // rigid: its 3x3 part turns normals too

out vec3 v_normal;

void main() {
    gl_Position = u_mvp * vec4(in_position, 1.0);
    v_normal = mat3(u_model) * in_normal;
}
