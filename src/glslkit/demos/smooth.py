"""PN triangles: a low-poly mesh made smooth by the tessellator, beside flat tessellation.

Each triangle and its vertex normals define a cubic Bezier triangle (smooth.glsl); with
`pn = 0` the same triangles are only subdivided. The icosahedron's 20 faces become a sphere
to within a few percent; a cube with averaged normals becomes a rounded box. Any mesh works
(`--mesh`): its normals are used, or computed by welding and averaging (smooth_normals).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import geometry
from ..gpu import Context
from ..images import Animation, contact_sheet, save_png, video_available
from ..pipeline import RenderSpec, render
from ._common import load, outdir

TITLE = (
    "PN triangles: curved point-normal triangles smooth a low-poly mesh, beside flat tessellation"
)
CHECK = "compare"


def prepared(mesh: geometry.Mesh) -> geometry.Mesh:
    """Indexed triangles with one normal per welded vertex (PN triangles need shared normals:
    a cube's per-face normals would tear its edges open)."""
    return geometry.smooth_normals(mesh)


def meshes(name: str | None) -> list[tuple[str, geometry.Mesh]]:
    if name:
        return [(name, prepared(geometry.mesh(name)))]
    return [("icosahedron", prepared(geometry.icosahedron())),
            ("cube, averaged normals", prepared(geometry.cube()))]  # fmt: skip


def camera(mesh: geometry.Mesh) -> geometry.OrbitCamera:
    centre, radius = mesh.bounding_sphere()
    return geometry.OrbitCamera.framing(centre, radius, azimuth=35.0, elevation=25.0, fill=0.9)


def _spec(size: int, level: float, pn: int, cam: geometry.OrbitCamera) -> RenderSpec:
    return RenderSpec((size // 2, size // 2), {"level": level, "pn": pn}, camera=cam,
                      background=(0.1, 0.1, 0.13, 1), mode="patches")  # fmt: skip


def run(gpu: Context, out: Path, size: int = 512, mesh: str | None = None,
        frames: int | None = None) -> list[Path]:  # fmt: skip
    out = outdir(out)
    level = 5
    panels = []
    written = []
    chosen = meshes(mesh)
    with load(gpu, "smooth.glsl") as fx:
        for label, m in chosen:
            cam = camera(m)
            for pn in (0, 1):
                img, stats = render(gpu, fx, m, _spec(size, float(level), pn, cam))
                what = "PN triangles" if pn else "flat"
                panels.append(
                    (img, f"{label}: {what}, level {level}, {stats.primitives} triangles")
                )
        sheet = contact_sheet(
            panels,
            2,
            title="the same triangles tessellated flat (left) and as PN triangles (right)",
        )
        written.append(save_png(sheet, out / "smooth.png"))
        if frames:
            label, m = chosen[0]
            cam = camera(m)
            suffix = ".mp4" if video_available() else ".gif"
            anim = Animation(out / f"smooth{suffix}", 12.0)
            try:
                for i in range(frames):
                    lv = 1.0 + 11.0 * i / max(frames - 1, 1)
                    pair = []
                    for pn in (0, 1):
                        pair.append(render(gpu, fx, m, _spec(size, lv, pn, cam))[0])
                    anim.add(np.concatenate(pair, axis=1))
                anim.close()
            except BaseException:
                anim.abort()
                raise
            written.append(anim.path)
    return written
