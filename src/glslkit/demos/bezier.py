"""Bicubic Bezier patches: the Utah teapot's 32 patches tessellated and lit from patch derivatives."""

from __future__ import annotations

from pathlib import Path

from .. import geometry
from ..gpu import Context
from ..images import contact_sheet, save_png
from ..pipeline import RenderSpec, render
from ._common import load, outdir

TITLE = "Bezier patches: the Utah teapot, 32 patches x 16 control points, normals from derivatives"
CHECK = "compare"


def camera() -> geometry.OrbitCamera:
    mesh = geometry.teapot()
    return geometry.OrbitCamera.framing(
        *mesh.bounding_sphere(), up=(0.0, 0.0, 1.0), azimuth=-35.0, elevation=25.0, fill=0.85
    )


def run(gpu: Context, out: Path, size: int = 512) -> list[Path]:
    out = outdir(out)
    mesh = geometry.teapot()
    cam = camera()
    with load(gpu, "bezier.glsl") as fx:
        image, _ = render(
            gpu,
            fx,
            mesh,
            RenderSpec((size, size), {"level": 12.0}, camera=cam, background=(0.08, 0.08, 0.1, 1)),
        )
        panels = []
        for level in (1, 2, 4, 8):
            img, stats = render(
                gpu,
                fx,
                mesh,
                RenderSpec((size // 2, size // 2), {"level": level}, camera=cam, wireframe=True),
            )
            panels.append((img, f"level {level}: {stats.primitives} triangles"))
    sheet = contact_sheet(panels, 4, title="teapot: 32 bicubic patches, quads, equal_spacing")
    return [save_png(image, out / "bezier_teapot.png"), save_png(sheet, out / "bezier_levels.png")]
