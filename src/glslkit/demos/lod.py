"""Dynamic level of detail: terrain patches tessellated by each edge's projected length, watertight."""

from __future__ import annotations

from pathlib import Path

import numpy as np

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


CRACK = (1.0, 0.0, 1.0, 1.0)  # the clear colour: magenta shows through any crack


def _zoom(img: np.ndarray, box: tuple[int, int, int], factor: int) -> np.ndarray:
    y, x, n = box
    crop = img[y : y + n, x : x + n]
    return np.repeat(np.repeat(crop, factor, 0), factor, 1)


def _crackiest(img: np.ndarray, n: int) -> tuple[int, int, int]:
    """The n x n window, clear of the sky, with the most crack pixels (magenta below the
    terrain's top edge in each column)."""
    magenta = (img[..., 0] > 200) & (img[..., 1] < 60) & (img[..., 2] > 200)
    h, w = magenta.shape
    top = np.argmin(magenta, axis=0)  # each column's first terrain pixel
    below = np.arange(h)[:, None] > top[None, :] + 2
    cracks = magenta & below
    best, at = -1, (h - n, 0)
    step = max(1, n // 4)
    for y in range(0, h - n + 1, step):
        for x in range(0, w - n + 1, step):
            if not below[y, x : x + n].all():
                continue  # the window would show sky
            c = int(cracks[y : y + n, x : x + n].sum())
            if c > best:
                best, at = c, (y, x)
    return (*at, n)


def run(gpu: Context, out: Path, size: int = 512) -> list[Path]:
    out = outdir(out)
    mesh, cam = terrain(), camera()
    images, counts, wires = {}, {}, {}
    for edge in (1, 0):
        with load(gpu, "lod.glsl", EDGE_LEVELS=str(edge)) as fx:
            images[edge], stats = render(
                gpu, fx, mesh, RenderSpec((size, size), camera=cam, background=CRACK)
            )
            wires[edge], _ = render(
                gpu, fx, mesh, RenderSpec((size, size), camera=cam, wireframe=True)
            )
            counts[edge] = stats.primitives
    box = _crackiest(images[0], max(16, size // 6))
    factor = max(1, size // box[2])
    panels = [
        (images[1], f"edge levels (watertight): {counts[1]} triangles"),
        (images[0], f"one level per patch: {counts[0]} triangles, cracks"),
        (_zoom(images[1], box, factor), f"watertight, {factor}x"),
        (_zoom(images[0], box, factor), f"cracks, {factor}x: the sky shows through"),
        (wires[1], "edge levels, wireframe"),
        (wires[0], "per-patch levels, wireframe"),
    ]
    sheet = contact_sheet(
        panels,
        2,
        title="LOD terrain, fractional_even_spacing; magenta (the clear colour) shows through cracks",
    )
    return [save_png(sheet, out / "lod.png")]
