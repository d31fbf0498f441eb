// An animated full-screen effect: `time` and `resolution` are filled by glslkit.
// glslkit render examples/plasma.glsl --frames 60 --fps 30 -o plasma.gif
#version 400 core
uniform float time;
uniform vec2 resolution;
-- Vertex
in vec3 in_Position;
void main() { gl_Position = vec4(in_Position, 1.0); }
-- Fragment
out vec4 color;
void main() {
    vec2 p = gl_FragCoord.xy / resolution * 6.0;
    float v = sin(p.x + time) + sin(p.y * 1.3 - time * 1.7) + sin(length(p - 3.0) * 2.0 - time * 2.3);
    color = vec4(0.5 + 0.5 * sin(v + vec3(0.0, 2.1, 4.2)), 1.0);
}
