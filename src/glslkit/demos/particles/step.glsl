// glslkit demo particles: one simulation step in a compute shader, in place.
#version 430
layout(local_size_x = 256) in;
struct Particle { vec4 position; vec4 velocity; };
layout(std430) buffer Particles { Particle particles[]; };
uniform uint count;
#include "update.glsl"

void main() {
    uint id = gl_GlobalInvocationID.x;
    if (id >= count) return;
    vec4 p = particles[id].position, v = particles[id].velocity;
    advance(id, p, v);
    particles[id].position = p;
    particles[id].velocity = v;
}
