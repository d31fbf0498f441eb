// glslkit's vertex stage for fragment-only GLSL ES 1.00 (WebGL 1) effects: ES 1.00 has no
// gl_VertexID, so the covering triangle comes from the full-screen mesh's positions
// ((-1, -1), (3, -1), (-1, 3)). GLSLKIT_FEED(_gk_p), written by glslkit, gives each varying of
// the fragment shader a value from p, which runs 0..1 over the target.
attribute vec3 _gk_position;
void main() {
    vec2 _gk_p = _gk_position.xy * 0.5 + 0.5;
    gl_Position = vec4(_gk_position.xy, 0.0, 1.0);
    GLSLKIT_FEED(_gk_p);
}
