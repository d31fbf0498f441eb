"""The Game of Life on the GPU: a seeded soup or an RLE pattern, final state and an animation."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import life
from ..errors import InputError
from ..gpu import Context
from ..images import Animation, save_png, video_available
from ._common import outdir

TITLE = "Game of Life: any variant (default packed), a soup or an RLE pattern; PNG and GIF"
CHECK = "compare"
MAX_FRAMES = 40
MAX_PICTURE = 8192


def board_for(pattern: str | None, size: int, seed: int = 7, steps: int = 0) -> np.ndarray:
    """A soup of `size` cells a side, or the pattern centred on a board with room to grow for
    `steps` generations (the frame then shows the pattern, not a vast empty board)."""
    if pattern in (None, "soup"):
        return life.soup((size, size), seed=seed)
    cells = life.load_pattern(pattern)
    h, w = cells.shape
    room = max(8, steps // 2 + 8)  # gliders travel a cell every 4 generations
    side = max(32, h + 2 * room, w + 2 * room) if steps else max(size, h + 4, w + 4)
    return life.place(cells, (side, side))


def picture(board: np.ndarray, scale: int) -> np.ndarray:
    img = np.where(
        board[..., None], np.array([240, 220, 120], np.uint8), np.array([20, 24, 32], np.uint8)
    )
    return np.repeat(np.repeat(img, scale, axis=0), scale, axis=1)


def scale_estimate(size: int, cells: int) -> float:
    """Bytes a cell of the board costs in the pictures: 3 (RGB) a pixel, scale^2 pixels a cell."""
    scale = max(1, size // max(cells, 1))
    return 3.0 * scale * scale


def _extent(gpu: Context, variant: str, board: np.ndarray, steps: int) -> tuple[slice, slice]:
    """Rows and columns that every shown frame's live cells fall in, with a margin, square."""
    lo = np.array(board.shape)
    hi = np.zeros(2, int)
    with life.make(variant, gpu, board) as sim:
        done = 0
        for target in frame_steps(steps):
            sim.step(target - done)
            done = target
            live = np.argwhere(sim.state)
            if len(live):
                lo, hi = np.minimum(lo, live.min(axis=0)), np.maximum(hi, live.max(axis=0))
    if (hi < lo).any():
        return slice(None), slice(None)
    side = int(max(hi - lo + 1)) + 8
    centre = (lo + hi) // 2
    start = np.clip(centre - side // 2, 0, np.array(board.shape) - min(side, *board.shape))
    return slice(int(start[0]), int(start[0]) + side), slice(int(start[1]), int(start[1]) + side)


def frame_steps(steps: int, frames: int = MAX_FRAMES) -> list[int]:
    """Generations to show: 0, then evenly spaced up to exactly `steps` (the last is `steps`)."""
    count = min(steps, frames)
    return sorted({0, *(round(steps * k / count) for k in range(1, count + 1))})


def run(gpu: Context, out: Path, size: int = 512, steps: int = 128, variant: str = "packed",
        pattern: str | None = None) -> list[Path]:  # fmt: skip
    if size > MAX_PICTURE:
        raise InputError(
            f"--size {size}: the Life demo's pictures are at most {MAX_PICTURE} pixels a side"
        )
    out = outdir(out)
    cells = max(32, size // 2)
    if pattern not in (None, "soup"):
        cells = board_for(pattern, cells, steps=steps).shape[0]
    life.check_size((cells, cells), 3.0 + MAX_FRAMES * scale_estimate(size, cells), gpu)
    board = board_for(pattern, cells, steps=steps)
    # a pattern is shown cropped to where it lives over the run, so it fills the frame
    window = _extent(gpu, variant, board, steps) if pattern not in (None, "soup") else None
    view = (lambda b: b) if window is None else (lambda b: b[window])
    scale = max(1, size // max(view(board).shape))
    gif = Animation(out / "life.gif", 12)
    mp4 = Animation(out / "life.mp4", 12) if video_available() else None
    try:
        with life.make(variant, gpu, board) as sim:
            done = 0
            for target in frame_steps(steps):
                sim.step(target - done)
                done = target
                frame = picture(view(sim.state), scale)
                for anim in (gif, mp4):
                    if anim is not None:
                        anim.add(frame)
            final = sim.state
        gif.close()
        if mp4 is not None:
            mp4.close()
    except BaseException:
        gif.abort()
        if mp4 is not None:
            mp4.abort()
        raise
    written = [save_png(picture(view(final), scale), out / "life.png"), out / "life.gif"]
    return written + ([out / "life.mp4"] if mp4 is not None else [])
