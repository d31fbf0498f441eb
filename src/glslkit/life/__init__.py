"""Conway's Life, the lecture's cost-of-sampling case study: one interface, five variants.

with gk.Context() as gpu, gk.life.make("packed", gpu, board) as sim:
    sim.step(50)
    board = sim.state            # (rows, columns) bool, indexed as the board given
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import InputError
from ._gpu import ComputeLife, FetchLife, Gather4Life, GatherLife, PackedLife, pack, unpack
from ._numpy import NumpyLife, advance, step_numpy
from ._rle import PATTERNS, load_pattern, parse_rle, place, soup, to_rle

VARIANTS: dict[str, type] = {
    "numpy": NumpyLife,
    "fetch": FetchLife,
    "gather": GatherLife,
    "gather4": Gather4Life,
    "compute": ComputeLife,
    "packed": PackedLife,
}


def check_size(shape: tuple[int, int], bytes_per_cell: float = 2.0, gpu: Any = None) -> None:
    """Refuse a board that cannot fit before anything is allocated: host memory for its
    numpy arrays (about `bytes_per_cell` each cell), the GPU's texture size for the texture
    variants."""
    from .._memory import check_host

    h, w = (int(shape[0]), int(shape[1]))
    if h < 1 or w < 1:
        raise InputError(f"a {h}x{w} board: both sides must be at least 1")
    check_host(int(h * w * bytes_per_cell), f"a {w}x{h} Life board")
    if gpu is not None:
        gpu.check_memory(int(h * w * 2), f"a {w}x{h} Life board on the GPU")


def make(variant: str, gpu: Any, state: np.ndarray, wrap: bool = True) -> Any:
    """A simulator of `variant` over `state`; `wrap=False` keeps a dead border."""
    if variant not in VARIANTS:
        raise InputError(f"unknown Life variant {variant!r}; use one of {', '.join(VARIANTS)}")
    return VARIANTS[variant](gpu, state, wrap)


__all__ = [
    "PATTERNS",
    "VARIANTS",
    "advance",
    "check_size",
    "ComputeLife",
    "FetchLife",
    "Gather4Life",
    "GatherLife",
    "NumpyLife",
    "PackedLife",
    "load_pattern",
    "make",
    "pack",
    "parse_rle",
    "place",
    "soup",
    "step_numpy",
    "to_rle",
    "unpack",
]
