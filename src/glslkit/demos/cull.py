"""Frustum culling in the TCS: patches submitted vs. primitives generated, same picture."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import geometry
from ..gpu import Context
from ..images import contact_sheet, save_png
from ..pipeline import RenderSpec, render
from ._common import load, outdir

TITLE = "frustum culling in the tessellation control shader: level 0 for patches outside the view"
CHECK = "compare"
GRID = 16


def camera() -> geometry.OrbitCamera:
    """Low over one corner of the field, so that only part of it is in view."""
    return geometry.OrbitCamera(
        target=(-1.2, 0.0, -1.2), distance=1.6, azimuth=200.0, elevation=30.0, fov_y=50.0
    )


def run_both(gpu: Context, size: int) -> dict[str, tuple[np.ndarray, int]]:
    mesh = geometry.quad_grid(GRID, 6.0)
    out = {}
    for cull in (0, 1):
        with load(gpu, "cull.glsl", CULL=str(cull)) as fx:
            img, stats = render(
                gpu,
                fx,
                mesh,
                RenderSpec((size, size), camera=camera(), background=(0.55, 0.7, 0.9, 1)),
            )
        out["culled" if cull else "all"] = (img, stats.primitives)
    return out


def run(gpu: Context, out: Path, size: int = 512) -> list[Path]:
    out = outdir(out)
    result = run_both(gpu, size)
    patches = GRID * GRID
    panels = [
        (result["all"][0], f"no culling: {patches} patches, {result['all'][1]} triangles"),
        (result["culled"][0], f"TCS culling: {patches} patches, {result['culled'][1]} triangles"),
    ]
    sheet = contact_sheet(
        panels, 2, title="the same picture from fewer triangles: level 0 discards a patch"
    )
    return [save_png(sheet, out / "cull.png")]
