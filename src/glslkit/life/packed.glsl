// Life on bit-packed rows: 32 cells per uint, bit b of word w is cell x = 32 w + b.
// Each invocation walks ROWS rows of one word column with a sliding window (3 loads per
// word instead of 9), counts the 8 neighbours of all 32 cells at once with bit-sliced
// adders, and wraps with comparisons at the edges instead of a modulo on every load.
#version 430 core
-- Compute
#ifndef ROWS
#define ROWS 16
#endif
#ifndef GROUP_X
#define GROUP_X 32
#define GROUP_Y 2
#endif
layout(local_size_x = GROUP_X, local_size_y = GROUP_Y) in;
layout(std430, binding = 0) readonly buffer Src { uint src[]; };
layout(std430, binding = 1) writeonly buffer Dst { uint dst[]; };
uniform int words;  // words per row
uniform int rows;   // board height
uniform int tail;   // valid bits in the last word of a row, 1..32
uniform int wrap;   // 1: toroidal, 0: dead border
int W, LEFT, RIGHT;
bool HAS_LEFT, HAS_RIGHT;

// The row's words west-shifted, as is, and east-shifted: bit b holds cell x-1, x, x+1.
uvec3 neighbours(int y) {
    if (y < 0 || y >= rows) {
        if (wrap == 0) return uvec3(0u);
        y = y < 0 ? rows - 1 : 0;
    }
    int base = y * words;
    uint c = src[base + W];
    uint l = HAS_LEFT ? src[base + LEFT] : 0u;
    uint r = HAS_RIGHT ? src[base + RIGHT] : 0u;
    uint west_carry = (W == 0) ? ((l >> uint(tail - 1)) & 1u) : (l >> 31u);
    uint west = (c << 1u) | west_carry;
    uint east = (W == words - 1) ? ((c >> 1u) | ((r & 1u) << uint(tail - 1))) : ((c >> 1u) | (r << 31u));
    return uvec3(west, c, east);
}

#define LIFE_T uint
#include "lifeword.glsl"

void main() {
    W = int(gl_GlobalInvocationID.x);
    int y0 = int(gl_GlobalInvocationID.y) * ROWS;
    if (W >= words || y0 >= rows) return;
    LEFT = W - 1; RIGHT = W + 1;
    HAS_LEFT = true; HAS_RIGHT = true;
    if (LEFT < 0) { LEFT = words - 1; HAS_LEFT = wrap == 1; }
    if (RIGHT >= words) { RIGHT = 0; HAS_RIGHT = wrap == 1; }
    uint mask = (W == words - 1 && tail < 32) ? ((1u << uint(tail)) - 1u) : 0xFFFFFFFFu;

    uvec3 above = neighbours(y0 - 1);
    uvec3 here = neighbours(y0);
    for (int k = 0; k < ROWS && y0 + k < rows; ++k) {
        int y = y0 + k;
        uvec3 below = neighbours(y + 1);
        // alive next: exactly 3 neighbours, or 2 and alive now
        dst[y * words + W] = lifeWord(above.x, above.y, above.z, here.x, here.z, below.x, below.y, below.z, here.y) & mask;
        above = here;
        here = below;
    }
}
