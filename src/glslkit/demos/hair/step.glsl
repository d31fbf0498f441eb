// glslkit demo hair: one step of every strand, one invocation a strand. Verlet integration
// (position and previous position, no velocities), pushed out of the head (a sphere at the
// origin), then follow-the-leader: each node is put back at one segment length from the node
// before it, and out of the head once more, which may change a segment lying on the head by
// about a percent. Node 0, the root, stays where it grew.
#version 430
layout(local_size_x = 64) in;
layout(std430) buffer Nodes { vec4 node[]; };      // xyz, w unused
layout(std430) buffer Previous { vec4 previous[]; };
layout(std430) readonly buffer Roots { vec4 root[]; };  // xyz on the head, w: segment length
uniform uint strands;
uniform uint nodes;             // per strand
uniform float dt = 0.016666668;
uniform vec3 gravity = vec3(0.0, -9.8, 0.0);
uniform vec3 wind = vec3(0.0);
uniform float damping = 0.985;
uniform float headRadius = 1.0;

void main() {
    uint s = gl_GlobalInvocationID.x;
    if (s >= strands) return;
    uint first = s * nodes;
    float segment = root[s].w;
    vec3 before = root[s].xyz;
    node[first] = vec4(before, 1.0);
    previous[first] = vec4(before, 1.0);
    for (uint i = 1u; i < nodes; ++i) {
        vec3 p = node[first + i].xyz;
        vec3 q = previous[first + i].xyz;
        vec3 next = p + (p - q) * damping + (gravity + wind) * dt * dt;
        float r = length(next);
        if (r < headRadius) next *= headRadius / r;            // out of the head, then
        vec3 d = next - before;
        next = before + d * (segment / max(length(d), 1e-6));  // follow the leader
        r = length(next);
        if (r < headRadius) next *= headRadius / r;            // and out again (a hair longer)
        previous[first + i] = vec4(p, 1.0);
        node[first + i] = vec4(next, 1.0);
        before = next;
    }
}
