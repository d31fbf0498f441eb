// Device-memory bandwidth: each invocation copies 16-byte vectors from one buffer to another,
// a grid-stride loop so any buffer size runs on a fixed grid. Bytes moved = read + written.
#version 430 core
-- Compute
layout(local_size_x = 256) in;
layout(std430, binding = 0) readonly buffer Src { uvec4 src[]; };
layout(std430, binding = 1) writeonly buffer Dst { uvec4 dst[]; };
uniform uint count;   // uvec4s to copy
uniform uint stride;  // invocations in the grid
void main() {
    for (uint i = gl_GlobalInvocationID.x; i < count; i += stride) dst[i] = src[i];
}
