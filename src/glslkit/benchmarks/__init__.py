"""`glslkit bench NAME`: throughput figures, each with its baseline measured in the same run."""

from __future__ import annotations

from types import ModuleType

from . import batch, cold, debug, draw, life, live, particles, ssao, tess

BENCHMARKS: dict[str, ModuleType] = {
    "batch": batch,
    "cold": cold,
    "debug": debug,
    "draw": draw,
    "life": life,
    "live": live,
    "particles": particles,
    "ssao": ssao,
    "tess": tess,
}

__all__ = ["BENCHMARKS"]
