"""Shader testing helpers: compare an image with a reviewed golden PNG, with a tolerance.

On a mismatch the actual image, the golden and a magnified difference are written next to
each other, and the message gives the worst pixel and the fraction of pixels that differ.
Set GLSLKIT_BLESS=1 (or pass --glslkit-bless to pytest) to (re)write the goldens.
"""

from __future__ import annotations

import contextlib
import json
import os
import sys
from pathlib import Path

import numpy as np

from ..images import atomic_path, load_image, save_png, to_uint8

BLESS_ENV = "GLSLKIT_BLESS"


class ImageMismatch(AssertionError):
    """assert_image_close's failure: how the picture differs from its golden (or that there is no
    golden), and where the pictures to review were written."""


def _sidecar(golden: Path) -> Path:
    return golden.with_suffix(".json")


def assert_image_close(
    actual: np.ndarray,
    golden_path: str | os.PathLike,
    *,
    max_channel_diff: int = 4,
    max_bad_fraction: float = 0.01,
    renderer: str | None = None,
    output_dir: str | os.PathLike | None = None,
    context: object | None = None,
) -> None:
    """`actual` (H, W, C) matches the golden within the tolerance, or an ImageMismatch says how.

    Pass the `gl` fixture as `context` (or a `renderer` string) so that blessing records the
    renderer and driver version, and a comparison on another renderer says so and loosens.
    Blessing, like a pass, removes the failure pictures an earlier run left for this golden.
    A relative `golden_path` is relative to the folder of the file that calls this (the test
    file), not to where pytest was started, so `"golden/x.png"` works from any folder.
    """
    __tracebackhide__ = True  # a failure is reported at the test's call, not in here
    golden = Path(golden_path)
    if not golden.is_absolute():
        caller = Path(sys._getframe(1).f_code.co_filename)
        if caller.is_file():
            golden = caller.resolve().parent / golden
    version = None
    if context is not None:
        renderer = context.caps.renderer  # type: ignore[attr-defined]
        version = context.caps.version_string  # type: ignore[attr-defined]
    actual = to_uint8(np.asarray(actual))[..., :3]
    where = Path(output_dir) if output_dir else golden.parent / "_failures"
    stem = golden.stem
    if os.environ.get(BLESS_ENV):
        save_png(actual, golden)  # each written to a temporary file and renamed: parallel
        with atomic_path(_sidecar(golden)) as tmp:  # test workers never see half a file
            tmp.write_text(json.dumps({"renderer": renderer, "version": version}, indent=1) + "\n")
        _clean(where, stem)
        return
    if not golden.exists():
        where.mkdir(parents=True, exist_ok=True)
        save_png(actual, where / f"{stem}.actual.png")
        raise ImageMismatch(
            f"no golden image {golden_path}; the picture to review is {where / (stem + '.actual.png')}. "
            f"If it is right, create the golden with {BLESS_ENV}=1 pytest ... (or pytest --glslkit-bless)"
        )
    meta = json.loads(_sidecar(golden).read_text()) if _sidecar(golden).exists() else {}
    tol_diff, tol_frac = max_channel_diff, max_bad_fraction
    if renderer and meta.get("renderer") and meta["renderer"] != renderer:
        # Another rasterizer: edges and rounding move; the picture must still agree broadly.
        tol_diff, tol_frac = max(max_channel_diff, 48), max(max_bad_fraction, 0.08)
        other = f" (golden from {meta['renderer']}, compared on {renderer}: looser tolerance)"
    else:
        other = ""
    expected = np.asarray(load_image(golden))[..., :3]
    if expected.shape != actual.shape:
        raise ImageMismatch(f"{golden.name}: shape {actual.shape} vs golden {expected.shape}")
    diff = np.abs(actual.astype(np.int16) - expected.astype(np.int16)).max(axis=-1)
    bad = diff > tol_diff
    fraction = float(bad.mean())
    if fraction <= tol_frac:
        _clean(where, stem)
        return
    where.mkdir(parents=True, exist_ok=True)

    save_png(actual, where / f"{stem}.actual.png")
    save_png(expected, where / f"{stem}.golden.png")
    save_png(np.clip(diff * 8, 0, 255).astype(np.uint8), where / f"{stem}.diff.png")
    y, x = np.unravel_index(int(diff.argmax()), diff.shape)
    raise ImageMismatch(
        f"{golden.name}: {fraction:.2%} of pixels differ by more than {tol_diff} "
        f"(allowed {tol_frac:.2%}){other}; worst {int(diff.max())} at x={x}, y={y}. "
        f"Wrote {stem}.actual.png, .golden.png and .diff.png to {where}"
    )


def _clean(where: Path, stem: str) -> None:
    """A test that passes again leaves no stale failure pictures (nor an empty _failures/)."""
    for suffix in (".actual.png", ".golden.png", ".diff.png"):
        (where / f"{stem}{suffix}").unlink(missing_ok=True)
    with contextlib.suppress(OSError):
        where.rmdir()  # only if empty
