"""The lecture's quad patch at a grid of tessellation levels, for all three spacings."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import geometry
from ..gpu import Context
from ..images import contact_sheet, save_gif, save_png
from ..pipeline import RenderSpec, render
from ._common import load, outdir

TITLE = "quad patch: inner/outer levels x equal, fractional_odd, fractional_even spacing"
CHECK = "compare"
SPACINGS = ("equal_spacing", "fractional_odd_spacing", "fractional_even_spacing")
LEVELS = (1.0, 2.0, 3.0, 3.5, 5.0)


def run(gpu: Context, out: Path, size: int = 512) -> list[Path]:
    out = outdir(out)
    mesh = geometry.quad_patch()
    cam = geometry.OrbitCamera.framing(
        *mesh.bounding_sphere(), azimuth=0.0, elevation=0.0, fill=0.95
    )
    panel = max(64, size // 3)
    panels = []
    for spacing in SPACINGS:
        with load(gpu, "quad.glsl", SPACING=spacing, TESS_COORD_COLOUR="1") as fx:
            for level in LEVELS:
                spec = RenderSpec(
                    (panel, panel),
                    {"TessLevelInner": level, "TessLevelOuter": level},
                    camera=cam,
                    wireframe=True,
                )
                img, stats = render(gpu, fx, mesh, spec)
                name = spacing.removesuffix("_spacing").replace("fractional_", "frac_")
                panels.append((img, f"{name} {level:g}: {stats.primitives} tris"))
    sheet = contact_sheet(
        panels,
        len(LEVELS),
        title="quad patch. Rows: equal, fractional_odd, fractional_even spacing. Columns: inner = outer = level",
    )
    return [save_png(sheet, out / "quad_levels.png"), animate(gpu, out, max(256, panel), cam)]


def animate(gpu: Context, out: Path, size: int, cam: geometry.OrbitCamera) -> Path:
    """fractional_odd levels rising from 1 to 7: new vertices appear on old ones and slide out."""
    mesh = geometry.quad_patch()
    frames = []
    with load(gpu, "quad.glsl", SPACING="fractional_odd_spacing", TESS_COORD_COLOUR="1") as fx:
        for level in np.linspace(1.0, 7.0, 61):
            spec = RenderSpec(
                (size, size),
                {"TessLevelInner": level, "TessLevelOuter": level},
                camera=cam,
                wireframe=True,
            )
            img, stats = render(gpu, fx, mesh, spec)
            label = f"fractional_odd, inner = outer = {level:.2f}: {stats.primitives} triangles"
            frames.append(contact_sheet([(img, label)], 1))
    return save_gif(frames + frames[::-1], out / "quad_fractional_odd.gif", fps=20)
