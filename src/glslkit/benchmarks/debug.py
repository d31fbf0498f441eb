"""What --debug costs: the same 512x512 full-screen draw without printf, with one printf
compiled in but the selection on one pixel, and with every pixel printing (capped); the
baseline (no debug) in the same run. A shader of some weight (a few dozen ALU operations a
pixel) so the ratio says something about real shaders."""

from __future__ import annotations

from typing import Any

from .. import geometry
from .._resources import load_shader
from ..gpu import Context
from ._timing import time_gpu

TITLE = "debug cost: one printf at a selected pixel vs no debug, 512x512 (and every pixel printing)"


def run(gpu: Context, size: int = 512, repeats: int = 7) -> dict[str, Any]:

    src = load_shader("benchmarks/debug.glsl").read_text()
    rows = {}
    mesh = geometry.fullscreen()
    for label, debug, pixel in (("no debug", False, None), ("printf, one pixel selected", True, (size // 2, size // 3)),
                                ("printf, every pixel (cap 1000)", True, None)):  # fmt: skip
        with gpu.effect(source=src, debug=debug) as fx, gpu.target((size, size)) as t:
            if debug:
                fx.debug_select(pixel=pixel)
            plan = t.plan(fx, mesh, depth_test=False)

            def work(plan: Any = plan, fx: Any = fx, debug: bool = debug) -> int:
                st = plan.draw(stats=True)
                if debug:
                    fx.debug_records()
                return st.gpu_ns

            timing = time_gpu(gpu, work, repeats)
            rows[label] = timing.seconds
            source = timing.source
    base = rows["no debug"]
    return {"benchmark": "debug", "renderer": gpu.caps.renderer, "size": size, "timing": source,
            "ms": {k: v * 1e3 for k, v in rows.items()}, "ratio": {k: v / base for k, v in rows.items()}}  # fmt: skip


def table(r: dict[str, Any]) -> list[str]:
    out = [f"renderer: {r['renderer']}  ({r['size']}x{r['size']}, {r['timing']}, draw + readback of the records)",
           f"{'':<34} {'ms':>8} {'x no debug':>11}"]  # fmt: skip
    for k, v in r["ms"].items():
        out.append(f"{k:<34} {v:>8.3f} {r['ratio'][k]:>11.2f}")
    return out
