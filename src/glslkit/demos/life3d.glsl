// glslkit demo life3d: one cube per live cell, the last generations stacked upwards,
// all in one instanced draw. gl_InstanceID picks the cell from a storage buffer.
#version 430 core
uniform mat4 projMatrix;
uniform mat4 modelviewMatrix;
uniform float generations = 1.0;
uniform vec2 board;  // columns, rows

-- Vertex
layout(std430, binding = 0) readonly buffer Cells { ivec4 cell[]; };  // x, row, age, 0
in vec3 in_Position;
in vec3 in_Normal;
out vec3 vNormal;
out float vAge;
void main() {
    ivec4 c = cell[gl_InstanceID];
    vec3 centre = vec3(float(c.x) - 0.5 * board.x + 0.5, generations - 1.0 - float(c.z), float(c.y) - 0.5 * board.y + 0.5);  // newest on top
    vNormal = in_Normal;
    vAge = float(c.z) / max(generations - 1.0, 1.0);
    gl_Position = projMatrix * modelviewMatrix * vec4(centre + 0.4 * in_Position, 1.0);
}

-- Fragment
in vec3 vNormal;
in float vAge;
out vec4 out_Color;
void main() {
    vec3 light = normalize(vec3(0.4, 1.0, 0.3));
    float lambert = 0.35 + 0.65 * max(dot(normalize(vNormal), light), 0.0);
    vec3 young = vec3(1.0, 0.8, 0.3), old = vec3(0.25, 0.35, 0.8);
    out_Color = vec4(mix(young, old, vAge) * lambert, 1.0);
}
