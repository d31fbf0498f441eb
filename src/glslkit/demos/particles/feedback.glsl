// glslkit demo particles: the same step as transform feedback (the lecture-era way): a vertex
// shader reads one particle from the source buffer and writes it to the other.
#version 410 core
#include "update.glsl"
-- Vertex
in vec4 inPosition;
in vec4 inVelocity;
out vec4 outPosition;
out vec4 outVelocity;

void main() {
    vec4 p = inPosition, v = inVelocity;
    advance(uint(gl_VertexID), p, v);
    outPosition = p;
    outVelocity = v;
}
