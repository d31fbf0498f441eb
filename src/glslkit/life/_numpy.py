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


class NumpyLife:
    """Same interface as the GPU variants: step(n), state."""

    variant = "numpy"
    reads_per_cell = 9  # bytes read per cell per step (one byte each, 8 neighbours + self)

    def __init__(self, gpu: object, state: np.ndarray, wrap: bool = True):
        self._state = np.asarray(state, dtype=bool).copy()
        self.wrap = wrap

    def step(self, n: int = 1) -> None:
        for _ in range(n):
            self._state = step_numpy(self._state, self.wrap)

    @property
    def state(self) -> np.ndarray:
        return self._state.copy()

    def finish(self) -> None:
        pass

    def release(self) -> None:
        pass

    def __enter__(self) -> NumpyLife:
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()
