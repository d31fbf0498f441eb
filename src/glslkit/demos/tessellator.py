"""The tessellator explained: the triangles it emits for chosen levels, each vertex at its gl_TessCoord.

The lecture asks why the GPU tessellates "like that": the outer ring follows the outer levels
so that neighbouring patches can agree on shared edges, and the inner rings follow the inner
level. This demo captures gl_TessCoord from the TES and draws the pattern in the patch's own
(u, v) or barycentric domain, with the coordinates written next to the vertices at low levels.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import geometry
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
    font = ImageFont.load_default(size=max(9, size // 30))
    pad = size * 0.1

    def px(p: np.ndarray) -> tuple[float, float]:
        return (pad + p[0] * (size - 2 * pad), size - pad - p[1] * (size - 2 * pad))

    pts = _to_2d(coords, mode)
    for k, tri in enumerate(pts):
        shade = 40 + (k * 37) % 60
        d.polygon(
            [px(p) for p in tri], fill=(shade, shade + 20, shade + 50), outline=(230, 230, 230)
        )
    seen: set[tuple[float, ...]] = set()
    placed: list[tuple[float, float, float, float]] = []  # label boxes so far
    vertices = []
    for tri, tc in zip(pts, coords, strict=True):
        for p, c in zip(tri, tc, strict=True):
            key = tuple(np.round(c, 4))
            if key not in seen:
                seen.add(key)
                vertices.append((px(p), c))
    for (x, y), _ in vertices:
        d.ellipse((x - 2.5, y - 2.5, x + 2.5, y + 2.5), fill=(255, 170, 60))
    if label_points:
        dots = [(x - 3, y - 3, x + 3, y + 3) for (x, y), _ in vertices]
        for (x, y), c in vertices:
            text = ",".join(_short(v) for v in (c[:2] if mode == "quads" else c))
            box = _place(d, font, text, x, y, size, placed + dots)
            if box is None:
                continue  # no free spot beside this vertex: better no label than an overlap
            placed.append(box)
            d.rectangle(box, fill=(14, 14, 18))
            d.text((box[0] + 2, box[1] + 1), text, fill=(235, 225, 140), font=font)
    return np.asarray(img)


def _short(v: float) -> str:
    """0, 1, or .33: a coordinate in as few characters as stay exact to two places."""
    r = round(float(v), 2)
    if r in (0.0, 1.0):
        return str(int(r))
    return f"{r:.2f}".lstrip("0").rstrip("0") or "0"


def _place(d, font, text: str, x: float, y: float, size: int,
           taken: list[tuple[float, float, float, float]]) -> tuple[float, float, float, float] | None:  # fmt: skip
    """A box for `text` beside (x, y): the first of eight spots inside the panel that overlaps
    no earlier label or vertex."""
    left, top, right, bottom = d.textbbox((0, 0), text, font=font)
    w, h = right - left + 4, bottom - top + 3
    for dx, dy in ((5, -h - 3), (5, 3), (-w - 5, -h - 3), (-w - 5, 3), (-w / 2, -h - 6),
                   (-w / 2, 6), (6, -h / 2), (-w - 6, -h / 2)):  # fmt: skip
        box = (x + dx, y + dy, x + dx + w, y + dy + h)
        if box[0] < 1 or box[1] < 1 or box[2] > size - 1 or box[3] > size - 1:
            continue
        if any(box[0] < o[2] and o[0] < box[2] and box[1] < o[3] and o[1] < box[3] for o in taken):
            continue
        return box
    return None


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
