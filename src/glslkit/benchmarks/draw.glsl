// The draw-overhead benchmark's effect: a cube moved by one float uniform, optionally one
// instance per cube of a grid (gl_InstanceID picks its place).
#version 410 core
uniform float t;
uniform int columns;
-- Vertex
in vec3 in_Position;
out vec3 vColor;
void main() {
    vec2 cell = vec2(gl_InstanceID % columns, gl_InstanceID / columns);
    vec2 at = (cell + 0.5) / float(columns) * 2.0 - 1.0;
    vec3 p = in_Position * (0.4 / float(columns)) + vec3(at + vec2(sin(t), 0.0) * 0.01, 0.0);
    vColor = in_Position * 0.5 + 0.5;
    gl_Position = vec4(p.xy, p.z * 0.1 + 0.5, 1.0);
}
-- Fragment
in vec3 vColor;
out vec4 color;
void main() { color = vec4(vColor, 1.0); }
