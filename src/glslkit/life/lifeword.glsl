// Next state of 32 cells (per uint component) from their 8 neighbour words: a carry-save
// adder tree, 27 operations. Alive next when the count is 2 (and alive now) or 3, i.e.
// exactly one "two" and any "one". LIFE_T is uint or uvec4.
LIFE_T lifeWord(LIFE_T a, LIFE_T b, LIFE_T c, LIFE_T d, LIFE_T e, LIFE_T f, LIFE_T g, LIFE_T h, LIFE_T alive) {
    LIFE_T ab = a ^ b, s1 = ab ^ c, c1 = (a & b) | (c & ab);           // full adder a + b + c
    LIFE_T de = d ^ e, s2 = de ^ f, c2 = (d & e) | (f & de);           // full adder d + e + f
    LIFE_T s3 = g ^ h, c3 = g & h;                                      // half adder g + h
    LIFE_T s12 = s1 ^ s2, ones = s12 ^ s3, k = (s1 & s2) | (s3 & s12);  // the ones column
    LIFE_T p = c1 ^ c2, q = c3 ^ k;                                     // the twos: exactly one of four
    LIFE_T oneTwo = (p ^ q) & ~(c1 & c2) & ~(c3 & k);
    return oneTwo & (ones | alive);
}
