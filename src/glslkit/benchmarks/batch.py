"""Frames per second of a tessellated animation rendered serially, by K worker processes and
on a local Ray cluster, in one run; and what encoding the MP4 of those frames costs (the part
that does not spread)."""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path
from typing import Any

from .. import batch
from .._resources import load_shader
from ..gpu import Context
from ..images import Animation, video_available
from ..scene import Job

TITLE = (
    "batch: a 300-frame 512x512 tessellated animation, serial vs --workers vs a local Ray cluster"
)


def run(
    gpu: Context, size: int = 512, steps: int = 300, workers: int | None = None
) -> dict[str, Any]:

    frames = steps
    k = workers or max(2, os.cpu_count() or 2)
    job = Job.make(str(load_shader("demos/icosphere.glsl")), size=(size, size), set={"innerTess": 12, "outerTess": 12},
                    define={"FACET_SHADING": "1"}, device="llvmpipe" if gpu.caps.is_software else None)  # fmt: skip
    units = [batch.Unit(i, i) for i in range(frames)]
    rows: dict[str, float] = {}
    results = None
    for label, workers_now in (("serial (one process)", 1), (f"--workers {k}", k)):
        t0 = time.perf_counter()
        results, _ = batch.run(job, units, workers=workers_now)
        rows[label] = frames / (time.perf_counter() - t0)
    try:
        import ray  # noqa: F401

        t0 = time.perf_counter()
        batch.run(job, units, cluster="local")
        rows["Ray, local cluster (start included)"] = frames / (time.perf_counter() - t0)
    except ImportError:
        pass
    encode = None
    if video_available() and results is not None:
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            anim = Animation(Path(tmp) / "a.mp4", 30.0)
            for r in results:
                if r.image is not None:
                    anim.add(r.image)
            anim.close()
            encode = frames / (time.perf_counter() - t0)
    return {"benchmark": "batch", "renderer": gpu.caps.renderer, "frames": frames, "size": size,
            "cpus": os.cpu_count(), "frames_per_s": rows, "encode_frames_per_s": encode}  # fmt: skip


def table(r: dict[str, Any]) -> list[str]:
    base = next(iter(r["frames_per_s"].values()))
    out = [f"renderer: {r['renderer']}  ({r['frames']} frames, {r['size']}x{r['size']}, {r['cpus']} CPUs)",
           f"{'':<38} {'frames/s':>9} {'x serial':>9}"]  # fmt: skip
    for k, v in r["frames_per_s"].items():
        out.append(f"{k:<38} {v:>9.1f} {v / base:>9.2f}")
    if r["encode_frames_per_s"]:
        out.append(
            f"{'MP4 encoding of the frames (one process)':<38} {r['encode_frames_per_s']:>9.1f}"
        )
    return out
