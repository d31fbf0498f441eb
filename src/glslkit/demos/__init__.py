"""The lecture's case studies: each a module with TITLE, CHECK ('run'|'compare') and run()."""

from __future__ import annotations

from types import ModuleType

from . import bezier, cull, icosphere, isolines, lod, quad, tessellator

DEMOS: dict[str, ModuleType] = {
    "icosphere": icosphere,
    "quad": quad,
    "bezier": bezier,
    "cull": cull,
    "lod": lod,
    "isolines": isolines,
    "tessellator": tessellator,
}

__all__ = ["DEMOS"]
