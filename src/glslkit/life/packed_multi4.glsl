// packed_multi.glsl with four words (128 cells) per invocation: a row then costs 6 shared
// loads for 4 words instead of 12, which is what limits llvmpipe. Needs words % 4 == 0.
#version 430 core
-- Compute
#ifndef QUADS  // set by glslkit.life for the board; these let `glslkit check` compile it
#define QUADS 8
#define BAND 64
#define GENS 16
#endif
layout(local_size_x = QUADS) in;
layout(std430, binding = 0) readonly buffer Src { uvec4 src[]; };
layout(std430, binding = 1) writeonly buffer Dst { uvec4 dst[]; };
uniform int rows;  // board height
uniform int tail;  // valid bits in the last word of a row, 1..32
uniform int wrap;  // 1: toroidal, 0: dead border
#define H (BAND + 2 * GENS)
shared uvec4 band[2][H][QUADS];

int q, LEFT, RIGHT;
bool HAS_LEFT, HAS_RIGHT;
uvec4 MASK;

// (west-shifted, itself, east-shifted) for the 4 words of this invocation in band row i
void row(int buf, int i, out uvec4 west, out uvec4 c, out uvec4 east) {
    c = band[buf][i][q];
    uint lw = HAS_LEFT ? band[buf][i][LEFT].w : 0u;
    uint rw = HAS_RIGHT ? band[buf][i][RIGHT].x : 0u;
    uint carryW = (q == 0) ? ((lw >> uint(tail - 1)) & 1u) : (lw >> 31u);
    uint carryE = (q == QUADS - 1) ? ((rw & 1u) << uint(tail - 1)) : (rw << 31u);
    west = (c << 1u) | uvec4(carryW, c.x >> 31u, c.y >> 31u, c.z >> 31u);
    east = (c >> 1u) | uvec4(c.y << 31u, c.z << 31u, c.w << 31u, carryE);
}

#define LIFE_T uvec4
#include "lifeword.glsl"

void main() {
    q = int(gl_LocalInvocationID.x);
    int y0 = int(gl_WorkGroupID.x) * BAND - GENS;
    LEFT = q == 0 ? QUADS - 1 : q - 1;
    RIGHT = q == QUADS - 1 ? 0 : q + 1;
    HAS_LEFT = q > 0 || wrap == 1;
    HAS_RIGHT = q < QUADS - 1 || wrap == 1;
    MASK = uvec4(0xFFFFFFFFu);
    if (q == QUADS - 1 && tail < 32) MASK.w = (1u << uint(tail)) - 1u;

    for (int i = 0; i < H; ++i) {
        int y = y0 + i;
        uvec4 v = uvec4(0u);
        // % of a negative int is undefined in GLSL (llvmpipe computes it unsigned): lift y first
        if (wrap == 1) v = src[((y + rows * (GENS / rows + 1)) % rows) * QUADS + q];
        else if (y >= 0 && y < rows) v = src[y * QUADS + q];
        band[0][i][q] = v;
    }
    barrier();

    int from = 0;
    for (int g = 0; g < GENS; ++g) {
        int to = 1 - from;
        uvec4 aw, ac, ae, hw, hc, he, bw, bc, be;
        row(from, g, aw, ac, ae);
        row(from, g + 1, hw, hc, he);
        for (int i = g + 1; i < H - 1 - g; ++i) {
            row(from, i + 1, bw, bc, be);
            int y = y0 + i;
            uvec4 result = uvec4(0u);
            if (wrap == 1 || (y >= 0 && y < rows))
                result = lifeWord(aw, ac, ae, hw, he, bw, bc, be, hc) & MASK;
            band[to][i][q] = result;
            aw = hw; ac = hc; ae = he;
            hw = bw; hc = bc; he = be;
        }
        barrier();
        from = to;
    }

    for (int i = GENS; i < GENS + BAND; ++i) {
        int y = y0 + i;
        if (y >= 0 && y < rows) dst[y * QUADS + q] = band[from][i][q];
    }
}
