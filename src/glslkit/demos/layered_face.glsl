// glslkit demo layered: one face of the scene through one camera, no geometry shader (the
// reference for layered.glsl's six-in-one draw).
#version 400 core
uniform mat4 model;

-- Vertex
uniform mat4 viewProj;
in vec3 in_Position;
in vec3 in_Normal;
out vec3 gWorld;
out vec3 gNormal;
void main() {
    gWorld = (model * vec4(in_Position, 1.0)).xyz;
    gNormal = mat3(model) * in_Normal;
    gl_Position = viewProj * vec4(gWorld, 1.0);
}

-- Fragment
#include "layered_shade.glsl"
