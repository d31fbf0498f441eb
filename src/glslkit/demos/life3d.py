"""Life in 3D: one cube per live cell in a single instanced draw, the last K generations stacked."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import geometry, life
from ..gpu import Context, DrawStats, Effect
from ..images import save_gif, save_png, save_video, video_available
from ._common import load, outdir
from .life import board_for

TITLE = (
    "Life in 3D: one instanced draw (gl_InstanceID -> a cell), last generations stacked in height"
)
CHECK = "compare"


def instances(history: list[np.ndarray]) -> np.ndarray:
    """(n, 4) int32 rows (column, row, age, 0) for every live cell; age 0 is the newest."""
    parts = []
    for age, board in enumerate(reversed(history)):
        rows, cols = np.nonzero(board)
        parts.append(np.stack([cols, rows, np.full_like(rows, age), np.zeros_like(rows)], axis=1))
    return np.concatenate(parts).astype(np.int32) if parts else np.zeros((0, 4), np.int32)


def camera(history: list[np.ndarray], *, top_down: bool = False) -> geometry.OrbitCamera:
    """Frames the live cells of the whole history (the board's middle at the origin)."""
    rows, cols = np.nonzero(np.any(np.stack(history), axis=0))
    h, w = history[-1].shape
    if len(rows) == 0:
        rows, cols = np.array([h // 2]), np.array([w // 2])
    x, z = cols - 0.5 * w + 0.5, rows - 0.5 * h + 0.5
    height = len(history)
    if top_down:
        extent = 0.5 * float(max(w, h)) * 1.05
        return geometry.OrbitCamera.framing(
            np.array([0.0, height - 1.0, 0.0]),
            extent,
            elevation=89.99,
            azimuth=0.0,
            fov_y=20.0,
            fill=0.98,
        )
    lo = np.array([x.min() - 0.5, 0.0, z.min() - 0.5])
    hi = np.array([x.max() + 0.5, float(height), z.max() + 0.5])
    return geometry.OrbitCamera.framing_box(lo, hi, elevation=30.0, azimuth=35.0, fill=0.92)


def draw(
    gpu: Context, fx: Effect, history: list[np.ndarray], size: int, cam: geometry.OrbitCamera
) -> tuple[np.ndarray, DrawStats | None]:
    """One instanced draw of every live cell of the history; (image, stats or None if empty)."""
    cells = instances(history)
    h, w = history[-1].shape
    with (
        gpu.buffer(cells if len(cells) else np.zeros((1, 4), np.int32)) as buf,
        gpu.target((size, size)) as target,
    ):
        fx.bind_block("Cells", buf)
        target.clear((0.05, 0.05, 0.07, 1.0))
        stats = None
        if len(cells):
            uniforms = {"generations": float(len(history)), "board": (w, h)}
            stats = target.draw(
                fx,
                geometry.cube(),
                instances=len(cells),
                camera=cam,
                uniforms=uniforms,
                cull=True,
                stats=True,
            )
        image = target.picture()
        fx.unbind_block("Cells")
    return image, stats


def run(gpu: Context, out: Path, size: int = 512, steps: int = 64, depth: int = 16, variant: str = "packed",
        pattern: str | None = "r-pentomino") -> list[Path]:  # fmt: skip

    out = outdir(out)
    board = board_for(pattern, 64)
    histories = [[board]]
    with life.make(variant, gpu, board) as sim:
        for _ in range(steps):
            sim.step(1)
            histories.append((histories[-1] + [sim.state])[-depth:])
    cam = camera(histories[-1])
    with load(gpu, "life3d.glsl") as fx:
        frames = [draw(gpu, fx, h, size // 2, cam)[0] for h in histories[:: max(1, steps // 24)]]
        image, _stats = draw(gpu, fx, histories[-1], size, cam)
    written = [save_png(image, out / "life3d.png"), save_gif(frames, out / "life3d.gif", fps=10)]
    if video_available():
        written.append(save_video(frames, out / "life3d.mp4", fps=10))
    return written
