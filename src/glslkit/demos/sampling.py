"""The lecture's texture functions side by side: texture, textureLod, textureOffset, texelFetch,
textureGather and textureGatherOffsets, on a test texture with distinct mip levels."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import geometry
from ..gpu import Context
from ..images import contact_sheet, save_png
from ..pipeline import RenderSpec, render
from ._common import load, outdir

TITLE = "texture functions: texture, textureLod, textureOffset, texelFetch, textureGather(Offsets)"
CHECK = "compare"
PANELS = [
    (0, "texture (linear, mipmapped)"), (1, "textureLod(tex, uv, 2.0)"), (2, "textureOffset(+4, +2)"),
    (3, "texelFetch (exact texels)"), (4, "textureGather: 4 reds, each in its texel's quarter"),
    (5, "textureGatherOffsets (0,0) (3,0) (0,3) (3,3)"),
]  # fmt: skip
MIP_TINTS = [(1, 1, 1), (1, 0.3, 0.3), (0.3, 1, 0.3), (0.3, 0.3, 1), (1, 1, 0.3), (1, 0.3, 1)]


def test_texture(size: int = 32) -> list[np.ndarray]:
    """Level 0: a checker with a gradient; each smaller level tinted so textureLod shows which."""
    y, x = np.mgrid[0:size, 0:size]
    checker = ((x // 4 + y // 4) % 2).astype(np.float64)
    base = np.stack(
        [
            0.25 + 0.75 * checker * x / size,
            0.25 + 0.75 * checker * y / size,
            0.3 + 0.7 * (1 - checker),
            np.ones_like(checker),
        ],
        -1,
    )
    levels = []
    n = size
    for tint in MIP_TINTS:
        if n < 1:
            break
        step = size // n
        lvl = base[::step, ::step] * np.array([*tint, 1.0])
        levels.append((np.clip(lvl, 0, 1) * 255).astype(np.uint8))
        n //= 2
    return levels


def run(gpu: Context, out: Path, size: int = 512) -> list[Path]:
    out = outdir(out)
    levels = test_texture()
    tex = gpu.texture(
        (levels[0].shape[1], levels[0].shape[0]), "rgba8", levels[0], filter="linear", mipmaps=True
    )
    for i, lvl in enumerate(levels[1:], start=1):
        tex.write(lvl, level=i)
    panel = max(96, size // 3)
    panels = []
    with load(gpu, "sampling.glsl") as fx:
        fx["tex"] = tex
        for mode, label in PANELS:
            img, _ = render(
                gpu, fx, geometry.fullscreen(), RenderSpec((panel, panel), {"mode": mode})
            )
            panels.append((img, label))
    tex.release()
    sheet = contact_sheet(
        panels,
        3,
        title="the lecture's texture functions on one 32x32 test texture (mip levels tinted)",
    )
    return [save_png(sheet, out / "sampling.png")]
