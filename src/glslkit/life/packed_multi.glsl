// Life on bit-packed rows, several generations per dispatch (temporal blocking).
// One work group holds a band of BAND rows plus GENS halo rows above and below, whole rows
// wide (one invocation per word), in shared memory; it advances them GENS generations,
// losing one halo row on each side per generation, then writes the BAND middle rows.
// That trades (BAND + 2 GENS) / BAND of redundant work for GENS times fewer dispatches,
// which pays on llvmpipe, where a dispatch costs about 250 us.
#version 430 core
-- Compute
#ifndef WORDS  // set by glslkit.life for the board; these let `glslkit check` compile it
#define WORDS 32
#define BAND 64
#define GENS 16
#endif
layout(local_size_x = WORDS) in;
layout(std430, binding = 0) readonly buffer Src { uint src[]; };
layout(std430, binding = 1) writeonly buffer Dst { uint dst[]; };
uniform int rows;  // board height
uniform int tail;  // valid bits in the last word of a row, 1..32
uniform int wrap;  // 1: toroidal, 0: dead border
#define H (BAND + 2 * GENS)
shared uint band[2][H][WORDS];

int w, LEFT, RIGHT;
bool HAS_LEFT, HAS_RIGHT;
uint MASK;

uvec3 row(int buf, int i) {
    uint c = band[buf][i][w];
    uint l = HAS_LEFT ? band[buf][i][LEFT] : 0u;
    uint r = HAS_RIGHT ? band[buf][i][RIGHT] : 0u;
    uint west = (c << 1u) | ((w == 0) ? ((l >> uint(tail - 1)) & 1u) : (l >> 31u));
    uint east = (w == WORDS - 1) ? ((c >> 1u) | ((r & 1u) << uint(tail - 1))) : ((c >> 1u) | (r << 31u));
    return uvec3(west, c, east);
}

#define LIFE_T uint
#include "lifeword.glsl"

void main() {
    w = int(gl_LocalInvocationID.x);
    int y0 = int(gl_WorkGroupID.x) * BAND - GENS;  // board row of band row 0
    LEFT = w == 0 ? WORDS - 1 : w - 1;
    RIGHT = w == WORDS - 1 ? 0 : w + 1;
    HAS_LEFT = w > 0 || wrap == 1;
    HAS_RIGHT = w < WORDS - 1 || wrap == 1;
    MASK = (w == WORDS - 1 && tail < 32) ? ((1u << uint(tail)) - 1u) : 0xFFFFFFFFu;

    for (int i = 0; i < H; ++i) {
        int y = y0 + i;
        uint v = 0u;
        // % of a negative int is undefined in GLSL (llvmpipe computes it unsigned): lift y first
        if (wrap == 1) v = src[((y + rows * (GENS / rows + 1)) % rows) * WORDS + w];
        else if (y >= 0 && y < rows) v = src[y * WORDS + w];
        band[0][i][w] = v;
    }
    barrier();

    int from = 0;
    for (int g = 0; g < GENS; ++g) {
        int to = 1 - from;
        // A sliding window of three rows, each as (west-shifted, itself, east-shifted).
        uvec3 above = row(from, g), here = row(from, g + 1);
        for (int i = g + 1; i < H - 1 - g; ++i) {
            uvec3 below = row(from, i + 1);
            int y = y0 + i;
            uint result = 0u;
            if (wrap == 1 || (y >= 0 && y < rows)) {
                result = lifeWord(above.x, above.y, above.z, here.x, here.z, below.x, below.y, below.z, here.y) & MASK;
            }
            band[to][i][w] = result;
            above = here;
            here = below;
        }
        barrier();
        from = to;
    }

    for (int i = GENS; i < GENS + BAND; ++i) {
        int y = y0 + i;
        if (y >= 0 && y < rows) dst[y * WORDS + w] = band[from][i][w];
    }
}
