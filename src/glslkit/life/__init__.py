"""Conway's Life, the lecture's cost-of-sampling case study: one interface, five variants.

with gk.Context() as gpu, gk.life.make("packed", gpu, board) as sim:
    sim.step(50)
    board = sim.state            # (rows, columns) bool, top row first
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


def make(variant: str, gpu: Any, state: np.ndarray, wrap: bool = True) -> Any:
    """A simulator of `variant` over `state`; `wrap=False` keeps a dead border."""
    if variant not in VARIANTS:
        raise InputError(f"unknown Life variant {variant!r}; use one of {', '.join(VARIANTS)}")
    return VARIANTS[variant](gpu, state, wrap)


__all__ = [
    "PATTERNS",
    "VARIANTS",
    "advance",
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
