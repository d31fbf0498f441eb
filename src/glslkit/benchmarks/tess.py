"""Tessellation throughput: the icosphere at rising levels vs. a pre-built mesh of the same size.

The lecture: "Starting with a low detail model and tessellating on the GPU is faster than
just using a higher detail model." The baseline draws a UV sphere with about as many
triangles through a plain vertex + fragment program, in the same process.
"""

from __future__ import annotations

import math
from typing import Any

from .. import geometry
from .._resources import load_shader
from ..gpu import Context
from ._timing import time_gpu

TITLE = "icosphere tessellation: triangles/s at levels 1, 8, 32, 64 vs. a stored mesh"
LEVELS = (1, 8, 32, 64)

_PLAIN = """
-- Vertex
uniform mat4 projMatrix;
uniform mat4 modelviewMatrix;
in vec3 in_Position;
out vec3 n;
void main() { n = in_Position; gl_Position = projMatrix * modelviewMatrix * vec4(in_Position, 1); }
-- Fragment
in vec3 n;
out vec4 c;
void main() { c = vec4(normalize(n) * 0.5 + 0.5, 1); }
"""


def run(gpu: Context, size: int = 512, repeats: int = 5) -> dict[str, Any]:
    rows = []
    ico = geometry.icosahedron()
    with (
        gpu.effect(load_shader("demos/icosphere.glsl")) as fx,
        gpu.effect(source=_PLAIN) as plain,
        gpu.target((size, size)) as target,
    ):
        for level in LEVELS:
            uniforms = {"innerTess": level, "outerTess": level}
            box: dict[str, Any] = {}

            def tessellated(box: dict = box, uniforms: dict = uniforms) -> int:
                target.clear()
                box["stats"] = target.draw(fx, ico, uniforms=uniforms, stats=True)
                return box["stats"].gpu_ns

            t = time_gpu(gpu, tessellated, repeats)
            tris = box["stats"].primitives
            # A stored sphere with about as many triangles: 2 * stacks * slices
            stacks = max(2, round(math.sqrt(tris / 4)))
            sphere = geometry.uv_sphere(stacks=stacks, slices=2 * stacks)

            def stored(box: dict = box, sphere: geometry.Mesh = sphere) -> int:
                target.clear()
                box["base"] = target.draw(plain, sphere, stats=True)
                return box["base"].gpu_ns

            b = time_gpu(gpu, stored, repeats)
            base_tris = box["base"].primitives
            rows.append(
                {
                    "level": level,
                    "triangles": tris,
                    "tess_tris_per_s": tris / t.seconds,
                    "tess_seconds": t.seconds,
                    "stored_triangles": base_tris,
                    "stored_tris_per_s": base_tris / b.seconds,
                    "ratio": (tris / t.seconds) / (base_tris / b.seconds),
                    "timing": t.source,
                }
            )
    return {"benchmark": "tess", "renderer": gpu.caps.renderer, "size": size, "rows": rows}


def table(result: dict[str, Any]) -> list[str]:
    lines = [
        f"renderer: {result['renderer']}  ({result['size']}x{result['size']}, timing: {result['rows'][0]['timing']})",
        f"{'level':>5} {'triangles':>10} {'tessellated tri/s':>18} {'stored tris':>11} {'stored tri/s':>13} {'ratio':>6}",
    ]
    for r in result["rows"]:
        lines.append(
            f"{r['level']:>5} {r['triangles']:>10} {r['tess_tris_per_s']:>18.3e} {r['stored_triangles']:>11} "
            f"{r['stored_tris_per_s']:>13.3e} {r['ratio']:>6.2f}"
        )
    return lines
