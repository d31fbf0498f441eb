// glslkit's vertex stage for fragment-only effects: one triangle that covers the target,
// made from gl_VertexID alone (no vertex inputs). GLSLKIT_FEED(_gk_p), written by glslkit,
// gives each input of the fragment shader a value from p, which runs 0..1 over the target.
void main() {
    vec2 _gk_p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);
    gl_Position = vec4(_gk_p * 2.0 - 1.0, 0.0, 1.0);
    GLSLKIT_FEED(_gk_p);
}
