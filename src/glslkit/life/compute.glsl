// Life in a compute shader: one byte per cell (r8ui images), an 18x18 shared-memory tile per
// 16x16 work group, so each cell is loaded about 1.27 times instead of 9.
#version 430 core
-- Compute
layout(local_size_x = 16, local_size_y = 16) in;
layout(r8ui, binding = 0) uniform readonly uimage2D src;
layout(r8ui, binding = 1) uniform writeonly uimage2D dst;
uniform int wrap;
shared uint tile[18][18];

void main() {
    ivec2 size = imageSize(src);
    ivec2 origin = ivec2(gl_WorkGroupID.xy) * 16 - 1;
    for (int i = int(gl_LocalInvocationIndex); i < 18 * 18; i += 256) {
        ivec2 t = ivec2(i % 18, i / 18);
        ivec2 p = origin + t;
        uint v = 0u;
        if (wrap == 1) v = imageLoad(src, (p + size) % size).r;
        else if (all(greaterThanEqual(p, ivec2(0))) && all(lessThan(p, size))) v = imageLoad(src, p).r;
        tile[t.y][t.x] = v;
    }
    barrier();
    ivec2 g = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(g, size))) return;
    ivec2 l = ivec2(gl_LocalInvocationID.xy) + 1;
    uint total = 0u;
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
            total += tile[l.y + dy][l.x + dx];
    uint self = tile[l.y][l.x];
    imageStore(dst, g, uvec4((total == 3u || (total == 4u && self == 1u)) ? 1u : 0u));
}
