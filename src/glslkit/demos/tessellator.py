"""The tessellator explained: the triangles it emits for chosen levels, each vertex at its gl_TessCoord.

The lecture asks why the GPU tessellates "like that": the outer ring follows the outer levels
so that neighbouring patches can agree on shared edges, and the inner rings follow the inner
level. This demo captures gl_TessCoord from the TES and draws the pattern in the patch's own
(u, v) or barycentric domain, with the coordinates written next to the vertices at low levels.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..gpu import Context
from ..images import contact_sheet, save_png
from ._common import outdir

TITLE = "the tessellator explained: emitted triangles drawn at each vertex's gl_TessCoord"
CHECK = "compare"

_SOURCE = """
#version 400 core
uniform float inner;
uniform float outer;
-- Vertex
void main() {{ gl_Position = vec4(0.0); }}
-- TessControl
layout(vertices = 1) out;
void main() {{
    gl_TessLevelInner[0] = inner; gl_TessLevelInner[1] = inner;
    gl_TessLevelOuter[0] = outer; gl_TessLevelOuter[1] = outer;
    gl_TessLevelOuter[2] = outer; gl_TessLevelOuter[3] = outer;
}}
-- TessEval
layout({mode}, {spacing}, ccw) in;
out vec3 teCoord;
void main() {{ teCoord = gl_TessCoord; gl_Position = vec4(0.0); }}
"""

CASES = [
    ("triangles", "equal_spacing", 3, 3), ("triangles", "equal_spacing", 4, 2),
    ("triangles", "fractional_odd_spacing", 2.5, 2.5), ("quads", "equal_spacing", 3, 3),
    ("quads", "equal_spacing", 4, 2), ("quads", "fractional_even_spacing", 3.2, 3.2),
]  # fmt: skip


def tess_coords(gpu: Context, mode: str, spacing: str, inner: float, outer: float) -> np.ndarray:
    """(triangles, 3, 3) gl_TessCoord of every emitted triangle, as the driver made them."""
    from .. import geometry

    point = geometry.make_mesh("patch", np.zeros((1, 3)), primitive="patches", patch_size=1)
    with (
        gpu.effect(source=_SOURCE.format(mode=mode, spacing=spacing)) as fx,
        gpu.target((1, 1)) as t,
    ):
        cap = t.capture(fx, point, uniforms={"inner": inner, "outer": outer}, patch_vertices=1)
    return cap["teCoord"].reshape(-1, 3, 3)


def _to_2d(coords: np.ndarray, mode: str) -> np.ndarray:
    if mode == "quads":
        return coords[..., :2]
    # barycentric (a, b, c) -> a triangle with corners at (0,0), (1,0), (0.5, sqrt(3)/2)
    corners = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 3**0.5 / 2]])
    return coords @ corners


def draw(coords: np.ndarray, mode: str, size: int, label_points: bool) -> np.ndarray:
    from PIL import Image, ImageDraw, ImageFont

    img = Image.new("RGB", (size, size), (14, 14, 18))
    d = ImageDraw.Draw(img)
    font = ImageFont.load_default(size=max(9, size // 36))
    pad = size * 0.08

    def px(p: np.ndarray) -> tuple[float, float]:
        return (pad + p[0] * (size - 2 * pad), size - pad - p[1] * (size - 2 * pad))

    pts = _to_2d(coords, mode)
    for k, tri in enumerate(pts):
        shade = 40 + (k * 37) % 60
        d.polygon(
            [px(p) for p in tri], fill=(shade, shade + 20, shade + 50), outline=(230, 230, 230)
        )
    seen: set[tuple[float, ...]] = set()
    for tri, tc in zip(pts, coords, strict=True):
        for p, c in zip(tri, tc, strict=True):
            key = tuple(np.round(c, 4))
            if key in seen:
                continue
            seen.add(key)
            x, y = px(p)
            d.ellipse((x - 2.5, y - 2.5, x + 2.5, y + 2.5), fill=(255, 170, 60))
            if label_points:
                text = (
                    f"{c[0]:.2f},{c[1]:.2f}"
                    if mode == "quads"
                    else f"{c[0]:.2f},{c[1]:.2f},{c[2]:.2f}"
                )
                d.text((x + 3, y - 12), text, fill=(200, 200, 120), font=font)
    return np.asarray(img)


def run(gpu: Context, out: Path, size: int = 512) -> list[Path]:
    out = outdir(out)
    panel = max(160, size // 2)
    panels = []
    for mode, spacing, inner, outer in CASES:
        coords = tess_coords(gpu, mode, spacing, inner, outer)
        img = draw(coords, mode, panel, label_points=len(coords) <= 20)
        name = spacing.removesuffix("_spacing")
        panels.append(
            (img, f"{mode} {name}, inner {inner:g} outer {outer:g}: {len(coords)} triangles")
        )
    sheet = contact_sheet(
        panels,
        3,
        title="what the tessellator emits: outer rings match the outer levels; inner rings the inner level",
    )
    return [save_png(sheet, out / "tessellator.png")]
