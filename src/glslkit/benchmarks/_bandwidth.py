"""Device-memory bandwidth, measured by glslkit on the device it runs on (a buffer copied by a
compute shader and by the driver), with the vendor's datasheet figure beside it where the renderer names one."""

from __future__ import annotations

import re
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from .._resources import load_shader
from ..errors import GlslkitError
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
    """Device-memory bandwidth in bytes/s (bytes read + bytes written, over seconds): a buffer
    of `nbytes` (1 GiB on a GPU, 128 MiB on llvmpipe) copied `repeats` times by a compute
    shader and `repeats` times by the driver (glCopyBufferSubData); the best copy of each, by
    GPU timer where it is trustworthy, else wall clock after finish(). `bytes_per_s` is the
    faster way (named in `by`; both in `ways`): neither reaches every card's peak, so it is a
    floor of what the card can move. Each copy is checked (a MiB at the start, middle and end):
    GlslkitError if one is unlike the source; GL errors of a buffer the device cannot hold."""

    software = gpu.caps.is_software
    nbytes = nbytes or ((128 if software else 1024) << 20)
    nbytes -= nbytes % 16
    count = nbytes // 16
    method = "gpu timer" if gpu.caps.timer_trustworthy else "wall clock"

    def best(run: Callable[[], None]) -> float:
        run()
        gpu.finish()
        fastest = float("inf")
        for _ in range(repeats):
            t0 = time.perf_counter()
            with Queries(gpu.gl) as q:
                run()
            gpu.finish()
            wall = time.perf_counter() - t0
            fastest = min(
                fastest, q.elapsed_ns / 1e9 if gpu.caps.timer_trustworthy and q.elapsed_ns else wall
            )
        return 2 * nbytes / fastest

    words = np.arange(nbytes // 4, dtype=np.uint32) * np.uint32(2654435761)  # no two windows alike
    with gpu.buffer(words) as src, gpu.buffer(size=nbytes) as dst, \
            gpu.effect(load_shader("benchmarks/copy.glsl")) as fx:  # fmt: skip
        groups = max(1, min(8192, -(-count // 256)))  # enough invocations to fill any GPU
        fx.set({"count": count, "stride": groups * 256})
        fx.bind_block("Src", src)
        fx.bind_block("Dst", dst)

        def copied(way: str, run: Callable[[], None]) -> float:
            dst.buf.clear()
            rate = best(run)
            gpu.mgl.memory_barrier()  # the shader's writes, seen by the reads below
            for at in sorted({0, nbytes // 2 - (nbytes // 2) % 16, max(0, nbytes - (1 << 20))}):
                n = min(1 << 20, nbytes - at)  # a MiB at the start, middle and end
                if dst.buf.read(n, offset=at) != words.data.cast("B")[at : at + n]:
                    raise GlslkitError(f"bench: the {way} of the bandwidth measurement left bytes "
                                       f"{at}..{at + n} of the copy unlike the source; no figure is given")  # fmt: skip
            return rate

        ways = {
            "compute-shader copy": copied(
                "compute-shader copy", lambda: fx.dispatch(groups, barrier=False)
            ),
            "glCopyBufferSubData": copied(
                "glCopyBufferSubData", lambda: gpu.mgl.copy_buffer(dst.buf, src.buf)
            ),
        }
    by = max(ways, key=ways.__getitem__)
    sheet = datasheet(gpu.caps.renderer)
    return {"bytes_per_s": ways[by], "by": by, "ways": ways, "bytes": nbytes, "method": method,
            "datasheet": sheet[0] if sheet else None, "datasheet_source": sheet[1] if sheet else None}  # fmt: skip
