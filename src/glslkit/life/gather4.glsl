// Life with 4 plain textureGather calls (2x2 blocks around texel corners) covering the 9 cells.
// One call more than the textureGatherOffsets variant, and twice as fast on llvmpipe, which
// runs textureGatherOffsets as four separate fetches.
#version 430 core
-- Vertex
#include "fullscreen_vertex.glsl"
-- Fragment
uniform sampler2D state;
out float next;
void main() {
    vec2 size = vec2(textureSize(state, 0));
    vec2 p = gl_FragCoord.xy;          // (x + 0.5, y + 0.5)
    // textureGather at a texel corner returns the 2x2 block around it: (i0j1, i1j1, i1j0, i0j0)
    vec4 a = textureGather(state, (p - 0.5) / size);             // x-1..x,   y-1..y
    vec4 d = textureGather(state, (p + 0.5) / size);             // x..x+1,   y..y+1
    vec4 b = textureGather(state, (p + vec2(1.5, -0.5)) / size); // x+1..x+2, y-1..y
    vec4 c = textureGather(state, (p + vec2(-0.5, 1.5)) / size); // x-1..x,   y+1..y+2
    float self = a.y;                                   // (x, y) is a's i1j1
    float n = a.x + a.z + a.w                           // (x-1,y) (x,y-1) (x-1,y-1)
            + d.x + d.y + d.z                           // (x,y+1) (x+1,y+1) (x+1,y)
            + b.w + c.w;                                // (x+1,y-1) (x-1,y+1)
    uint k = uint(n + 0.5);
    next = (k == 3u || (k == 2u && self > 0.5)) ? 1.0 : 0.0;
}
