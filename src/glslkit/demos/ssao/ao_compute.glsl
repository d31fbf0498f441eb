// SSAO, pass 2 as a compute shader: the same occlusion, one invocation a texel of the image.
#version 430 core
-- Compute
layout(local_size_x = 8, local_size_y = 8) in;
#include "ao_common.glsl"
layout(r32f, binding = 0) uniform writeonly image2D aoImage;
void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(aoImage);
    if (any(greaterThanEqual(p, size))) return;
    vec2 uv = (vec2(p) + 0.5) / vec2(size);
    imageStore(aoImage, p, vec4(occlusion(uv, vec2(p) + 0.5)));
}
