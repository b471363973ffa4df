// Pixel coordinates (origin at the top-left corner, y down) to clip space, for 2D layout in pixels.
vec2 pixel_to_clip(vec2 pixel, vec2 viewport) {
    vec2 ndc = pixel / viewport * 2.0 - 1.0;
    return vec2(ndc.x, -ndc.y);
}

// Rotate a y-down offset by `angle` radians; positive angles turn clockwise on screen.
vec2 rotate_screen(vec2 v, float angle) {
    float c = cos(angle);
    float s = sin(angle);
    return vec2(c * v.x - s * v.y, s * v.x + c * v.y);
}
