"""Image files, written atomically: a failed write never destroys an earlier good file."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from .errors import InputError

IMAGE_SUFFIXES = (".png", ".npy")


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """A temporary path beside `path`, renamed over it only if the block succeeds."""
    final = Path(path)
    if final.parent and not final.parent.exists():
        final.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(
        prefix=f".{final.name}.", suffix=final.suffix or ".tmp", dir=final.parent or "."
    )
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the file the usual mode
        os.replace(tmp, final)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def to_uint8(image: np.ndarray) -> np.ndarray:
    if image.dtype == np.uint8:
        return image
    if np.issubdtype(image.dtype, np.floating):
        return (np.clip(np.nan_to_num(image), 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)
    return np.clip(image, 0, 255).astype(np.uint8)


def save_png(image: np.ndarray, path: str | os.PathLike, *, bits: int = 8) -> Path:
    """(H, W[, C]) top-row-first pixels to PNG; floats are clamped to [0, 1]."""
    from PIL import Image

    arr = np.asarray(image)
    if arr.ndim == 3 and arr.shape[2] == 1:
        arr = arr[:, :, 0]
    if arr.ndim not in (2, 3) or (arr.ndim == 3 and arr.shape[2] not in (2, 3, 4)):
        raise InputError(f"cannot save an array of shape {arr.shape} as PNG", path=str(path))
    if bits == 16:
        if arr.ndim != 2:
            raise InputError("16-bit PNG is written for one-channel images only", path=str(path))
        if np.issubdtype(arr.dtype, np.floating):
            arr = (np.clip(arr, 0, 1) * 65535 + 0.5).astype(np.uint16)
        img = Image.fromarray(arr.astype(np.uint16))
    else:
        arr = to_uint8(arr)
        if arr.ndim == 3 and arr.shape[2] == 2:
            arr = np.concatenate([arr, np.zeros_like(arr[:, :, :1])], axis=2)
        img = Image.fromarray(arr)
    with atomic_path(path) as tmp:
        img.save(tmp, format="PNG")
    return Path(path)


def save_image(image: np.ndarray, path: str | os.PathLike) -> Path:
    """By suffix: .png (8-bit), .npy (the raw array)."""
    suffix = Path(path).suffix.lower()
    if suffix == ".png":
        return save_png(image, path)
    if suffix == ".npy":
        with atomic_path(path) as tmp, open(tmp, "wb") as f:
            np.save(f, image)
        return Path(path)
    raise InputError(
        f"cannot write {suffix or 'files without a suffix'}; use .png or .npy", path=str(path)
    )


def load_image(path: str | os.PathLike) -> np.ndarray:
    from PIL import Image

    try:
        with Image.open(path) as img:
            return np.asarray(
                img.convert("RGBA") if img.mode not in ("RGBA", "RGB", "L", "I;16") else img
            )
    except FileNotFoundError:
        raise InputError("image file not found", path=str(path)) from None
    except OSError as exc:
        raise InputError(f"cannot read image: {exc}", path=str(path)) from None


def contact_sheet(
    panels: list[tuple[np.ndarray, str]],
    columns: int,
    *,
    title: str | None = None,
    pad: int = 6,
    background: tuple[int, int, int] = (24, 24, 28),
) -> np.ndarray:
    """Panels of equal size in a grid, each with its label underneath; RGB uint8."""
    from PIL import Image, ImageDraw, ImageFont

    h, w = panels[0][0].shape[:2]
    font = ImageFont.load_default(size=max(9, min(13, w // 20)))  # the default 10 px drops spaces
    label_h = 18
    title_h = 24 if title else 0
    rows = (len(panels) + columns - 1) // columns
    sheet = Image.new(
        "RGB", (columns * (w + pad) + pad, title_h + rows * (h + label_h + pad) + pad), background
    )
    draw = ImageDraw.Draw(sheet)
    if title:
        draw.text((pad, 5), title, fill=(235, 235, 235), font=font)
    for i, (img, label) in enumerate(panels):
        x = pad + (i % columns) * (w + pad)
        y = title_h + pad + (i // columns) * (h + label_h + pad)
        sheet.paste(Image.fromarray(to_uint8(img)[..., :3]), (x, y))
        while len(label) > 4 and font.getlength(label) > w - 4:
            label = label[:-2].rstrip() + "…"
        draw.text((x + 2, y + h + 2), label, fill=(220, 220, 220), font=font)
    return np.asarray(sheet)


def save_gif(frames: list[np.ndarray], path: str | os.PathLike, fps: float = 20.0) -> Path:
    """An animated GIF (loops forever), written atomically."""
    from PIL import Image

    if not frames:
        raise InputError("no frames to write", path=str(path))
    images = [Image.fromarray(to_uint8(f)[..., :3]) for f in frames]
    with atomic_path(path) as tmp:
        images[0].save(
            tmp,
            format="GIF",
            save_all=True,
            append_images=images[1:],
            duration=int(1000 / fps),
            loop=0,
        )
    return Path(path)


def save_video(frames: list[np.ndarray], path: str | os.PathLike, fps: float = 30.0) -> Path:
    """An H.264 MP4 through imageio's ffmpeg (the imageio-ffmpeg wheel), written atomically."""
    try:
        import imageio.v2 as imageio
    except ImportError:
        raise InputError(
            "MP4 output needs imageio and imageio-ffmpeg: pip install 'glslkit[video]'",
            path=str(path),
        ) from None
    if not frames:
        raise InputError("no frames to write", path=str(path))
    with atomic_path(path) as tmp:
        # yuv420p needs even sides; pad by one pixel where needed
        h, w = frames[0].shape[:2]
        ph, pw = h + (h % 2), w + (w % 2)
        with imageio.get_writer(str(tmp), format="FFMPEG", mode="I", fps=fps, codec="libx264",
                                pixelformat="yuv420p", macro_block_size=1) as writer:  # fmt: skip
            for f in frames:
                rgb = to_uint8(f)[..., :3]
                if (ph, pw) != (h, w):
                    rgb = np.pad(rgb, ((0, ph - h), (0, pw - w), (0, 0)), mode="edge")
                writer.append_data(rgb)
    return Path(path)


def save_animation(frames: list[np.ndarray], path: str | os.PathLike, fps: float = 30.0) -> Path:
    suffix = Path(path).suffix.lower()
    if suffix == ".gif":
        return save_gif(frames, path, fps)
    if suffix == ".mp4":
        return save_video(frames, path, fps)
    raise InputError(
        f"animations are written as .gif or .mp4, not {suffix or 'no suffix'}", path=str(path)
    )


def depth_png(depth: np.ndarray, path: str | os.PathLike) -> Path:
    """Depth normalised to its own range (the far plane, 1.0, left white) as a 16-bit PNG."""
    d = np.asarray(depth, dtype=np.float64)
    near = d[d < 1.0]
    lo, hi = (near.min(), near.max()) if near.size else (0.0, 1.0)
    norm = np.where(d < 1.0, (d - lo) / max(hi - lo, 1e-12), 1.0)
    return save_png(norm.astype(np.float32), path, bits=16)


def video_available() -> bool:
    try:
        import imageio_ffmpeg  # noqa: F401
    except ImportError:
        return False
    return True
