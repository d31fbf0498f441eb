// The std140 traps, in one file: glslkit layout examples/blocks.glsl --verify
#version 430 core

struct Light {
    vec3 position;   // vec3 aligns to 16 ...
    float radius;    // ... and a float fits in its last 4 bytes
    vec4 color;
};

layout(std140, binding = 0) uniform Scene {
    mat4 viewProj;
    mat3 normalMatrix;   // three vec4 columns: 48 bytes, not 36
    vec3 ambient;
    float exposure;      // offset 124: right after the vec3
    float weights[4];    // a 16-byte stride in std140
    Light lights[2];
    int lightCount;
    bool shadows;
};

layout(std430, binding = 1) buffer Particles {
    float weights[4];    // a 4-byte stride in std430
    vec2 positions[];
} particles;
