"""Image files, written atomically: a failed write never destroys an earlier good file.

Every output is written to a hidden temporary file beside it and renamed over it only when
it is complete (a symlinked output is written through: the link stays, its target is
replaced; an existing file keeps its permissions). `Outputs` does the same for several files
at once: each is checked before any GL work, all are written, then all are renamed.
"""

from __future__ import annotations

import contextlib
import errno
import functools
import io
import os
import stat
import tempfile
import warnings
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

from ._files import read_bytes
from ._status import COMMITTED, COMMITTING, status
from .errors import GlslkitWarning, InputError, MissingDependency, UsageError

TEMP_TAG = ".glslkit-"

__all__ = [
    "Animation",
    "Outputs",
    "atomic_path",
    "check_writable",
    "contact_sheet",
    "display",
    "flip_rows",
    "heatmap",
    "load_array",
    "load_image",
    "notebook_png",
    "opaque",
    "picture",
    "png_bytes",
    "remove_orphans",
    "save_animation",
    "save_gif",
    "save_image",
    "save_png",
    "save_video",
    "to_uint8",
    "video_available",
    "where",
    "write_depth_png",
    "write_image",
    "write_png",
]


def _final(path: str | os.PathLike) -> Path:
    """Where bytes for `path` really go: through symlinks, to the file they name."""
    p = Path(path)
    if p.is_symlink():
        return Path(os.path.realpath(p))
    return p


def _why(exc: OSError) -> str:
    if exc.errno == errno.ENOSPC:
        return "the disk is full"
    if exc.errno == errno.EROFS:
        return "the filesystem is read-only"
    if exc.errno in (errno.EACCES, errno.EPERM):
        return "permission denied"
    if exc.errno == errno.EISDIR:
        return "is a folder"
    return exc.strerror or str(exc)


def check_writable(path: str | os.PathLike, suffixes: tuple[str, ...] | None = None,
                   what: str = "output") -> Path:  # fmt: skip
    """Refuse an output path before any work: wrong suffix, a folder, an unwritable place."""
    p = Path(path)
    if suffixes is not None and p.suffix.lower() not in suffixes:
        raise UsageError(f"{path}: cannot write {p.suffix or 'a file without a suffix'} for the {what}; "
                         f"use {' or '.join(suffixes)}")  # fmt: skip
    final = _final(p)
    if final.is_dir():
        raise UsageError(f"{path}: is a folder; give a file name for the {what}")
    parent = final.parent if str(final.parent) else Path(".")
    probe = parent
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    if not probe.is_dir():
        raise InputError(f"cannot write the {what}: {probe} is not a folder", path=str(path))
    if not os.access(probe, os.W_OK | os.X_OK):
        raise InputError(f"cannot write the {what}: {probe} is not writable", path=str(path))
    try:  # access() passes root on a read-only or kernel file system (/sys, /proc): try it
        fd, tmp = tempfile.mkstemp(prefix=f".{final.name}{TEMP_TAG}{os.getpid()}.", dir=probe)
        os.close(fd)
        os.unlink(tmp)
    except OSError as exc:
        raise InputError(f"cannot create a file in {probe} for the {what}: {exc.strerror or exc}",
                         path=str(path)) from None  # fmt: skip
    if final.exists() and not stat.S_ISREG(final.stat().st_mode):
        raise InputError(
            "is not a regular file (a device or FIFO); glslkit writes files", path=str(path)
        )
    return final


def _temp_beside(final: Path) -> Path:
    try:
        final.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{final.name}{TEMP_TAG}{os.getpid()}.",
                                   suffix=final.suffix or ".tmp", dir=final.parent)  # fmt: skip
    except OSError as exc:
        raise InputError(f"cannot write: {_why(exc)}", path=str(final)) from None
    os.close(fd)
    return Path(tmp)


def _commit(tmp: Path, final: Path) -> None:
    try:
        mode = stat.S_IMODE(final.stat().st_mode) if final.exists() else 0o666 & ~_umask()
        os.chmod(tmp, mode)
        os.replace(tmp, final)
    except OSError as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise InputError(f"cannot write: {_why(exc)}", path=str(final)) from None


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """A temporary path beside `path`, renamed over it only if the block succeeds."""
    final = _final(path)
    if final.is_dir():
        raise InputError("is a folder, not a file name", path=str(path))
    tmp = _temp_beside(final)
    try:
        try:
            yield tmp
        except OSError as exc:
            raise InputError(f"cannot write: {_why(exc)}", path=str(path)) from None
        _commit(tmp, final)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


class Outputs:
    """Several output files that appear together or not at all.

    check() each path before any GL work; write() each into a temporary file; commit() renames
    them all. If anything fails before commit, every temporary file is removed and no earlier
    file is touched.
    """

    def __init__(self, inputs: Iterable[str | os.PathLike] = ()) -> None:
        self.pending: list[tuple[Path, Path, str]] = []  # (tmp, final, as given)
        self.checked: dict[str, tuple[Path, str]] = {}
        self.inputs: dict[str, str] = {}
        self.guard(inputs)

    def guard(self, inputs: Iterable[str | os.PathLike]) -> None:
        """Files the command reads: an output that is one of them is refused (UsageError)."""
        for p in inputs:
            self.inputs.setdefault(where(p), str(p))

    def check(self, path: str | os.PathLike, suffixes: tuple[str, ...] | None = None,
              what: str = "output") -> Path:  # fmt: skip
        """Refuse an output before any work: wrong suffix, unwritable, the same file as another
        output (compared through '..' and links) or as one of the inputs (UsageError)."""
        final = check_writable(path, suffixes, what)
        key = where(final)
        if key in self.checked:
            other, other_what = self.checked[key]
            raise UsageError(f"{path}: the {what} and the {other_what} ({other}) are the same file; "
                             "give each output its own name")  # fmt: skip
        if key in self.inputs:
            raise UsageError(f"{path}: the {what} would overwrite {self.inputs[key]}, which this "
                             "command reads; write it elsewhere")  # fmt: skip
        self.checked[key] = (final, what)
        return final

    def write(self, path: str | os.PathLike, writer: Callable[[Path], object]) -> None:
        """Call `writer(tmp)` on a new temporary file beside `path`, which commit() renames over
        it. InputError when the temporary file cannot be made or written."""
        final = _final(path)
        tmp = _temp_beside(final)
        self.pending.append((tmp, final, str(path)))
        try:
            writer(tmp)
        except OSError as exc:
            raise InputError(f"cannot write: {_why(exc)}", path=str(path)) from None

    def save(self, path: str | os.PathLike[str], image: np.ndarray, *, bits: int = 8,
             picture: bool = True) -> None:  # fmt: skip
        """write() an array by the path's suffix: .png (8-bit, or 16-bit grey with bits=16;
        floats clamped to 0..1), .npy (the raw values). `image` is a picture, top row first,
        unless `picture` is False (buffer data, saved as it is): a .npy of a picture is written
        in GL order (row 0 is y = 0), as every .npy glslkit reads and writes."""
        suffix = Path(path).suffix.lower()
        if picture and suffix == ".npy" and np.ndim(image) >= 2:
            image = flip_rows(image, axis=1 if np.ndim(image) == 4 else 0)
        if suffix == ".png":
            self.write(path, functools.partial(_png_into, image, bits))
        else:
            self.write(path, functools.partial(_image_into, image, suffix))

    def commit(self) -> list[str]:
        """Rename every file written over its path, in order; the paths as given. InputError when
        a rename fails (that temporary file is removed)."""
        done = []
        if self.pending:  # a supervising parent (worker.isolate) waits for renames it sees begin
            status(COMMITTING)
        for tmp, final, shown in self.pending:
            _commit(tmp, final)
            done.append(shown)
        if self.pending:
            status(COMMITTED)
        self.pending.clear()
        return done

    def abort(self) -> None:
        """Remove every temporary file written since the last commit; no file at a final path
        changes."""
        for tmp, _, _ in self.pending:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
        self.pending.clear()

    def __enter__(self) -> Outputs:
        return self

    def __exit__(self, exc_type: object, *exc: object) -> None:
        if exc_type is None:
            self.commit()
        else:
            self.abort()


def where(path: str | os.PathLike) -> str:
    """A file's identity for comparing paths: its folder through links and '..', and its
    name (the file need not exist; a link to a file is that file)."""
    p = Path(path)
    if p.is_symlink() or p.exists():
        return os.path.realpath(p)
    return os.path.join(os.path.realpath(p.parent if str(p.parent) else "."), p.name)


def remove_orphans(paths: list[str | os.PathLike], pid: int) -> None:
    """Delete the temporary files a killed worker `pid` left beside these outputs."""
    for p in paths:
        final = _final(p)
        with contextlib.suppress(OSError):
            for leftover in final.parent.glob(f".{final.name}{TEMP_TAG}{pid}.*"):
                leftover.unlink()


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def flip_rows(data: np.ndarray, axis: int = 0) -> np.ndarray:
    """The rows of `data` reversed along `axis` (0 for (H, W[, C]), 1 for (layers, H, W[, C])),
    as a new contiguous array: the one conversion between GL order (row 0 is y = 0, the bottom,
    as texelFetch and gl_FragCoord count: what gpu reads and writes and .npy files hold) and
    pictures (row 0 is the top, as image files, screens and `Frame.images` hold). Its own
    inverse."""
    return np.ascontiguousarray(np.flip(np.asarray(data), axis=axis))


def to_uint8(image: np.ndarray) -> np.ndarray:
    """The image as uint8: uint8 kept as it is, floats clamped to 0..1 and scaled to 0..255
    (rounded; NaN as 0), other integers clipped to 0..255."""
    if image.dtype == np.uint8:
        return image
    if np.issubdtype(image.dtype, np.floating):
        return (np.clip(np.nan_to_num(image), 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)
    return np.clip(image, 0, 255).astype(np.uint8)


def picture(data: np.ndarray) -> np.ndarray:
    """Any output as a picture: 8-bit kept, floats clamped to 0..1, one channel as grey RGB."""
    a = np.asarray(data)
    if a.dtype == np.uint8:
        return a if a.shape[-1] != 1 else np.repeat(a, 3, -1)
    a = np.clip(np.nan_to_num(a.astype(np.float32)), 0, 1)
    return np.repeat(a, 3, -1) if a.shape[-1] == 1 else a[..., :4]


def display(data: np.ndarray, name: str = "") -> tuple[np.ndarray, str]:
    """Any output as a person should see it, with the mapping said: (RGB float 0..1 picture,
    how its values were mapped). 8-bit colour is shown as it is. A depth buffer (`name` ends
    in 'depth') is stretched over the depths of what was drawn, near black and far white,
    the cleared background (1.0) white. A normal buffer ('normal' in the name) shows n * 0.5 +
    0.5. Every other float or integer output is stretched from the min to the max of its
    finite values (one channel as grey, two as red-green), NaN and inf in magenta. The raw
    values are for .npy files; this is only for looking."""
    a = np.asarray(data)
    if a.ndim == 2:
        a = a[..., None]
    if a.dtype == np.uint8:
        rgb = picture(a)[..., :3].astype(np.float32) / 255.0
        return rgb, "8-bit"
    v = a.astype(np.float64)
    bad = ~np.isfinite(v[..., : min(3, v.shape[-1])]).all(axis=-1)
    lname = name.lower()
    if lname.endswith("depth"):
        d = v[..., 0]
        drawn = np.isfinite(d) & (d < 1.0)
        lo, hi = (float(d[drawn].min()), float(d[drawn].max())) if drawn.any() else (0.0, 1.0)
        g = np.where(drawn, (d - lo) / max(hi - lo, 1e-12), 1.0)
        rgb = np.repeat(np.clip(g, 0, 1)[..., None], 3, -1)
        how = (f"depth {lo:.6g}..{hi:.6g} as black..white (background 1.0 white)" if drawn.any()
               else "depth: nothing drawn (all 1.0)")  # fmt: skip
    elif "normal" in lname and v.shape[-1] >= 3 and np.nanmin(v[..., :3]) < 0:  # signed: -1..1
        rgb = np.clip(np.nan_to_num(v[..., :3]) * 0.5 + 0.5, 0, 1)
        if v.shape[-1] == 4:  # alpha 0: nothing drawn there
            rgb[v[..., 3] == 0] = 0.0
        how = "n * 0.5 + 0.5"
    else:
        c = v[..., : min(3, v.shape[-1])]
        finite = c[np.isfinite(c)]
        lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
        if hi > lo:
            g = (np.nan_to_num(c, nan=lo, posinf=hi, neginf=lo) - lo) / (hi - lo)
        else:  # one value everywhere: shown as itself (clamped to 0..1), not as black
            g = np.nan_to_num(c, nan=lo)
        g = np.clip(g, 0, 1)
        if g.shape[-1] == 1:
            rgb = np.repeat(g, 3, -1)
        elif g.shape[-1] == 2:
            rgb = np.concatenate([g, np.zeros_like(g[..., :1])], -1)
        else:
            rgb = g
        how = f"values {lo:.4g}..{hi:.4g} as 0..1" if hi > lo else f"every value {lo:.6g}"
    rgb = rgb.astype(np.float32)
    if bad.any():
        rgb[bad] = (1.0, 0.0, 1.0)
        how += f"; {int(bad.sum())} NaN/inf pixels magenta"
    return rgb, how


def png_bytes(image: np.ndarray, *, fast: bool = False) -> bytes:
    """A picture (top row first; 8-bit, or floats clamped to 0..1) as PNG file bytes: what a
    notebook shows for `_repr_png_` and the live page serves. `fast` compresses less."""
    import io

    buf = io.BytesIO()
    _png_image(image, 8, "<memory>").save(buf, "PNG", compress_level=1 if fast else 6)
    return buf.getvalue()


def notebook_png(data: np.ndarray, name: str = "") -> bytes:
    """What a notebook shows for an output (display()'s picture, opaque) as PNG bytes."""
    rgb, _ = display(data, name)
    return png_bytes(rgb)


def opaque(image: np.ndarray) -> np.ndarray:
    """The picture as a screen shows it: alpha set to full (RGB kept)."""
    arr = np.asarray(image)
    if arr.ndim == 3 and arr.shape[2] == 4:
        arr = arr.copy()
        arr[..., 3] = (
            255
            if arr.dtype == np.uint8
            else (1.0 if np.issubdtype(arr.dtype, np.floating) else np.iinfo(arr.dtype).max)
        )
    return arr


def _png_image(image: np.ndarray, bits: int, path: str | os.PathLike):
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
            arr = (np.clip(np.nan_to_num(arr), 0, 1) * 65535 + 0.5).astype(np.uint16)
        return Image.fromarray(arr.astype(np.uint16))
    arr = to_uint8(arr)
    if arr.ndim == 3 and arr.shape[2] == 2:
        arr = np.concatenate([arr, np.zeros_like(arr[:, :, :1])], axis=2)
    return Image.fromarray(arr)


def write_png(image: np.ndarray, tmp: Path, *, bits: int = 8) -> None:
    """(H, W[, C]) pixels, top row first, as PNG into the already chosen file `tmp` (no rename:
    save_png and Outputs do that); floats clamped to 0..1, bits=16 for one-channel 16-bit grey.
    InputError for a shape PNG cannot hold."""
    _png_image(image, bits, tmp).save(tmp, format="PNG")


def save_png(image: np.ndarray, path: str | os.PathLike, *, bits: int = 8) -> Path:
    """(H, W[, C]) top-row-first pixels to PNG; floats are clamped to [0, 1]."""
    img = _png_image(image, bits, path)
    with atomic_path(path) as tmp:
        img.save(tmp, format="PNG")
    return Path(path)


def _png_into(image: np.ndarray, bits: int, tmp: Path) -> None:
    write_png(image, tmp, bits=bits)


def _image_into(image: np.ndarray, suffix: str, tmp: Path) -> None:
    write_image(image, tmp, suffix)


def write_image(image: np.ndarray, tmp: Path, suffix: str) -> None:
    """By suffix: .png (8-bit), .npy (the raw array), into an already chosen file."""
    if suffix == ".png":
        write_png(image, tmp)
    elif suffix == ".npy":
        with open(tmp, "wb") as f:
            np.save(f, image)
    else:
        raise InputError(
            f"cannot write {suffix or 'files without a suffix'}; use .png or .npy", path=str(tmp)
        )


def save_image(image: np.ndarray, path: str | os.PathLike) -> Path:
    """By suffix: .png (8-bit), .npy (the raw array)."""
    suffix = Path(path).suffix.lower()
    if suffix not in (".png", ".npy"):
        raise InputError(
            f"cannot write {suffix or 'files without a suffix'}; use .png or .npy", path=str(path)
        )
    with atomic_path(path) as tmp:
        write_image(image, tmp, suffix)
    return Path(path)


def load_image(path: str | os.PathLike, *, max_side: int = 16384) -> np.ndarray:
    """An image file as (H, W[, C]) uint8 (or uint16 for 16-bit grey), top row first."""

    from PIL import Image

    data = read_bytes(path, "image")
    try:
        with Image.open(io.BytesIO(data)) as img:
            w, h = img.size
            if max(w, h) > max_side:
                raise InputError(
                    f"is {w}x{h}; textures here are at most {max_side} a side", path=str(path)
                )
            Image.MAX_IMAGE_PIXELS = max(Image.MAX_IMAGE_PIXELS or 0, max_side * max_side)
            return np.asarray(
                img.convert("RGBA") if img.mode not in ("RGBA", "RGB", "L", "I;16") else img
            )
    except InputError:
        raise
    except (
        Exception
    ) as exc:  # PIL raises OSError, ValueError, DecompressionBombError, SyntaxError...
        why = str(exc)
        if "cannot identify image file" in why:
            why = "not an image file glslkit can read (PNG, JPEG, BMP, TGA, TIFF, WebP ...; or a .npy array)"
        raise InputError(f"cannot read image: {why}", path=str(path)) from None


def load_array(path: str | os.PathLike, *, structured: bool = False) -> np.ndarray:
    """A .npy file (no pickles), size-limited, of numbers (or, with `structured`, of records
    whose fields are all numbers: struct uniforms and struct arrays)."""

    data = read_bytes(path, "array")
    try:
        arr = np.load(io.BytesIO(data), allow_pickle=False)
    except Exception as exc:
        raise InputError(f"cannot read a .npy array: {exc}", path=str(path)) from None
    if not isinstance(arr, np.ndarray):
        raise InputError("holds no numeric array", path=str(path))
    if structured and arr.dtype.names:
        bad = _non_numeric(arr.dtype)
        if bad:
            raise InputError(f"field {bad!r} holds neither numbers nor records of numbers",
                             path=str(path))  # fmt: skip
        return arr
    if arr.dtype.kind not in "biuf":
        raise InputError("holds no numeric array" + (" (a structured array is for a struct uniform)"
                         if arr.dtype.names else ""), path=str(path))  # fmt: skip
    return arr


def _non_numeric(dtype: np.dtype, prefix: str = "") -> str | None:
    """The first field (dotted path) of a structured dtype that is neither numbers nor records
    of numbers (nested structs are records within records), else None."""
    for name in dtype.names or ():
        base = dtype[name].base
        if base.names:
            bad = _non_numeric(base, f"{prefix}{name}.")
            if bad:
                return bad
        elif base.kind not in "biuf":
            return f"{prefix}{name}"
    return None


def contact_sheet(
    panels: list[tuple[np.ndarray, str]],
    columns: int,
    *,
    title: str | None = None,
    pad: int = 6,
    background: tuple[int, int, int] = (24, 24, 28),
    font_size: int | None = None,
) -> np.ndarray:
    """Panels of equal size in a grid, each with its label underneath (wrapped, never cut); RGB."""
    from PIL import Image, ImageDraw, ImageFont

    h, w = panels[0][0].shape[:2]
    size = font_size or max(11, min(15, w // 18))
    font = ImageFont.load_default(size=size)
    wrapped = [_wrap(label, font, w - 4) for _, label in panels]
    line_h = size + 4
    label_h = max(1, max(len(lines) for lines in wrapped)) * line_h + 4
    title_lines = _wrap(title, font, columns * (w + pad) - pad) if title else []
    title_h = len(title_lines) * line_h + 6 if title else 0
    rows = (len(panels) + columns - 1) // columns
    sheet = Image.new(
        "RGB", (columns * (w + pad) + pad, title_h + rows * (h + label_h + pad) + pad), background
    )
    draw = ImageDraw.Draw(sheet)
    for i, line in enumerate(title_lines):
        draw.text((pad, 5 + i * line_h), line, fill=(235, 235, 235), font=font)
    for i, (img, _label) in enumerate(panels):
        x = pad + (i % columns) * (w + pad)
        y = title_h + pad + (i // columns) * (h + label_h + pad)
        sheet.paste(Image.fromarray(to_uint8(opaque(img))[..., :3]), (x, y))
        for k, line in enumerate(wrapped[i]):
            draw.text((x + 2, y + h + 2 + k * line_h), line, fill=(220, 220, 220), font=font)
    return np.asarray(sheet)


def _wrap(text: str, font: object, width: int) -> list[str]:
    if len(text) > 200:  # a label is read at a glance; PIL refuses a megabyte of it
        text = text[:197] + "..."
    words = text.split()
    lines: list[str] = []
    cur = ""
    for word in words:
        trial = f"{cur} {word}".strip()
        if font.getlength(trial) <= width or not cur:  # type: ignore[attr-defined]
            cur = trial
        else:
            lines.append(cur)
            cur = word
    if cur:
        lines.append(cur)
    return lines or [""]


class Animation:
    """Frames streamed to a GIF or an MP4 as they come (memory stays at one frame for MP4),
    written to a temporary file and renamed on close()."""

    def __init__(self, path: str | os.PathLike, fps: float = 30.0, outputs: Outputs | None = None):
        self.path = Path(path)
        self.suffix = self.path.suffix.lower()
        if self.suffix not in (".gif", ".mp4"):
            raise InputError(
                f"animations are written as .gif or .mp4, not {self.suffix or 'no suffix'}",
                path=str(path),
            )
        if not (0.1 <= fps <= 1000):
            raise InputError(f"{fps:g} frames per second: use 0.1..1000", path=str(path))
        self.fps = fps
        if self.suffix == ".gif" and fps > 50:
            warnings.warn(f"{path}: a GIF holds at most 50 frames a second (delays in hundredths, "
                          f"players slow shorter ones down): {fps:g} fps plays at "
                          f"{1000 / self.gif_delay_ms():g}; write .mp4 for more", GlslkitWarning, stacklevel=2)  # fmt: skip
        self.count = 0
        self._gif: list = []
        self._writer: Any = None
        self._outputs = outputs or Outputs()
        self._own_outputs = outputs is None
        self._tmp: Path | None = None
        if self.suffix == ".mp4":
            try:
                import imageio.v2  # noqa: F401
                import imageio_ffmpeg  # noqa: F401
            except ImportError:
                raise MissingDependency(
                    "MP4 output needs imageio and imageio-ffmpeg: pip install 'glslkit[video]'",
                    path=str(path),
                ) from None

    def add(self, frame: np.ndarray) -> None:
        """Append one frame: (H, W, 3 or 4) pixels, top row first, uint8 or float 0..1 (alpha
        dropped). A GIF keeps its frames (256 colours) until close(); an MP4 streams each to
        ffmpeg, padded by an edge pixel to even sides."""
        from PIL import Image

        rgb = to_uint8(opaque(frame))[..., :3]
        self.count += 1
        if self.suffix == ".gif":
            self._gif.append(
                Image.fromarray(rgb).quantize(colors=256, method=Image.Quantize.MEDIANCUT)
            )
            return
        if self._writer is None:
            import imageio.v2 as imageio

            self._outputs.write(self.path, self._open)
            assert self._tmp is not None
            self._writer = imageio.get_writer(str(self._tmp), format="FFMPEG", mode="I", fps=self.fps,
                                              codec="libx264", pixelformat="yuv420p", macro_block_size=1)  # fmt: skip
            self._shape = rgb.shape
        h, w = self._shape[:2]
        ph, pw = h + (h % 2), w + (w % 2)  # yuv420p needs even sides; pad by one pixel
        if (ph, pw) != (h, w):
            rgb = np.pad(rgb, ((0, ph - h), (0, pw - w), (0, 0)), mode="edge")
        try:
            self._writer.append_data(rgb)
        except (OSError, RuntimeError) as exc:  # ffmpeg gone: the disk full, killed
            raise InputError(f"cannot write the video: {_why(exc) if isinstance(exc, OSError) else exc}",
                             path=str(self.path)) from None  # fmt: skip

    def _open(self, tmp: Path) -> None:
        self._tmp = tmp

    def gif_delay_ms(self) -> int:
        """A GIF frame's delay: 1/fps to the nearest hundredth of a second (what GIF stores),
        at least 20 ms: players show shorter delays (0 or 1 hundredth) slowly, at 10 fps."""
        return max(20, int(100 / self.fps + 0.5) * 10)  # half up: 40 fps is 30 ms, not 20

    def close(self) -> None:
        """Finish the file (committed now if this animation owns its Outputs)."""
        if self.count == 0:
            raise InputError("no frames to write", path=str(self.path))
        if self.suffix == ".gif":
            first, rest = self._gif[0], self._gif[1:]

            def write(tmp: Path) -> None:
                first.save(tmp, format="GIF", save_all=True, append_images=rest,
                           duration=self.gif_delay_ms(), loop=0)  # fmt: skip

            self._outputs.write(self.path, write)
            self._gif = []
        elif self._writer is not None:
            writer, self._writer = self._writer, None
            try:
                writer.close()
            except (OSError, RuntimeError) as exc:
                raise InputError(f"cannot write the video: {_why(exc) if isinstance(exc, OSError) else exc}",
                                 path=str(self.path)) from None  # fmt: skip
            assert self._tmp is not None
            if not _mp4_complete(self._tmp):  # ffmpeg says nothing when it cannot finish
                raise InputError("cannot write the video: the encoder could not finish the file "
                                 "(is the disk full?)", path=str(self.path))  # fmt: skip
        if self._own_outputs:
            self._outputs.commit()

    def abort(self) -> None:
        """Give up the file: the encoder closed and the temporary files of its Outputs removed;
        no earlier file is touched."""
        if self._writer is not None:
            with contextlib.suppress(Exception):
                self._writer.close()
            self._writer = None
        self._outputs.abort()


def _mp4_complete(path: Path) -> bool:
    """Whether an MP4 file holds its 'moov' box (the index a player needs; ffmpeg writes it
    last): its top-level boxes walked, each 'size type' header read."""
    try:
        with open(path, "rb") as f:
            size_total = os.fstat(f.fileno()).st_size
            at = 0
            while at + 8 <= size_total:
                f.seek(at)
                head = f.read(16)
                size, kind = int.from_bytes(head[:4], "big"), head[4:8]
                if size == 1 and len(head) >= 16:
                    size = int.from_bytes(head[8:16], "big")
                if kind == b"moov":
                    return at + size <= size_total
                if size < 8:
                    return False
                at += size
    except OSError:
        return False
    return False


def save_gif(frames: list[np.ndarray], path: str | os.PathLike, fps: float = 20.0) -> Path:
    """An animated GIF (loops forever), written atomically."""
    return save_animation(frames, path, fps)


def save_video(frames: list[np.ndarray], path: str | os.PathLike, fps: float = 30.0) -> Path:
    """An H.264 MP4 through imageio's ffmpeg (the imageio-ffmpeg wheel), written atomically."""
    return save_animation(frames, path, fps)


def save_animation(frames, path: str | os.PathLike, fps: float = 30.0) -> Path:
    """Frames (a list or any iterable) to .gif or .mp4."""
    anim = Animation(path, fps)
    try:
        for f in frames:
            anim.add(f)
        anim.close()
    except BaseException:
        anim.abort()
        raise
    return Path(path)


def write_depth_png(depth: np.ndarray, tmp: Path) -> None:
    """A depth buffer (H, W[, 1]) in 0..1 as a 16-bit grey PNG into the already chosen file
    `tmp`: the depths drawn (< 1.0) stretched from black (nearest) to white, the cleared
    background (1.0) white; drawn depths all one value are shown as that value (a flat
    surface is not black). Rows as given: pass a picture, top row first."""
    d = np.asarray(depth, dtype=np.float64)
    near = d[d < 1.0]
    lo, hi = (near.min(), near.max()) if near.size else (0.0, 1.0)
    norm = np.where(d < 1.0, (d - lo) / (hi - lo) if hi > lo else d, 1.0)
    write_png(norm.astype(np.float32), tmp, bits=16)


def video_available() -> bool:
    """Whether imageio and imageio-ffmpeg are installed, which MP4 output needs."""
    try:
        import imageio.v2  # noqa: F401
        import imageio_ffmpeg  # noqa: F401
    except ImportError:
        return False
    return True


_HEAT = np.array([[0, 0, 0], [40, 40, 150], [30, 140, 200], [60, 190, 90], [230, 220, 60],
                  [240, 130, 40], [220, 40, 40], [255, 255, 255]], np.float64)  # fmt: skip


def heatmap(counts: np.ndarray, *, title: str = "fragments per pixel") -> np.ndarray:
    """Integer counts per pixel as a picture with its scale: 0 black, then blue to red to white
    at the maximum; a legend of swatches with their counts underneath. RGB uint8."""
    from PIL import Image, ImageDraw, ImageFont

    c = np.asarray(counts)
    top = max(1, int(c.max()))
    t = np.clip(c / top, 0, 1) * (len(_HEAT) - 2) + 1  # 1..len-1 for counts 1..top
    t = np.where(c == 0, 0, t)
    lo = np.floor(t).astype(int)
    hi = np.minimum(lo + 1, len(_HEAT) - 1)
    f = (t - lo)[..., None]
    rgb = (_HEAT[lo] * (1 - f) + _HEAT[hi] * f).astype(np.uint8)
    h, w = c.shape
    legend_h = 40
    font = ImageFont.load_default(size=12)
    covered = c[c > 0]
    mean = float(covered.mean()) if covered.size else 0.0
    caption = f"{title}: max {top}, mean {mean:.2f} over {covered.size} covered pixels"
    sheet = Image.new(
        "RGB", (max(w, int(font.getlength(caption)) + 10), h + legend_h), (24, 24, 28)
    )
    sheet.paste(Image.fromarray(rgb), (0, 0))
    d = ImageDraw.Draw(sheet)
    steps = sorted(
        {0, 1, top}
        | ({int(round(top * k / 4)) for k in range(1, 4)} if top > 4 else set(range(top + 1)))
    )
    x = 4
    for v in steps:
        tv = 0 if v == 0 else v / top * (len(_HEAT) - 2) + 1
        a, b = int(np.floor(tv)), min(int(np.floor(tv)) + 1, len(_HEAT) - 1)
        col = tuple(int(x) for x in _HEAT[a] * (1 - (tv - a)) + _HEAT[b] * (tv - a))
        d.rectangle((x, h + 6, x + 14, h + 20), fill=col, outline=(120, 120, 120))
        d.text((x + 18, h + 6), str(v), fill=(230, 230, 230), font=font)
        x += 18 + 8 * len(str(v)) + 14
    d.text((4, h + 24), caption, fill=(200, 200, 200), font=font)
    return np.asarray(sheet)
