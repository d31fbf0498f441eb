"""Life patterns: the RLE format (x = .., y = .., rule = B3/S23; b dead, o alive, $ row, ! end)."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from .._files import check_regular, read_bytes
from ..errors import InputError

_HEADER = re.compile(r"^\s*x\s*=\s*(\d+)\s*,\s*y\s*=\s*(\d+)(?:\s*,\s*rule\s*=\s*(\S+))?\s*$", re.I)
_TOKEN = re.compile(r"(\d*)([bo$!.*A-Za-z])")
MAX_CELLS = 1 << 28

PATTERNS = {
    "glider": "x = 3, y = 3\nbob$2bo$3o!",
    "blinker": "x = 3, y = 1\n3o!",
    "block": "x = 2, y = 2\n2o$2o!",
    "r-pentomino": "x = 3, y = 3\nb2o$2o$bo!",
    "pulsar": (
        "x = 13, y = 13\n2b3o3b3o2b2$o4bobo4bo$o4bobo4bo$o4bobo4bo$2b3o3b3o2b2$2b3o3b3o2b$"
        "o4bobo4bo$o4bobo4bo$o4bobo4bo2$2b3o3b3o!"
    ),
    "gosper-glider-gun": (
        "x = 36, y = 9\n24bo$22bobo$12b2o6b2o12b2o$11bo3bo4b2o12b2o$2o8bo5bo3b2o$"
        "2o8bo3bob2o4bobo$10bo5bo7bo$11bo3bo$12b2o!"
    ),
}


def parse_rle(text: str, name: str = "<rle>") -> np.ndarray:
    """An RLE pattern as a (rows, columns) bool array; errors name the line."""
    width = height = None
    body: list[tuple[int, str]] = []
    for lineno, raw in enumerate(re.split(r"\r\n|\r|\n", text), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        if width is None:
            m = _HEADER.match(line)
            if not m:
                raise InputError(
                    "expected the header 'x = WIDTH, y = HEIGHT[, rule = B3/S23]'",
                    path=name,
                    line=lineno,
                )
            width, height = int(m.group(1)), int(m.group(2))
            if width < 1 or height < 1 or width * height > MAX_CELLS:
                raise InputError(
                    f"a {width}x{height} pattern: each side at least 1 and at most "
                    f"{MAX_CELLS:,} cells in all",
                    path=name,
                    line=lineno,
                )
            rule = (m.group(3) or "B3/S23").upper()
            if rule.replace(" ", "") not in ("B3/S23", "23/3"):
                raise InputError(
                    f"rule {rule!r}: only Conway's B3/S23 is simulated", path=name, line=lineno
                )
            continue
        body.append((lineno, line))
    if width is None or height is None:
        raise InputError("no 'x = .., y = ..' header", path=name)
    grid = np.zeros((height, width), dtype=bool)
    x = y = 0
    done = False
    for lineno, line in body:
        pos = 0
        for m in _TOKEN.finditer(line):
            if m.start() != pos and line[pos : m.start()].strip():
                raise InputError(
                    f"unexpected {line[pos : m.start()].strip()!r}", path=name, line=lineno
                )
            pos = m.end()
            if done:
                break
            count = int(m.group(1) or 1)
            tag = m.group(2)
            if tag == "!":
                done = True
            elif tag == "$":
                y += count
                x = 0
            else:
                alive = tag not in "b."
                if x + count > width or y >= height:
                    raise InputError(
                        f"the pattern runs outside its {width}x{height} header at row {y + 1}",
                        path=name,
                        line=lineno,
                    )
                grid[y, x : x + count] = alive
                x += count
        if pos != len(line) and line[pos:].strip() and not done:
            raise InputError(f"unexpected {line[pos:].strip()!r}", path=name, line=lineno)
        if done:
            break
    if not done:
        raise InputError(
            "the pattern has no closing '!'", path=name, line=body[-1][0] if body else None
        )
    return grid


def to_rle(grid: np.ndarray) -> str:
    """A bool array as RLE, for round trips."""
    h, w = grid.shape
    rows = []
    for row in grid:
        runs, prev, n = [], None, 0
        for v in row:
            if v == prev:
                n += 1
            else:
                if prev is not None:
                    runs.append((n, "o" if prev else "b"))
                prev, n = v, 1
        if prev is not None and prev:
            runs.append((n, "o"))
        rows.append("".join(f"{k if k > 1 else ''}{c}" for k, c in runs))
    return f"x = {w}, y = {h}, rule = B3/S23\n" + "$".join(rows) + "!"


def load_pattern(spec: str) -> np.ndarray:
    """A built-in pattern by name, or an .rle file."""
    if spec in PATTERNS:
        return parse_rle(PATTERNS[spec], spec)
    path = Path(spec)
    if path.suffix.lower() == ".rle" or path.exists():
        check_regular(path, "pattern")  # missing, a folder, a device (/dev/zero): said so

        return parse_rle(read_bytes(path, "pattern").decode("utf-8", errors="replace"), spec)
    raise InputError(f"unknown pattern {spec!r}: use one of {', '.join(PATTERNS)}, or an .rle file")


def place(
    pattern: np.ndarray, shape: tuple[int, int], at: tuple[int, int] | None = None
) -> np.ndarray:
    """A board of `shape` (rows, columns) with the pattern at `at` (row, column; default centred)."""
    h, w = shape
    ph, pw = pattern.shape
    if ph > h or pw > w:
        raise InputError(f"a {pw}x{ph} pattern does not fit a {w}x{h} board")
    r, c = at if at is not None else ((h - ph) // 2, (w - pw) // 2)
    board = np.zeros(shape, dtype=bool)
    board[r : r + ph, c : c + pw] = pattern
    return board


def soup(shape: tuple[int, int], seed: int = 0, density: float = 0.35) -> np.ndarray:
    """A random board, each cell alive with probability `density` (in steps of 1/256);
    made a band of rows at a time, so it needs little more memory than the board."""
    rng = np.random.default_rng(seed)
    h, w = (int(shape[0]), int(shape[1]))
    out = np.empty((h, w), dtype=bool)
    level = round(density * 256)
    band = max(1, (1 << 24) // max(w, 1))
    for y in range(0, h, band):
        out[y : y + band] = rng.integers(0, 256, size=(min(band, h - y), w), dtype=np.uint8) < level
    return out
