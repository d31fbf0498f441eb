// Life, the lecture's baseline: a fragment shader with 9 texelFetch calls per cell.
#version 430 core
-- Vertex
#include "fullscreen_vertex.glsl"
-- Fragment
uniform usampler2D state;
out uint next;

uint cell(ivec2 p, ivec2 size) {
#if WRAP  // toroidal
    return texelFetch(state, (p + size) % size, 0).r;
#else     // dead border
    return all(greaterThanEqual(p, ivec2(0))) && all(lessThan(p, size)) ? texelFetch(state, p, 0).r : 0u;
#endif
}

void main() {
    ivec2 size = textureSize(state, 0);
    ivec2 p = ivec2(gl_FragCoord.xy);
    uint total = 0u;  // the cell and its 8 neighbours: 9 fetches
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
            total += cell(p + ivec2(dx, dy), size);
    uint self = texelFetch(state, p, 0).r;
    // total counts the cell itself: born at 3, survives at 3 or 4
    next = (total == 3u || (total == 4u && self == 1u)) ? 1u : 0u;
}
