"""Timing a GPU workload: the driver's timer where it is trustworthy, else wall clock + finish()."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass

from ..gpu import Context


@dataclass(frozen=True)
class Timing:
    seconds: float  # median per repetition
    source: str  # "gpu timer" | "wall clock"


def time_gpu(
    gpu: Context, work: Callable[[], int | None], repeats: int = 5, warmup: int = 1
) -> Timing:
    """`work` issues GL calls and may return GPU nanoseconds from its own timer query."""
    for _ in range(warmup):
        work()
    gpu.finish()
    gpu_ns, wall = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        ns = work()
        gpu.finish()
        wall.append(time.perf_counter() - t0)
        if ns:
            gpu_ns.append(ns)
    if gpu.caps.timer_trustworthy and len(gpu_ns) == repeats:
        return Timing(statistics.median(gpu_ns) / 1e9, "gpu timer")
    return Timing(statistics.median(wall), "wall clock")
