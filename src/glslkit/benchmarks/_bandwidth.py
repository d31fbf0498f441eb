"""Device-memory bandwidth, measured by glslkit on the device it runs on (a buffer copied by a
compute shader and by the driver), with the vendor's datasheet figure beside it where the renderer names one."""

from __future__ import annotations

import functools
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
    of `nbytes` (256 MiB on a GPU, the footprint of bench life's 16384^2 board and its copy;
    128 MiB on llvmpipe) copied `repeats` times by a compute shader (on two grids, 8192 and
    65536 groups of 256) and `repeats` times by the driver (glCopyBufferSubData); the best copy
    of each way, by GPU timer where it is trustworthy, else wall clock after finish().
    `bytes_per_s` is the faster way (named in `by`; both in `ways`): neither reaches every
    card's peak, so it is a floor of what the card can move. The source is filled and every
    buffer made on the GPU, none written or cleared from the host before the timing (with a
    host-filled source and a cleared destination an H200 copied at 0.1 TB/s, 20x slower). Each copy is checked after it is timed (a MiB at
    the start, middle and end): GlslkitError if one is unlike the source; GL errors of a
    buffer the device cannot hold."""

    software = gpu.caps.is_software
    nbytes = nbytes or (128 << 20 if software else 256 << 20)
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
            timed = q.elapsed_ns / 1e9 if gpu.caps.timer_trustworthy and q.elapsed_ns else wall
            fastest = min(fastest, timed)
        return 2 * nbytes / fastest

    def check(way: str, dst: Any) -> None:
        gpu.mgl.memory_barrier()  # the shader's writes, seen by the reads below
        for at in sorted({0, nbytes // 2 - (nbytes // 2) % 16, max(0, nbytes - (1 << 20))}):
            n = min(1 << 20, nbytes - at)  # a MiB at the start, middle and end
            words = np.arange(at // 4, (at + n) // 4, dtype=np.uint32) * np.uint32(2654435761)
            if dst.buf.read(n, offset=at) != words.tobytes():
                raise GlslkitError(f"bench: the {way} of the bandwidth measurement left bytes "
                                   f"{at}..{at + n} of the copy unlike the source; no figure is given")  # fmt: skip

    path = load_shader("benchmarks/copy.glsl")
    ways: dict[str, float] = {}
    with gpu.buffer(size=nbytes) as src, gpu.buffer(size=nbytes) as dst, \
            gpu.buffer(size=nbytes) as dst2, gpu.effect(path) as copy, \
            gpu.effect(path, defines={"FILL": None}) as fill:  # fmt: skip
        grids = sorted({max(1, min(g, -(-count // 256))) for g in (8192, 65536)})
        fill.set({"count": count, "stride": grids[-1] * 256})
        fill.bind_block("Src", dst)  # unread; a block must be bound
        fill.bind_block("Dst", src)
        fill.dispatch(grids[-1])
        copy.bind_block("Src", src)
        copy.bind_block("Dst", dst)
        rates = []
        for groups in grids:  # which grid suits a card is the card's: the faster one counts
            copy.set({"count": count, "stride": groups * 256})
            rates.append(best(functools.partial(copy.dispatch, groups, barrier=False)))
        ways["compute-shader copy"] = max(rates)
        check("compute-shader copy", dst)
        ways["glCopyBufferSubData"] = best(lambda: gpu.mgl.copy_buffer(dst2.buf, src.buf))
        check("glCopyBufferSubData", dst2)
    by = max(ways, key=ways.__getitem__)
    sheet = datasheet(gpu.caps.renderer)
    return {"bytes_per_s": ways[by], "by": by, "ways": ways, "bytes": nbytes, "method": method,
            "datasheet": sheet[0] if sheet else None, "datasheet_source": sheet[1] if sheet else None}  # fmt: skip
