// Device-memory bandwidth: each invocation copies 16-byte vectors from one buffer to another,
// a grid-stride loop so any buffer size runs on a fixed grid. Bytes moved = read + written.
// With FILL defined it writes the source's pattern instead (word w holds w * 2654435761), on the
// GPU: a buffer the host filled or mapped may sit in host memory on some drivers.
#version 430 core
-- Compute
layout(local_size_x = 256) in;
layout(std430, binding = 0) readonly buffer Src { uvec4 src[]; };
layout(std430, binding = 1) writeonly buffer Dst { uvec4 dst[]; };
uniform uint count;   // uvec4s to copy
uniform uint stride;  // invocations in the grid
void main() {
    for (uint i = gl_GlobalInvocationID.x; i < count; i += stride) {
#ifdef FILL
        // src is never read (count is never 0 here) but stays active, so both kernels bind alike
        dst[i] = (uvec4(0u, 1u, 2u, 3u) + 4u * i) * 2654435761u + (count == 0u ? src[0] : uvec4(0u));
#else
        dst[i] = src[i];
#endif
    }
}
