"""Device-memory bandwidth, measured by glslkit on the device it runs on (a buffer copy in a
compute shader), with the vendor's datasheet figure beside it where the renderer names one."""

from __future__ import annotations

import re
import time
from typing import Any

from .._resources import load_shader
from ..gpu import Context
from ..gpu._query import Queries

# Datasheet peaks, bytes/s, by a pattern of the renderer string
DATASHEET = (
    (r"H200", 4.8e12, "NVIDIA H200 datasheet, 4.8 TB/s HBM3e"),
    (r"H100.*NVL", 3.9e12, "NVIDIA H100 NVL datasheet, 3.9 TB/s"),
    (r"H100.*PCIe", 2.0e12, "NVIDIA H100 PCIe datasheet, 2.0 TB/s"),
    (r"H100", 3.35e12, "NVIDIA H100 SXM5 datasheet, 3.35 TB/s HBM3"),
    (r"A100.*80GB", 2.039e12, "NVIDIA A100 80GB datasheet, 2.0 TB/s"),
    (r"A100", 1.555e12, "NVIDIA A100 40GB datasheet, 1.6 TB/s"),
    (r"L40S|L40\b", 0.864e12, "NVIDIA L40/L40S datasheet, 864 GB/s"),
    (r"A40", 0.696e12, "NVIDIA A40 datasheet, 696 GB/s"),
)


def datasheet(renderer: str) -> tuple[float, str] | None:
    for pattern, bw, source in DATASHEET:
        if re.search(pattern, renderer):
            return bw, source
    return None


def measure(gpu: Context, nbytes: int | None = None, repeats: int = 5) -> dict[str, Any]:
    """Copy a buffer of `nbytes` (1 GiB on a GPU, 128 MiB on llvmpipe) `repeats` times; the
    best copy's (bytes read + bytes written) / seconds, by GPU timer where it is trustworthy."""

    software = gpu.caps.is_software
    nbytes = nbytes or ((128 if software else 1024) << 20)
    nbytes -= nbytes % 16
    count = nbytes // 16
    with gpu.buffer(size=nbytes) as src, gpu.buffer(size=nbytes) as dst, \
            gpu.effect(load_shader("benchmarks/copy.glsl")) as fx:  # fmt: skip
        groups = max(1, min(8192, -(-count // 256)))  # enough invocations to fill any GPU
        fx.set({"count": count, "stride": groups * 256})
        fx.bind_block("Src", src)
        fx.bind_block("Dst", dst)
        fx.dispatch(groups)
        gpu.finish()
        best = float("inf")
        method = "gpu timer" if gpu.caps.timer_trustworthy else "wall clock"
        for _ in range(repeats):
            t0 = time.perf_counter()
            with Queries(gpu.gl) as q:
                fx.dispatch(groups, barrier=False)
            gpu.finish()
            wall = time.perf_counter() - t0
            seconds = q.elapsed_ns / 1e9 if gpu.caps.timer_trustworthy and q.elapsed_ns else wall
            best = min(best, seconds)
    measured = 2 * nbytes / best
    sheet = datasheet(gpu.caps.renderer)
    return {"bytes_per_s": measured, "bytes": nbytes, "method": method,
            "datasheet": sheet[0] if sheet else None, "datasheet_source": sheet[1] if sheet else None}  # fmt: skip
