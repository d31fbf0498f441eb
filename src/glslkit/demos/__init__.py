"""The lecture's case studies: each a module with TITLE, CHECK ('run'|'compare') and run()."""

from __future__ import annotations

from types import ModuleType

from . import (
    bezier,
    cull,
    hair,
    icosphere,
    isolines,
    layered,
    life,
    life3d,
    lod,
    particles,
    quad,
    sampling,
    smooth,
    ssao,
    tessellator,
)

DEMOS: dict[str, ModuleType] = {
    "icosphere": icosphere,
    "quad": quad,
    "bezier": bezier,
    "cull": cull,
    "lod": lod,
    "isolines": isolines,
    "tessellator": tessellator,
    "life": life,
    "life3d": life3d,
    "sampling": sampling,
    "ssao": ssao,
    "particles": particles,
    "smooth": smooth,
    "layered": layered,
    "hair": hair,
}

__all__ = ["DEMOS"]
