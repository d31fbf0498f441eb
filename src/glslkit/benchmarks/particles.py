"""Particles: updates per second by compute shader and by transform feedback (the same step,
demos/particles/update.glsl), and geometry-shader quads drawn per second; numpy's step of the
same equations is the baseline, in the same run."""

from __future__ import annotations

import functools
import time
from typing import Any

from ..demos import particles as pt
from ..gpu import Context
from ._timing import time_gpu

TITLE = "particles: updates/s, compute vs transform feedback (numpy baseline), GS quads drawn/s"


def run(gpu: Context, size: int = 512, count: int | None = None, steps: int = 20,
        repeats: int = 5) -> dict[str, Any]:  # fmt: skip

    count = count or (100_000 if gpu.caps.is_software else 1_000_000)
    rows: dict[str, Any] = {}
    state = pt.initial_state(min(count, 100_000))
    t0 = time.perf_counter()
    pt.step_numpy(state, 5)
    rows["numpy"] = len(state) * 5 / (time.perf_counter() - t0)
    for method in ("compute", "feedback"):
        sim = pt.Simulation(gpu, count, method)
        try:
            t = time_gpu(gpu, functools.partial(sim.step, steps), repeats)
            rows[method] = count * steps / t.seconds
            source = t.source
        finally:
            sim.release()
    sim = pt.Simulation(gpu, count, "compute")
    renderer = pt.Renderer(gpu, count, (size, size))
    try:
        sim.step(60)
        box: dict[str, Any] = {}

        def draw() -> int:
            box["stats"] = renderer.draw(sim, stats=True)
            return box["stats"].gpu_ns

        d = time_gpu(gpu, draw, repeats)
        quads = box["stats"].primitives // 2
    finally:
        renderer.release()
        sim.release()
    return {
        "benchmark": "particles", "renderer": gpu.caps.renderer, "count": count, "steps": steps,
        "size": size, "timing": source, "numpy_updates_per_s": rows["numpy"],
        "compute_updates_per_s": rows["compute"], "feedback_updates_per_s": rows["feedback"],
        "quads": quads, "draw_ms": d.seconds * 1e3, "quads_per_s": quads / d.seconds,
    }  # fmt: skip


def table(r: dict[str, Any]) -> list[str]:
    base = r["numpy_updates_per_s"]
    return [
        f"renderer: {r['renderer']}  ({r['count']:,} particles, {r['timing']})",
        f"{'step':<34} {'updates/s':>11} {'x numpy':>8}",
        f"{'numpy (float32, vectorised)':<34} {base:>11.3e} {1.0:>8.2f}",
        f"{'compute shader (in place)':<34} {r['compute_updates_per_s']:>11.3e} {r['compute_updates_per_s'] / base:>8.1f}",
        f"{'transform feedback (ping-pong)':<34} {r['feedback_updates_per_s']:>11.3e} {r['feedback_updates_per_s'] / base:>8.1f}",
        f"draw: {r['quads']:,} geometry-shader quads at {r['size']}x{r['size']}, additive: "
        f"{r['draw_ms']:.2f} ms, {r['quads_per_s']:.3e} quads/s",
    ]
