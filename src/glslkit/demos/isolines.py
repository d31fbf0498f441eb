"""Isoline tessellation: many curves from one patch, widened into ribbons by a geometry shader."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import geometry
from ..gpu import Context
from ..images import contact_sheet, save_png
from ..pipeline import RenderSpec, render
from ._common import load, outdir

TITLE = "isolines: curves (hair) from one patch; a geometry shader turns line segments into ribbons"
CHECK = "compare"


def patch() -> geometry.Mesh:
    """Roots along the bottom edge (x from -1 to 1 at y = -1), tips along the top."""
    p = np.array([[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [1.2, 1.0, 0.0], [-1.2, 1.0, 0.0]])
    return geometry.make_mesh("hair-patch", p, primitive="patches", patch_size=4)


def camera() -> geometry.OrbitCamera:
    return geometry.OrbitCamera(
        target=(0.0, 0.0, 0.0), distance=3.4, azimuth=0.0, elevation=0.0, fov_y=50.0
    )


def run(gpu: Context, out: Path, size: int = 512) -> list[Path]:
    out = outdir(out)
    mesh, cam = patch(), camera()
    panels = []
    with load(gpu, "isolines.glsl") as fx:
        for curves, segments in ((4, 2), (8, 6), (32, 16), (64, 24)):
            img, stats = render(
                gpu,
                fx,
                mesh,
                RenderSpec(
                    (size // 2, size // 2),
                    {"curves": curves, "segments": segments},
                    camera=cam,
                    background=(0.1, 0.1, 0.14, 1),
                ),
            )
            panels.append(
                (img, f"{curves} curves x {segments} segments: {stats.primitives} ribbon triangles")
            )
    sheet = contact_sheet(
        panels, 4, title="isolines: outer[0] curves, outer[1] segments; GS: 1 line -> 2 triangles"
    )
    return [save_png(sheet, out / "isolines.png")]
