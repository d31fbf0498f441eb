// Life on bit-packed rows (32 cells a uint), GENS generations per dispatch held in registers.
// Each invocation owns one word column and walks down BAND rows plus GENS halo rows on each
// side; as soon as row y of generation g exists, generation g + 1 of row y - 1 follows from
// rows y - 2 .. y, so all GENS generations advance in one pass and the board is read and
// written once per GENS generations. The words left and right come from the neighbouring
// lanes (a subgroup shuffle where the driver has one, shared memory elsewhere); the two edge
// lanes of a 32-lane strip only feed their neighbours, so a strip writes 30 words.
#version 430 core
-- Compute
#extension GL_KHR_shader_subgroup_basic : enable
#extension GL_KHR_shader_subgroup_shuffle_relative : enable
#extension GL_NV_shader_thread_shuffle : enable
#ifndef WORDS  // set by glslkit.life for the board; these let `glslkit check` compile it
#define WORDS 64
#define ROWS 64
#define GENS 8
#define BAND 64
#define BANDS 2
#define WRAP 1
#define TAILMASK 0xFFFFFFFFu
#endif
#define LANES 32
#define OUT_W (LANES - 2)
layout(local_size_x = LANES, local_size_y = BANDS) in;
layout(std430, binding = 0) readonly buffer Src { uint src[]; };
layout(std430, binding = 1) writeonly buffer Dst { uint dst[]; };

#if defined(USE_SHUFFLE) && defined(GL_KHR_shader_subgroup_shuffle_relative)
#define EXCHANGE(v, l, r) l = subgroupShuffleUp(v, 1u); r = subgroupShuffleDown(v, 1u)
#elif defined(USE_SHUFFLE) && defined(GL_NV_shader_thread_shuffle)
#define EXCHANGE(v, l, r) l = shuffleUpNV(v, 1u, 32u); r = shuffleDownNV(v, 1u, 32u)
#else
// Double-buffered: the next write goes to the other half, so one barrier per exchange is
// enough (llvmpipe 22.3 mis-orders the write-barrier-read-barrier form inside loops).
shared uint lanes[2][BANDS][LANES];
int parity = 0;
#define EXCHANGE(v, l, r)                                                                         \
    lanes[parity][gl_LocalInvocationID.y][gl_LocalInvocationID.x] = v;                            \
    barrier();                                                                                    \
    l = lanes[parity][gl_LocalInvocationID.y][max(int(gl_LocalInvocationID.x) - 1, 0)];         \
    r = lanes[parity][gl_LocalInvocationID.y][min(int(gl_LocalInvocationID.x) + 1, LANES - 1)]; \
    parity = 1 - parity
#endif

#include "lifesum.glsl"

uint load(int y, int xs, bool inside) {
#if WRAP
    return src[((y + ROWS * (GENS / ROWS + 1)) % ROWS) * WORDS + xs];  // % of a negative int is undefined
#else
    return (inside && y >= 0 && y < ROWS) ? src[y * WORDS + xs] : 0u;
#endif
}

#if GENS > 31
#error GENS is at most 31
#endif
#if WRAP
#define CLIP(v, ry) (v)
#else
#define CLIP(v, ry) ((inside && (ry) >= 0 && (ry) < ROWS) ? (v) & mask : 0u)  // off the board: dead
#endif

// The generations are written out, not looped, so that every index into the per-generation
// arrays is a constant and they stay in registers; `g < GENS` is decided at compile time. (A
// whole-shader `#pragma optionNV(unroll all)` did the same by unrolling the row loop too: at 31
// generations NVIDIA's compiler took over a minute and then ran out of instructions.)
#define ZERO(g) if (g < GENS) { h0p[g] = 0u; h1p[g] = 0u; h0c[g] = 0u; h1c[g] = 0u; cc[g] = 0u; }
#define GEN(g)                                                                                \
    if (g < GENS) {                                                                           \
        uint l, r;                                                                            \
        EXCHANGE(cur, l, r);                                                                  \
        uint w = (cur << 1u) | (l >> 31u); /* bit b: cell x - 1 */                            \
        uint e = (cur >> 1u) | (r << 31u); /* bit b: cell x + 1 */                            \
        uint s0 = w ^ cur ^ e;                                                                \
        uint s1 = (w & cur) | (e & (w | cur));                                                \
        uint next = lifeSum(h0p[g], h1p[g], h0c[g], h1c[g], s0, s1, cc[g]);                   \
        h0p[g] = h0c[g]; h1p[g] = h1c[g]; h0c[g] = s0; h1c[g] = s1; cc[g] = cur;              \
        cur = CLIP(next, y - 1 - g); /* generation g + 1 of row y - 1 - g */                  \
    }

void main() {
    int lane = int(gl_LocalInvocationID.x);
    int x = int(gl_WorkGroupID.x) * OUT_W - 1 + lane;
    int y0 = (int(gl_WorkGroupID.y) * BANDS + int(gl_LocalInvocationID.y)) * BAND;
    bool inside = x >= 0 && x < WORDS;
#if WRAP
    int xs = (x + WORDS) % WORDS;
#else
    int xs = clamp(x, 0, WORDS - 1);
    uint mask = (x == WORDS - 1) ? TAILMASK : 0xFFFFFFFFu;
#endif
    bool writes = lane >= 1 && lane <= OUT_W && x < WORDS;
    uint h0p[31], h1p[31], h0c[31], h1c[31], cc[31];
    ZERO(0) ZERO(1) ZERO(2) ZERO(3) ZERO(4) ZERO(5) ZERO(6) ZERO(7) ZERO(8) ZERO(9) ZERO(10)
    ZERO(11) ZERO(12) ZERO(13) ZERO(14) ZERO(15) ZERO(16) ZERO(17) ZERO(18) ZERO(19) ZERO(20)
    ZERO(21) ZERO(22) ZERO(23) ZERO(24) ZERO(25) ZERO(26) ZERO(27) ZERO(28) ZERO(29) ZERO(30)
    for (int i = 0; i < BAND + 2 * GENS; ++i) {
        int y = y0 - GENS + i;
        uint cur = load(y, xs, inside);
        GEN(0) GEN(1) GEN(2) GEN(3) GEN(4) GEN(5) GEN(6) GEN(7) GEN(8) GEN(9) GEN(10)
        GEN(11) GEN(12) GEN(13) GEN(14) GEN(15) GEN(16) GEN(17) GEN(18) GEN(19) GEN(20)
        GEN(21) GEN(22) GEN(23) GEN(24) GEN(25) GEN(26) GEN(27) GEN(28) GEN(29) GEN(30)
        int oy = y - GENS;
        if (writes && oy >= y0 && oy < y0 + BAND && oy < ROWS) dst[oy * WORDS + x] = cur;
    }
}
