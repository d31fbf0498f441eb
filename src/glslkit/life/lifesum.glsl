// Next state of 32 cells from three rows' horizontal 3-sums, bit-sliced: row r gives
// (s0, s1) = the 2-bit count of cells x-1, x, x+1 in each bit position. Total T of the 3x3
// block = t0 + 2 M; alive next when T == 3, or T == 4 and alive now. About 10 logic ops,
// which NVIDIA's compiler folds into 3-input LOP3 instructions.
uint lifeSum(uint a0, uint a1, uint b0, uint b1, uint c0, uint c1, uint alive) {
    uint t0 = a0 ^ b0 ^ c0;
    uint k0 = (a0 & b0) | (c0 & (a0 | b0));     // carry of the ones column
    uint u = a1 ^ b1 ^ c1;
    uint v = (a1 & b1) | (c1 & (a1 | b1));      // M = u + k0 + 2 v
    uint m1 = ~v & (u ^ k0);                    // M == 1
    uint m2 = (v & ~(u | k0)) | (~v & u & k0);  // M == 2
    return (t0 & m1) | (~t0 & m2 & alive);
}
