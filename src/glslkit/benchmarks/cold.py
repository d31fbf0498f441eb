"""Cold start: `glslkit render` of the icosphere, process start to PNG, against a plain
moderngl script that renders the same image (tools/cold_render_baseline.py, or the copy of
it packaged here), run alternately in fresh processes; medians of wall clock."""

from __future__ import annotations

import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from .._resources import load_shader
from ..gpu import Context

TITLE = "cold render: glslkit render vs a plain moderngl script, process start to PNG"


def _timed(cmd: list[str], env: dict[str, str]) -> tuple[float, float]:
    """(wall seconds, CPU seconds of the process and its threads and children)."""

    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def run(gpu: Context, size: int = 512, repeats: int = 15) -> dict[str, Any]:
    effect = load_shader("demos/icosphere.glsl")
    baseline = Path(__file__).with_name("cold_baseline.py")
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)  # as a user's machine runs it: bytecode cached
    if gpu.device is not None:
        env["GLSLKIT_DEVICE"] = str(gpu.device.index)
    with tempfile.TemporaryDirectory() as tmp:
        ours = [sys.executable, "-m", "glslkit", "render", str(effect), "--set", "innerTess=4",
                "--set", "outerTess=4", "--size", f"{size}x{size}", "-o", f"{tmp}/g.png"]  # fmt: skip
        plain = [sys.executable, str(baseline), str(effect), f"{tmp}/b.png", str(size)]
        for cmd in (ours, plain):  # warm the caches (bytecode, driver shader cache)
            _timed(cmd, env)
        a, b, c = [], [], []
        for _ in range(repeats):
            a.append(_timed(ours, env))
            b.append(_timed(plain, env))
            c.append(_timed([*ours, "--timeout", "0"], env))

    def med(runs: list[tuple[float, float]], k: int) -> float:
        return statistics.median(r[k] for r in runs)

    return {"benchmark": "cold", "renderer": gpu.caps.renderer, "size": size, "repeats": repeats,
            "glslkit_s": med(a, 0), "glslkit_no_worker_s": med(c, 0), "moderngl_s": med(b, 0),
            "ratio": med(a, 0) / med(b, 0), "timeout_overhead": med(a, 0) / med(c, 0),
            "glslkit_cpu_s": med(a, 1), "glslkit_no_worker_cpu_s": med(c, 1), "moderngl_cpu_s": med(b, 1),
            "cpu_ratio": med(a, 1) / med(b, 1), "cpu_timeout_overhead": med(a, 1) / med(c, 1)}  # fmt: skip


def table(r: dict[str, Any]) -> list[str]:
    return [
        f"renderer: {r['renderer']}  (icosphere, {r['size']}x{r['size']}, median of {r['repeats']} fresh processes each)",
        f"{'':<32} {'wall':>8} {'x':>6} {'CPU':>8} {'x':>6}",
        f"{'plain moderngl script':<32} {r['moderngl_s'] * 1000:6.0f}ms {1:>6.2f} {r['moderngl_cpu_s'] * 1000:6.0f}ms {1:>6.2f}",
        f"{'glslkit render':<32} {r['glslkit_s'] * 1000:6.0f}ms {r['ratio']:>6.2f} {r['glslkit_cpu_s'] * 1000:6.0f}ms "
        f"{r['cpu_ratio']:>6.2f}",
        f"{'glslkit render --timeout 0':<32} {r['glslkit_no_worker_s'] * 1000:6.0f}ms "
        f"{r['glslkit_no_worker_s'] / r['moderngl_s']:>6.2f} {r['glslkit_no_worker_cpu_s'] * 1000:6.0f}ms "
        f"{r['glslkit_no_worker_cpu_s'] / r['moderngl_cpu_s']:>6.2f}",
        "CPU: user + system time of the process, its threads and children (steadier than wall "
        "clock on a shared machine)",
    ]
