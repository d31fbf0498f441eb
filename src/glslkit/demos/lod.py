"""Dynamic level of detail: terrain patches tessellated by each edge's projected length, watertight."""

from __future__ import annotations

from pathlib import Path

from .. import geometry
from ..gpu import Context
from ..images import contact_sheet, save_png
from ..pipeline import RenderSpec, render
from ._common import load, outdir

TITLE = "dynamic LOD: outer levels from each shared edge's screen length, so neighbours agree (no cracks)"
CHECK = "compare"
GRID = 12


def terrain() -> geometry.Mesh:
    return geometry.quad_grid(GRID, 8.0)


def camera() -> geometry.OrbitCamera:
    return geometry.OrbitCamera(
        target=(0.0, 0.0, 0.5), distance=5.0, azimuth=15.0, elevation=28.0, fov_y=55.0
    )


def run(gpu: Context, out: Path, size: int = 512) -> list[Path]:
    out = outdir(out)
    mesh, cam = terrain(), camera()
    panels = []
    for edge, label in ((1, "edge levels (watertight)"), (0, "one level per patch (cracks)")):
        with load(gpu, "lod.glsl", EDGE_LEVELS=str(edge)) as fx:
            img, stats = render(
                gpu, fx, mesh, RenderSpec((size, size), camera=cam, background=(1, 1, 1, 1))
            )
            wire, _ = render(gpu, fx, mesh, RenderSpec((size, size), camera=cam, wireframe=True))
        panels += [(img, f"{label}: {stats.primitives} triangles"), (wire, "wireframe")]
    sheet = contact_sheet(
        panels, 2, title="LOD terrain, fractional_even_spacing; white shows through cracks"
    )
    return [save_png(sheet, out / "lod.png")]
