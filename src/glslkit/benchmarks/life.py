"""The cost of sampling, measured: every Life variant against the numpy baseline, same board.

Reports cells per second, the ratio to numpy, the bytes each variant moves per cell per
step, and the lecture's own arithmetic (9 texture requests of two floats per cell).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from .. import life
from ..gpu import Context

TITLE = "Game of Life: fetch / gather / compute / packed vs numpy (np.roll), cells per second"
H100_BANDWIDTH = 3.35e12  # bytes/s, NVIDIA H100 SXM5 datasheet (HBM3)


def _bytes_per_cell(sim: Any) -> float:
    """Memory traffic per cell per step: reads the variant makes plus the write."""
    variant = sim.variant
    if variant in ("fetch", "gather", "gather4", "numpy"):
        return 9.0 + 1.0  # 9 one-byte cells read (gathers fetch them in fewer calls), 1 written
    if variant == "compute":
        return 18 * 18 / 256 + 1.0
    return sim.reads_per_cell + 4 / 32  # packed: words read per cell, plus one bit written


def _sampling_calls(variant: str) -> int:
    return {"numpy": 0, "fetch": 9, "gather": 3, "gather4": 4, "compute": 0, "packed": 0}[variant]


def host_bandwidth() -> float:
    """A numpy copy of 256 MB, in bytes/s (read + write), the CPU's practical memory limit."""
    a = np.ones(32 * 1024 * 1024, dtype=np.float64)
    b = np.empty_like(a)
    best = 0.0
    for _ in range(3):
        t = time.perf_counter()
        np.copyto(b, a)
        best = max(best, 2 * a.nbytes / (time.perf_counter() - t))
    return best


def time_variant(
    gpu: Context, variant: str, board: np.ndarray, steps: int, min_seconds: float = 0.3
) -> dict[str, Any]:
    """Steps in chunks that double until `min_seconds` have passed or `steps` are done.

    GPU chunks are multiples of 16 so that `packed` runs its 16-generation dispatches.
    """
    with life.make(variant, gpu, board) as sim:
        chunk = 1 if variant == "numpy" else 16
        sim.step(chunk)
        sim.finish()
        done, elapsed = 0, 0.0
        while done < steps and (elapsed < min_seconds or done < 2):
            n = min(chunk, steps - done)
            t = time.perf_counter()
            sim.step(n)
            sim.finish()
            elapsed += time.perf_counter() - t
            done += n
            chunk *= 2
        cells = board.size * done / elapsed
        return {"variant": variant, "steps": done, "seconds": elapsed, "cells_per_s": cells,
                "bytes_per_cell": _bytes_per_cell(sim), "sampling_calls": _sampling_calls(variant)}  # fmt: skip


def run(
    gpu: Context, size: int = 1024, steps: int = 64, variants: tuple[str, ...] | None = None
) -> dict[str, Any]:
    board = life.soup((size, size), seed=1)
    names = variants or tuple(life.VARIANTS)
    rows = [time_variant(gpu, v, board, steps) for v in names]
    base = next((r["cells_per_s"] for r in rows if r["variant"] == "numpy"), None)
    if gpu.caps.is_software:
        bw, bw_source = host_bandwidth(), "numpy copy of 256 MB on this machine (read + write)"
    elif "nvidia" in gpu.caps.vendor.lower() and "H100" in gpu.caps.renderer:
        bw, bw_source = H100_BANDWIDTH, "NVIDIA H100 SXM5 datasheet, 3.35 TB/s"
    else:
        bw, bw_source = None, "unknown for this device"
    for r in rows:
        r["ratio_to_numpy"] = r["cells_per_s"] / base if base else None
        r["bandwidth_fraction"] = (
            r["cells_per_s"] * r["bytes_per_cell"] / bw if bw and r["variant"] != "numpy" else None
        )
    lecture = {"bytes_per_cell": 72, "fps": 30, "gb_per_s": size * size * 72 * 30 / 1e9}
    return {"benchmark": "life", "renderer": gpu.caps.renderer, "size": size, "steps": steps, "rows": rows,
            "bandwidth": bw, "bandwidth_source": bw_source, "lecture_arithmetic": lecture}  # fmt: skip


def table(result: dict[str, Any]) -> list[str]:
    lines = [
        f"renderer: {result['renderer']}  ({result['size']}x{result['size']}, up to {result['steps']} steps)"
    ]
    lines.append(
        f"{'variant':<8} {'cells/s':>10} {'x numpy':>8} {'calls':>6} {'B/cell':>7} {'of bandwidth':>13}"
    )
    for r in result["rows"]:
        ratio = f"{r['ratio_to_numpy']:.2f}" if r["ratio_to_numpy"] else "-"
        frac = f"{r['bandwidth_fraction']:.1%}" if r["bandwidth_fraction"] is not None else "-"
        lines.append(
            f"{r['variant']:<8} {r['cells_per_s']:>10.3e} {ratio:>8} {r['sampling_calls']:>6} {r['bytes_per_cell']:>7.3f} {frac:>13}"
        )
    bw = result["bandwidth"]
    lines.append(
        f"bandwidth used for the fraction: {bw / 1e9:.1f} GB/s ({result['bandwidth_source']})"
        if bw
        else "bandwidth: unknown"
    )
    lec = result["lecture_arithmetic"]
    lines.append(f"the lecture's arithmetic: 9 requests x 2 floats x 4 B = {lec['bytes_per_cell']} B/cell; "
                 f"{result['size']}^2 at {lec['fps']} fps = {lec['gb_per_s']:.2f} GB/s of texture requests")  # fmt: skip
    return lines


def plot(results: list[dict[str, Any]], path: str) -> None:
    """Cells/s per variant (bars, log scale) for each board size, as a PNG."""
    import math

    from PIL import Image, ImageDraw, ImageFont

    from ..images import save_png

    variants = [r["variant"] for r in results[0]["rows"]]
    colors = [
        (120, 120, 130),
        (230, 140, 60),
        (120, 200, 120),
        (200, 100, 180),
        (230, 210, 80),
        (70, 140, 230),
    ]
    w, h, left, bottom = 760, 420, 70, 60
    img = Image.new("RGB", (w, h), (250, 250, 252))
    d = ImageDraw.Draw(img)
    font = ImageFont.load_default(size=13)
    values = [r["cells_per_s"] for res in results for r in res["rows"]]
    lo, hi = math.floor(math.log10(min(values))), math.ceil(math.log10(max(values)))

    def y_of(v: float) -> float:
        return h - bottom - (math.log10(v) - lo) / max(hi - lo, 1) * (h - bottom - 40)

    for e in range(lo, hi + 1):
        y = y_of(10**e)
        d.line((left, y, w - 20, y), fill=(220, 220, 225))
        d.text((8, y - 7), f"1e{e}", fill=(80, 80, 80), font=font)
    group_w = (w - left - 20) / len(results)
    bar = group_w / (len(variants) + 1)
    for g, res in enumerate(results):
        x0 = left + g * group_w + bar / 2
        for i, r in enumerate(res["rows"]):
            x = x0 + i * bar
            d.rectangle(
                (x, y_of(r["cells_per_s"]), x + bar * 0.85, h - bottom),
                fill=colors[i % len(colors)],
            )
        d.text((x0, h - bottom + 8), f"{res['size']}x{res['size']}", fill=(40, 40, 40), font=font)
    for i, v in enumerate(variants):
        d.rectangle((left + i * 110, 12, left + i * 110 + 12, 24), fill=colors[i % len(colors)])
        d.text((left + i * 110 + 16, 11), v, fill=(40, 40, 40), font=font)
    d.text(
        (left, h - 24), f"cells per second, {results[0]['renderer']}", fill=(40, 40, 40), font=font
    )
    save_png(np.asarray(img), path)
