"""The lecture's icosahedron tessellated into a sphere, with facet normals and a smooth wireframe."""

from __future__ import annotations

from pathlib import Path

from .. import geometry
from ..gpu import Context
from ..images import contact_sheet, save_png
from ..pipeline import RenderSpec, render
from ._common import load, outdir

TITLE = "icosahedron -> sphere: TCS levels, TES normalize, GS facet normals, smooth wireframe"
CHECK = "compare"
LEVELS = (1, 2, 4, 8)


def run(gpu: Context, out: Path, size: int = 512) -> list[Path]:
    out = outdir(out)
    mesh = geometry.icosahedron()
    with load(gpu, "icosphere.glsl", FACET_SHADING="1") as fx:
        image, _ = render(
            gpu, fx, mesh, RenderSpec((size, size), {"innerTess": 4.0, "outerTess": 4.0})
        )
        main = save_png(image, out / "icosphere.png")
        panels = []
        for n in LEVELS:
            img, stats = render(
                gpu, fx, mesh, RenderSpec((size // 2, size // 2), {"innerTess": n, "outerTess": n})
            )
            panels.append((img, f"inner=outer={n}: {stats.primitives} triangles"))
    sheet = contact_sheet(panels, len(LEVELS), title="icosphere: 20 patches, equal_spacing")
    return [main, save_png(sheet, out / "icosphere_levels.png")]
