"""Per-draw overhead: the same small draws through raw moderngl and through glslkit, in one
run, and 10,000 cubes drawn instanced versus one draw each.

The draw is tiny on purpose (a cube, 36 indices, into 64x64) so the time is the API's, not
the GPU's. glslkit's plan path (`target.plan(fx, mesh).draw()`, one uniform changed per
draw) and `target.draw()` (a plan looked up per call) are checked against moderngl's
`prog['t'].value = x; vao.render()` on the same context; `target.draw(stats=True)` (a
primitives and a timer query around each draw, which flushes llvmpipe's rasterizer) is shown
for comparison.
"""

from __future__ import annotations

import time
from typing import Any

import moderngl
import numpy as np

from .. import geometry
from .._resources import load_shader
from ..gpu import Context

TITLE = "draw overhead: glslkit's draw plan vs raw moderngl (same draws), 10k cubes instanced vs one draw each"


def _time(fn, n: int, gpu: Context, repeats: int = 5) -> float:
    """Median seconds per call over `repeats` runs of n calls (wall clock, finish() at the end)."""
    fn(min(n, 100))
    gpu.finish()
    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn(n)
        gpu.finish()
        runs.append((time.perf_counter() - t0) / n)
    return float(np.median(runs))


def run(gpu: Context, size: int = 64, draws: int = 2000, cubes: int = 10_000) -> dict[str, Any]:
    mesh = geometry.cube()
    mgl = gpu.mgl
    with gpu.effect(load_shader("benchmarks/draw.glsl")) as fx, gpu.target((size, size)) as target:
        fx["columns"] = 1
        fx["t"] = 0.0
        plan = target.plan(fx, mesh)
        # raw moderngl: the same shaders, buffers and framebuffer, no glslkit in the loop
        prog = mgl.program(vertex_shader=fx.source.stages["vertex"].text,
                           fragment_shader=fx.source.stages["fragment"].text)  # fmt: skip
        vbo = mgl.buffer(mesh.positions.astype("f4").tobytes())
        assert mesh.indices is not None
        ibo = mgl.buffer(mesh.indices.astype("u4").tobytes())
        vao = mgl.vertex_array(
            prog, [(vbo, "3f", "in_Position")], index_buffer=ibo, index_element_size=4
        )
        prog["columns"].value = 1  # type: ignore[union-attr]
        uniform: Any = prog["t"]
        try:
            target.fbo.use()
            mgl.enable_only(moderngl.DEPTH_TEST)
            gpu.state.forget()

            def raw(n: int) -> None:
                for i in range(n):
                    uniform.value = i * 1e-3
                    vao.render(moderngl.TRIANGLES)

            def planned(n: int) -> None:
                for i in range(n):
                    fx["t"] = i * 1e-3
                    plan.draw()

            def drawn(n: int) -> None:
                for i in range(n):
                    target.draw(fx, mesh, uniforms={"t": i * 1e-3})

            def counted(n: int) -> None:
                for i in range(n):
                    target.draw(fx, mesh, uniforms={"t": i * 1e-3}, stats=True)

            t_raw = _time(raw, draws, gpu)
            gpu.state.forget()
            t_plan = _time(planned, draws, gpu)
            t_draw = _time(drawn, draws, gpu)
            t_counted = _time(counted, max(50, draws // 10), gpu)
            gpu.state.forget()
            t_raw2 = _time(raw, draws, gpu)  # again, after: the machine's drift shows here
            gpu.state.forget()
            # 10k cubes: one instanced draw vs one draw each
            columns = int(np.ceil(np.sqrt(cubes)))
            fx["columns"] = columns
            t_inst = _time(
                lambda n: [plan.draw(instances=cubes) for _ in range(n)], 5, gpu, repeats=3
            )
            t_each = _time(lambda n: [plan.draw() for _ in range(n * cubes)], 1, gpu, repeats=3)
            target.clear()
            stats = target.draw(fx, mesh, instances=cubes, stats=True)
        finally:
            vao.release()
            vbo.release()
            ibo.release()
            prog.release()
    base = min(t_raw, t_raw2)
    return {
        "benchmark": "draw", "renderer": gpu.caps.renderer, "size": size, "draws": draws,
        "raw_us": t_raw * 1e6, "raw_again_us": t_raw2 * 1e6, "plan_us": t_plan * 1e6,
        "target_draw_us": t_draw * 1e6, "plan_ratio": t_plan / base, "target_draw_ratio": t_draw / base,
        "counted_us": t_counted * 1e6, "counted_ratio": t_counted / base,
        "cubes": cubes, "instanced_ms": t_inst * 1e3, "one_each_ms": t_each * 1e3,
        "instanced_speedup": t_each / t_inst, "instanced_primitives": stats.primitives,
    }  # fmt: skip


def table(r: dict[str, Any]) -> list[str]:
    base = min(r["raw_us"], r["raw_again_us"])
    return [
        f"renderer: {r['renderer']}  (a cube, 36 indices, {r['size']}x{r['size']}, one uniform changed per draw)",
        f"{'path':<44} {'us/draw':>9} {'x raw':>7}   (x raw: over the faster of the two raw runs)",
        f"{'raw moderngl (uniform.value, vao.render)':<44} {r['raw_us']:>9.2f} {r['raw_us'] / base:>7.2f}",
        f"{'glslkit plan.draw() after fx[name] = value':<44} {r['plan_us']:>9.2f} {r['plan_ratio']:>7.2f}",
        f"{'glslkit target.draw()':<44} {r['target_draw_us']:>9.2f} {r['target_draw_ratio']:>7.2f}",
        f"{'glslkit target.draw(stats=True) (+ counts)':<44} {r['counted_us']:>9.2f} {r['counted_ratio']:>7.2f}",
        f"{'raw moderngl again (drift check)':<44} {r['raw_again_us']:>9.2f} {r['raw_again_us'] / base:>7.2f}",
        f"{r['cubes']} cubes: one instanced draw {r['instanced_ms']:.2f} ms, one draw each "
        f"{r['one_each_ms']:.1f} ms ({r['instanced_speedup']:.0f}x; {r['instanced_primitives']} triangles)",
    ]
