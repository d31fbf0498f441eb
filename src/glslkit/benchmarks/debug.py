"""What --debug costs: the same 512x512 full-screen draw without printf, with one printf
compiled in but the selection on one pixel, and with every pixel printing (capped); the
baseline (no debug) in the same run. A shader of some weight (a few dozen ALU operations a
pixel) so the ratio says something about real shaders.

And what many calls cost to compile (the first draw: compile, draw, read back): the calls as
glslkit writes them (the counter read once where main starts, drops added where an invocation
ends) against the way it falls back to when a stage has no single `void main() {` in its
text (each call reads the counter and counts its own drop), in the same run. Each shader has
its own constant so no shader cache answers."""

from __future__ import annotations

import random
import time
from typing import Any

from .. import geometry
from .._resources import load_shader
from ..gpu import Context
from ._timing import time_gpu

TITLE = "debug cost: one printf at a selected pixel vs no debug, 512x512 (and every pixel printing)"


def _first_draw(gpu: Context, calls: int, settled: bool) -> float:
    """Seconds to compile, draw 8x8 and read back a fragment stage of `calls` printf calls."""
    body = "\n".join(f'    printf("i=%d v=%f c=%v3f", {i}, v + {i}.0, c);' for i in range(calls))
    hidden = "" if settled else "#define MAIN main\n"  # no `void main() {` in the text
    src = (f"#version 430\n{hidden}uniform float v;\nout vec4 o;\n"
           f"void {'main' if settled else 'MAIN'}() {{\n    vec3 c = vec3(gl_FragCoord.xy / 8.0, v);\n"
           f"{body}\n    o = vec4(c, {random.random():.9f});\n}}\n")  # fmt: skip
    start = time.perf_counter()
    with gpu.effect(source=src, debug=True) as fx, gpu.target((8, 8)) as t:
        t.draw(fx, geometry.fullscreen(), uniforms={"v": 0.5})
        fx.debug_records()
    return time.perf_counter() - start


def run(gpu: Context, size: int = 512, repeats: int = 7,
        calls: tuple[int, ...] = (25, 50, 100)) -> dict[str, Any]:  # fmt: skip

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
    compile_s = {n: {"settled": _first_draw(gpu, n, True), "per call": _first_draw(gpu, n, False)}
                 for n in calls}  # fmt: skip
    return {"benchmark": "debug", "renderer": gpu.caps.renderer, "size": size, "timing": source,
            "ms": {k: v * 1e3 for k, v in rows.items()}, "ratio": {k: v / base for k, v in rows.items()},
            "compile_s": compile_s}  # fmt: skip


def table(r: dict[str, Any]) -> list[str]:
    out = [f"renderer: {r['renderer']}  ({r['size']}x{r['size']}, {r['timing']}, draw + readback of the records)",
           f"{'':<34} {'ms':>8} {'x no debug':>11}"]  # fmt: skip
    for k, v in r["ms"].items():
        out.append(f"{k:<34} {v:>8.3f} {r['ratio'][k]:>11.2f}")
    out += ["", "first draw of N printf calls (compile + draw + read back), seconds:",
            f"{'calls':>6} {'as written':>11} {'per-call drops':>15} {'ratio':>6}"]  # fmt: skip
    for n, t in r.get("compile_s", {}).items():
        out.append(
            f"{n:>6} {t['settled']:>11.2f} {t['per call']:>15.2f} {t['per call'] / t['settled']:>6.1f}"
        )
    return out
