"""The Game of Life on the GPU: a seeded soup or an RLE pattern, final state and an animation."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import life
from ..gpu import Context
from ..images import save_gif, save_png, save_video, video_available
from ._common import outdir

TITLE = "Game of Life: any variant (default packed), a soup or an RLE pattern; PNG and GIF"
CHECK = "compare"


def board_for(pattern: str | None, size: int, seed: int = 7) -> np.ndarray:
    if pattern in (None, "soup"):
        return life.soup((size, size), seed=seed)
    return life.place(life.load_pattern(pattern), (size, size))


def picture(board: np.ndarray, scale: int) -> np.ndarray:
    img = np.where(
        board[..., None], np.array([240, 220, 120], np.uint8), np.array([20, 24, 32], np.uint8)
    )
    return np.repeat(np.repeat(img, scale, axis=0), scale, axis=1)


def run(gpu: Context, out: Path, size: int = 512, steps: int = 128, variant: str = "packed",
        pattern: str | None = None) -> list[Path]:  # fmt: skip
    out = outdir(out)
    cells = max(32, size // 2)
    board = board_for(pattern, cells)
    scale = max(1, size // cells)
    frames = []
    every = max(1, steps // 32)
    with life.make(variant, gpu, board) as sim:
        frames.append(picture(sim.state, scale))
        for _ in range(steps // every):
            sim.step(every)
            frames.append(picture(sim.state, scale))
        final = sim.state
    written = [
        save_png(picture(final, scale), out / "life.png"),
        save_gif(frames, out / "life.gif", fps=12),
    ]
    if video_available():
        written.append(save_video(frames, out / "life.mp4", fps=12))
    return written
