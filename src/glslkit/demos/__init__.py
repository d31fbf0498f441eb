"""The lecture's case studies: each a module with TITLE, CHECK ('run'|'compare') and run()."""

from __future__ import annotations

from types import ModuleType

from . import icosphere, quad

DEMOS: dict[str, ModuleType] = {
    "icosphere": icosphere,
    "quad": quad,
}

__all__ = ["DEMOS"]
