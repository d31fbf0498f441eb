"""The reference: Conway's Life in numpy, the baseline every GPU variant is measured against."""

from __future__ import annotations

import numpy as np


def step_numpy(state: np.ndarray, wrap: bool = True) -> np.ndarray:
    """One generation: np.roll over the 8 neighbours (toroidal), or a dead border."""
    s = state.astype(np.uint8)
    if wrap:
        n = sum(
            np.roll(np.roll(s, dy, 0), dx, 1) for dy in (-1, 0, 1) for dx in (-1, 0, 1) if dy or dx
        )
    else:
        p = np.pad(s, 1)
        h, w = s.shape
        n = sum(
            p[1 + dy : 1 + dy + h, 1 + dx : 1 + dx + w]
            for dy in (-1, 0, 1)
            for dx in (-1, 0, 1)
            if dy or dx
        )
    return (n == 3) | ((n == 2) & state)


def advance(state: np.ndarray, steps: int, wrap: bool = True) -> np.ndarray:
    """`steps` generations in numpy: 64 cells a uint64, bit-sliced like the GPU's packed
    kernel but written independently of it (rows and words by np.roll / shifts), for boards
    too large for step_numpy's byte arrays to be quick (16384^2); step_numpy otherwise."""
    board = np.asarray(state, dtype=bool)
    h, w = board.shape
    if w % 64 or h < 3 or w < 64:
        for _ in range(steps):
            board = step_numpy(board, wrap)
        return board
    words = np.packbits(board, axis=1, bitorder="little").view("<u8")
    for _ in range(steps):
        words = _packed_step(words, wrap)
    return np.unpackbits(words.view(np.uint8), axis=1, bitorder="little").astype(bool)


def _shift_rows(a: np.ndarray, k: int, wrap: bool) -> np.ndarray:
    if wrap:
        return np.roll(a, k, axis=0)
    out = np.zeros_like(a)
    if k > 0:
        out[k:] = a[:-k]
    else:
        out[:k] = a[-k:]
    return out


def _packed_step(c: np.ndarray, wrap: bool) -> np.ndarray:
    one, top = np.uint64(1), np.uint64(63)
    left = np.roll(c, 1, axis=1)  # the word holding cells x - 64 .. x - 1
    right = np.roll(c, -1, axis=1)
    if not wrap:
        left[:, 0] = 0
        right[:, -1] = 0
    west = (c << one) | (left >> top)
    east = (c >> one) | (right << top)
    s0 = west ^ c ^ east
    s1 = (west & c) | (east & (west | c))
    a0, a1 = _shift_rows(s0, 1, wrap), _shift_rows(s1, 1, wrap)  # the row above
    b0, b1 = _shift_rows(s0, -1, wrap), _shift_rows(s1, -1, wrap)  # the row below
    t0 = a0 ^ s0 ^ b0
    k0 = (a0 & s0) | (b0 & (a0 | s0))
    u = a1 ^ s1 ^ b1
    v = (a1 & s1) | (b1 & (a1 | s1))
    m1 = ~v & (u ^ k0)
    m2 = (v & ~(u | k0)) | (~v & u & k0)
    return (t0 & m1) | (~t0 & m2 & c)


class NumpyLife:
    """Same interface as the GPU variants: step(n), state."""

    variant = "numpy"
    reads_per_cell = 9  # bytes read per cell per step (one byte each, 8 neighbours + self)
    dram_bytes_per_cell = 10.0  # nominal: 9 byte reads and a write (np.roll copies more)
    onchip_bytes_per_cell = 0.0

    def __init__(self, gpu: object, state: np.ndarray, wrap: bool = True):
        self._state = np.asarray(state, dtype=bool).copy()
        self.wrap = wrap

    def step(self, n: int = 1) -> None:
        """Advance `n` generations, on the CPU (done when this returns)."""
        for _ in range(n):
            self._state = step_numpy(self._state, self.wrap)

    @property
    def state(self) -> np.ndarray:
        """The board now: a (rows, columns) bool copy, indexed as the board given."""
        return self._state.copy()

    def finish(self) -> None:
        """Nothing to wait for (a GPU variant waits here for the steps it queued)."""
        pass

    def release(self) -> None:
        """Nothing to release (there for the common interface and `with`)."""
        pass

    def __enter__(self) -> NumpyLife:
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()
