"""Layered rendering: six views of a room in one draw per object, chosen by gl_Layer.

Cameras at the centre look along +X, -X, +Y, -Y, +Z and -Z with a 90-degree field of view:
the six faces of a cube map (an environment capture). layered.glsl's geometry shader runs
six invocations per triangle, each writing its face of a 6-layer array texture; the result is
unfolded as a cross. The room is convex and drawn first, the objects are convex and drawn with
back faces culled, so no depth buffer is needed (a layered target needs a layered depth).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .. import geometry
from ..gpu import Context
from ..images import contact_sheet, save_png
from ._common import load, outdir

TITLE = "layered rendering: six cube faces in one draw (gl_Layer from a 6-invocation geometry shader), as a cross"
CHECK = "compare"

# (name, looking along, up): up chosen so the faces join when unfolded as a cross
FACES = (
    ("+X", (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
    ("-X", (-1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
    ("+Y", (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)),
    ("-Y", (0.0, -1.0, 0.0), (0.0, 0.0, -1.0)),
    ("+Z", (0.0, 0.0, 1.0), (0.0, 1.0, 0.0)),
    ("-Z", (0.0, 0.0, -1.0), (0.0, 1.0, 0.0)),
)


def face_matrices() -> np.ndarray:
    """(6, 4, 4) projection @ view for each face: 90 degrees, square."""
    proj = geometry.perspective(90.0, 1.0, 0.05, 50.0)
    eye = np.zeros(3)
    return np.stack(
        [proj @ geometry.look_at(eye, np.asarray(d), np.asarray(u)) for _, d, u in FACES]
    )


def _translate_scale(
    offset: tuple[float, float, float], scale: float, turn: float = 0.0
) -> np.ndarray:
    """Scale, turn by `turn` degrees about the (1, 1, 0) axis, then move."""
    axis = np.array([1.0, 1.0, 0.0]) / np.sqrt(2.0)
    a = np.radians(turn)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    rot = np.eye(3) + np.sin(a) * k + (1 - np.cos(a)) * (k @ k)  # Rodrigues
    m = np.eye(4)
    m[:3, :3] = rot * scale
    m[:3, 3] = offset
    return m


def scene() -> list[dict[str, Any]]:
    """The room (drawn first, inside out) and one convex object in each direction."""
    room = {"mesh": geometry.cube(), "model": _translate_scale((0, 0, 0), 6.0), "colour": (0.75, 0.72, 0.68),
            "room": 1, "cull": False}  # fmt: skip
    objects = [
        ((2.4, 0.0, 0.0), 0.7, geometry.uv_sphere(), (0.9, 0.25, 0.2)),
        ((-2.4, -0.3, 0.4), 0.6, geometry.cube(), (0.25, 0.75, 0.3)),
        ((0.3, 2.4, 0.0), 0.8, geometry.icosahedron(), (0.25, 0.45, 0.95)),
        ((0.0, -2.4, -0.5), 0.7, geometry.uv_sphere(), (0.95, 0.8, 0.2)),
        ((0.0, 0.0, 2.4), 0.55, geometry.cube(), (0.8, 0.35, 0.85)),
        ((-0.5, 0.4, -2.4), 0.75, geometry.icosahedron(), (0.2, 0.8, 0.85)),
    ]
    return [room] + [
        {
            "mesh": m,
            "model": _translate_scale(o, s, 35.0 * (i + 1)),
            "colour": c,
            "room": 0,
            "cull": True,
        }
        for i, (o, s, m, c) in enumerate(objects)
    ]


def _draw_scene(target: Any, fx: Any) -> int:
    """The room, then the objects (painter's order, no depth buffer); the triangles emitted."""
    target.clear((0.0, 0.0, 0.0, 1.0))
    total = 0
    for item in scene():
        stats = target.draw(fx, item["mesh"], cull=item["cull"], depth_test=False,
                            uniforms={"model": item["model"], "colour": item["colour"], "room": item["room"]},
                            stats=True)  # fmt: skip
        total += stats.primitives
    return total


def render_layered(gpu: Context, size: int) -> tuple[np.ndarray, int]:
    """All six faces in one draw per object: (6, size, size, 4) and the triangles emitted."""
    stack = gpu.texture_stack("2d_array", np.zeros((6, size, size, 4), np.uint8))
    try:
        with load(gpu, "layered.glsl") as fx, gpu.target_for(stack) as target:
            fx["faceViewProj"] = face_matrices()
            total = _draw_scene(target, fx)
            return stack.picture(), total
    finally:
        stack.release()


def render_face(gpu: Context, size: int, face: int) -> np.ndarray:
    """One face, drawn on its own through that face's camera (the reference)."""
    with load(gpu, "layered_face.glsl") as fx, gpu.target((size, size), depth=False) as target:
        fx["viewProj"] = face_matrices()[face]
        _draw_scene(target, fx)
        return target.picture()


def cross(faces: np.ndarray) -> np.ndarray:
    """The faces unfolded: +Y above -Z; -X, -Z, +X, +Z in a row; -Y below -Z."""
    n = faces.shape[1]
    out = np.full((3 * n, 4 * n, 4), 24, np.uint8)
    out[..., 3] = 255
    at = {"+Y": (0, 1), "-X": (1, 0), "-Z": (1, 1), "+X": (1, 2), "+Z": (1, 3), "-Y": (2, 1)}
    for i, (name, _, _) in enumerate(FACES):
        r, c = at[name]
        out[r * n : (r + 1) * n, c * n : (c + 1) * n] = faces[i]
    return out


def labelled(unfolded: np.ndarray, n: int) -> np.ndarray:
    """The cross with each face's name (+X, -Y ...) in its top-left corner."""
    from PIL import Image, ImageDraw, ImageFont

    img = Image.fromarray(np.ascontiguousarray(unfolded))
    draw = ImageDraw.Draw(img)
    font = ImageFont.load_default(size=max(10, n // 8))
    at = {"+Y": (0, 1), "-X": (1, 0), "-Z": (1, 1), "+X": (1, 2), "+Z": (1, 3), "-Y": (2, 1)}
    for name, (r, c) in at.items():
        x, y = c * n + 4, r * n + 2
        draw.text((x, y), name, fill=(255, 255, 255, 255), font=font, stroke_width=2,
                  stroke_fill=(0, 0, 0, 255))  # fmt: skip
    return np.asarray(img)


def run(gpu: Context, out: Path, size: int = 512) -> list[Path]:
    out = outdir(out)
    face = max(32, size // 3)
    faces, triangles = render_layered(gpu, face)
    sheet = contact_sheet(
        [(labelled(cross(faces), face), f"one draw per object into 6 layers: {triangles} triangles emitted by the geometry shader")],
        1, title="layered rendering: gl_Layer picks the cube face (90-degree cameras at the centre)",
    )  # fmt: skip
    return [save_png(sheet, out / "layered.png")]
