"""`glslkit bench NAME`: throughput figures, each with its baseline measured in the same run."""

from __future__ import annotations

from types import ModuleType

from . import tess

BENCHMARKS: dict[str, ModuleType] = {"tess": tess}

__all__ = ["BENCHMARKS"]
