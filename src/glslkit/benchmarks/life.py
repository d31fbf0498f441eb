"""The cost of sampling, measured: every Life variant against the numpy baseline, same board.

Reports cells per second, the ratio to numpy, the bytes each variant moves per cell per
step, and the lecture's own arithmetic (9 texture requests of two floats per cell).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from .. import life
from ..errors import GlslkitError, MissingDependency
from ..gpu import Context
from ..images import atomic_path
from ..life._gpu import PackedLife
from ._bandwidth import measure

TITLE = "Game of Life: fetch / gather / compute / packed vs numpy (np.roll), cells per second"


def _sampling_calls(variant: str) -> int:
    return {"numpy": 0, "fetch": 9, "gather": 3, "gather4": 4, "compute": 0, "packed": 0}[variant]


def _make(gpu: Context, variant: str, board: np.ndarray, options: dict[str, Any]) -> Any:
    if variant == "packed" and options:
        return PackedLife(gpu, board, **options)
    return life.make(variant, gpu, board)


def time_variant(gpu: Context, variant: str, board: np.ndarray, min_seconds: float = 0.5,
                 options: dict[str, Any] | None = None) -> dict[str, Any]:  # fmt: skip
    """Steps in chunks that double until `min_seconds` of wall clock (with finish()) passed.

    GPU chunks are multiples of 16 so that `packed` runs whole multi-generation dispatches.
    """
    options = options or {}
    with _make(gpu, variant, board, options) as sim:
        chunk = 1 if variant == "numpy" else 16
        sim.step(chunk)
        sim.finish()
        done, elapsed = 0, 0.0
        while elapsed < min_seconds or done < 2:
            t = time.perf_counter()
            sim.step(chunk)
            sim.finish()
            elapsed += time.perf_counter() - t
            done += chunk
            if variant != "numpy":
                chunk *= 2
        cells = board.size * done / elapsed
        label = variant
        if variant == "packed" and options:
            label = f"packed g{options.get('gens', '-')} b{options.get('band', '-')}" + (
                f" x{options['bands']}" if "bands" in options else ""
            )
        dram = getattr(sim, "dram_bytes_per_cell", 2.0)
        onchip = getattr(sim, "onchip_bytes_per_cell", 9.0)
        kernel = getattr(sim, "kernel", None)
        if kernel == "wave":
            kernel = (
                f"wave, {sim.gens} gens, band {sim.band}, {'shuffle' if sim.shuffle else 'shared'}"
            )
        elif kernel == "multi":
            kernel = f"multi, {sim.gens} gens, band {sim.band}"
    return {"variant": label, "steps": done, "seconds": elapsed, "cells_per_s": cells,
            "dram_bytes_per_cell": dram, "onchip_bytes_per_cell": onchip, "kernel": kernel,
            "sampling_calls": _sampling_calls(variant), "options": options}  # fmt: skip


def check_variant(gpu: Context, variant: str, board: np.ndarray, steps: int, reference: np.ndarray,
                  options: dict[str, Any] | None = None) -> bool:  # fmt: skip
    """Whether `steps` generations from `board` equal the numpy reference, bit for bit."""
    with _make(gpu, variant, board, options or {}) as sim:
        sim.step(steps)
        return bool(np.array_equal(sim.state, reference))


def run(gpu: Context, size: int = 1024, steps: int = 64, variants: tuple[str, ...] | None = None,
        packed: tuple[dict[str, Any], ...] = (), check: bool = True) -> dict[str, Any]:  # fmt: skip
    """Every variant on one soup; bandwidth measured on this device; each variant's state after
    `steps` generations compared with numpy's."""

    life.check_size((size, size), 4.0, gpu)  # the board, numpy's reference and a readback
    board = life.soup((size, size), seed=1)

    names = list(variants or life.VARIANTS)
    bw = measure(gpu)
    reference = life.advance(board, steps) if check else None
    rows = []
    jobs = [(v, None) for v in names] + [("packed", options) for options in packed]
    for v, options in jobs:
        try:
            if v == "numpy" and size > 4096:
                row = time_variant(
                    gpu, v, board[:4096, :4096], min_seconds=0.5
                )  # same rate per cell
                row["note"] = (
                    "timed on a 4096^2 corner (np.roll's rate per cell does not depend on size)"
                )
            else:
                row = time_variant(gpu, v, board, options=options)
            if check and v != "numpy" and reference is not None:
                row["identical"] = check_variant(gpu, v, board, steps, reference, options)
        except GlslkitError as exc:  # one variant the driver refuses does not end the run
            row = {"variant": v, "error": str(exc).splitlines()[-1], "cells_per_s": 0.0,
                   "dram_bytes_per_cell": 0.0, "onchip_bytes_per_cell": 0.0, "sampling_calls": 0,
                   "options": options or {}}  # fmt: skip
        rows.append(row)
    base = next((r["cells_per_s"] for r in rows if r["variant"] == "numpy"), None)
    for r in rows:
        r["ratio_to_numpy"] = r["cells_per_s"] / base if base and r["cells_per_s"] else None
        r["dram_bytes_per_s"] = r["cells_per_s"] * r["dram_bytes_per_cell"]
        r["bandwidth_fraction"] = (
            r["dram_bytes_per_s"] / bw["bytes_per_s"]
            if r["variant"] != "numpy" and r["cells_per_s"]
            else None
        )
    lecture = {"bytes_per_cell": 72, "fps": 30, "gb_per_s": size * size * 72 * 30 / 1e9}
    return {"benchmark": "life", "renderer": gpu.caps.renderer, "size": size, "steps": steps, "rows": rows,
            "bandwidth": bw["bytes_per_s"], "bandwidth_method": bw["method"], "bandwidth_bytes": bw["bytes"],
            "bandwidth_by": bw["by"], "bandwidth_ways": bw["ways"],
            "datasheet_bandwidth": bw["datasheet"], "datasheet_source": bw["datasheet_source"],
            "lecture_arithmetic": lecture, "checked_against_numpy": check}  # fmt: skip


def table(result: dict[str, Any]) -> list[str]:
    lines = [f"renderer: {result['renderer']}  ({result['size']}x{result['size']}; "
             f"state after {result['steps']} steps compared with numpy)"]  # fmt: skip
    lines.append(
        f"{'variant':<26} {'cells/s':>10} {'x numpy':>8} {'calls':>5} {'DRAM B/cell':>11} "
        f"{'on-chip B/cell':>14} {'DRAM GB/s':>9} {'of measured bw':>14} {'identical':>9}"
    )
    for r in result["rows"]:
        ratio = f"{r['ratio_to_numpy']:.2f}" if r["ratio_to_numpy"] else "-"
        frac = f"{r['bandwidth_fraction']:.1%}" if r["bandwidth_fraction"] is not None else "-"
        same = {True: "yes", False: "NO"}.get(r.get("identical"), "-")
        lines.append(
            f"{r['variant']:<26} {r['cells_per_s']:>10.3e} {ratio:>8} {r['sampling_calls']:>5} "
            f"{r['dram_bytes_per_cell']:>11.4f} {r['onchip_bytes_per_cell']:>14.3f} "
            f"{r['dram_bytes_per_s'] / 1e9:>9.1f} {frac:>14} {same:>9}"
        )
        if r.get("error"):
            lines.append(f"{'':<26} failed: {r['error']}")
        if r.get("kernel"):
            lines.append(f"{'':<26} kernel: {r['kernel']}")
        if r.get("note"):
            lines.append(f"{'':<26} {r['note']}")
    bw = result["bandwidth"]
    sheet = (f"; datasheet {result['datasheet_bandwidth'] / 1e9:.0f} GB/s ({result['datasheet_source']})"
             if result.get("datasheet_bandwidth") else "")  # fmt: skip
    ways = result.get("bandwidth_ways") or {"compute-shader copy": bw}
    other = ", ".join(f"{k} {v / 1e9:.1f} GB/s" for k, v in ways.items() if v != bw)
    by = result.get("bandwidth_by", "compute-shader copy")
    lines.append(f"measured bandwidth: {bw / 1e9:.1f} GB/s ({by} of a {result['bandwidth_bytes'] >> 20} MiB buffer, "
                 f"read + write, {result['bandwidth_method']}{'; ' + other if other else ''}){sheet}")  # fmt: skip
    if any((r["bandwidth_fraction"] or 0) > 1 for r in result["rows"]):
        lines.append("above 100 %: that variant moved more bytes a second than the copies did; the measured "
                     "figure is a floor of this card's bandwidth, not its peak")  # fmt: skip
    lines.append("DRAM B/cell: device-memory traffic per cell per generation (board read and written once "
                 "a dispatch, over the generations it advances); on-chip: cache, texture, shared or lane loads")  # fmt: skip
    lec = result["lecture_arithmetic"]
    lines.append(f"the lecture's arithmetic: 9 requests x 2 floats x 4 B = {lec['bytes_per_cell']} B/cell; "
                 f"{result['size']}^2 at {lec['fps']} fps = {lec['gb_per_s']:.2f} GB/s of texture requests")  # fmt: skip
    return lines


def plot(results: list[dict[str, Any]], path: str) -> None:
    """Cells/s per variant (grouped bars, log scale) for each board size, as a PNG drawn by
    matplotlib (the optional `plot` extra; MissingDependency without it). Written to a
    temporary file and renamed: a failed plot leaves an earlier one."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise MissingDependency(
            "bench --plot needs matplotlib: pip install 'glslkit[plot]'"
        ) from None
    variants = [r["variant"] for r in results[0]["rows"]]
    fig, ax = plt.subplots(figsize=(7.6, 4.2), dpi=100)
    width = 0.8 / max(1, len(variants))
    for i, v in enumerate(variants):
        xs = [g + (i - (len(variants) - 1) / 2) * width for g in range(len(results))]
        ys = [next(r["cells_per_s"] for r in res["rows"] if r["variant"] == v) for res in results]
        ax.bar(xs, ys, width * 0.9, label=v)
    ax.set_yscale("log")
    ax.set_xticks(range(len(results)), [f"{res['size']}x{res['size']}" for res in results])
    ax.set_ylabel("cells per second")
    ax.set_title(f"Game of Life, one step per cell: {results[0]['renderer']}", fontsize=10)
    ax.grid(axis="y", which="both", alpha=0.3)
    ax.legend(fontsize=8, ncols=min(3, len(variants)))
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
