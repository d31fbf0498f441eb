// Life in a compute shader, one byte per cell in a storage buffer: each invocation takes 16
// cells (a uvec4) of a column and walks ROWS rows with a sliding window, so every row is
// loaded once (plus a word on each side through the cache). Neighbour counts are byte-wise
// sums in 32-bit words (no count exceeds 9, so no byte carries into the next), and
// n | alive == 3 (n neighbours) decides each byte: born at 3, survives at 2 or 3.
#version 430 core
-- Compute
#ifndef QUADS  // set by glslkit.life for the board; these let `glslkit check` compile it
#define QUADS 16
#define ROWS_ALL 64
#define ROWS 32
#define WRAP 1
#endif
#define GROUP 64
layout(local_size_x = GROUP) in;
layout(std430, binding = 0) readonly buffer Src { uvec4 src[]; };
layout(std430, binding = 0) readonly buffer SrcWords { uint srcw[]; };
layout(std430, binding = 1) writeonly buffer Dst { uvec4 dst[]; };

bool valid_row(int y) { return WRAP == 1 || (y >= 0 && y < ROWS_ALL); }
int row_of(int y) { return WRAP == 1 ? (y + ROWS_ALL) % ROWS_ALL : y; }  // y >= -1; % of a negative int is undefined

// Byte-wise sum of cells x - 1, x, x + 1 for the 16 cells of quad q in row y.
void rowsum(int y, int q, out uvec4 c, out uvec4 s) {
    if (!valid_row(y)) { c = uvec4(0u); s = uvec4(0u); return; }
    int base = row_of(y) * QUADS;
    c = src[base + q];
    uint lw, rw;
    if (q > 0) lw = srcw[(base + q) * 4 - 1];
    else lw = WRAP == 1 ? srcw[(base + QUADS) * 4 - 1] : 0u;
    if (q < QUADS - 1) rw = srcw[(base + q + 1) * 4];
    else rw = WRAP == 1 ? srcw[base * 4] : 0u;
    uvec4 west = (c << 8u) | (uvec4(lw, c.xyz) >> 24u);
    uvec4 east = (c >> 8u) | (uvec4(c.yzw, rw) << 24u);
    s = west + c + east;
}

void main() {
    int q = int(gl_GlobalInvocationID.x);
    int y0 = int(gl_GlobalInvocationID.y) * ROWS;
    if (q >= QUADS || y0 >= ROWS_ALL) return;
    uvec4 ca, sa, ch, sh, cb, sb;
    rowsum(y0 - 1, q, ca, sa);
    rowsum(y0, q, ch, sh);
    for (int k = 0; k < ROWS && y0 + k < ROWS_ALL; ++k) {
        rowsum(y0 + k + 1, q, cb, sb);
        uvec4 v = (sa + sh + sb - ch) | ch;  // neighbours | alive
        uvec4 next = v & (v >> 1u) & ~((v >> 2u) | (v >> 3u)) & uvec4(0x01010101u);
        dst[(y0 + k) * QUADS + q] = next;
        sa = sh; ch = cb; sh = sb;
    }
}
