"""Textures from numpy arrays, with sampling state by name; raw buffers for compute."""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

import moderngl
import numpy as np

from ..errors import InputError
from ._target import FORMATS

if TYPE_CHECKING:
    from ._context import Context

Filter = Literal["nearest", "linear"]
Wrap = Literal["repeat", "clamp", "mirror", "border"]
_WRAP = {"repeat": 0x2901, "clamp": 0x812F, "mirror": 0x8370, "border": 0x812D}
_FILTER = {"nearest": moderngl.NEAREST, "linear": moderngl.LINEAR}
_NP_FOR = {
    "u1": np.uint8,
    "f1": np.uint8,
    "f2": np.float16,
    "f4": np.float32,
    "u2": np.uint16,
    "u4": np.uint32,
    "i4": np.int32,
}


class Texture:
    """A 2D texture owned by a Context; `fx["sampler"] = texture` binds it to a free unit."""

    def __init__(self, context: Context, size: tuple[int, int], fmt: str, data: np.ndarray | None = None,
                 *, filter: Filter = "nearest", wrap: Wrap = "repeat", mipmaps: bool = False,
                 lod_bias: float = 0.0, min_lod: float = -1000.0, max_lod: float = 1000.0,
                 anisotropy: float = 1.0):  # fmt: skip
        if fmt not in FORMATS:
            raise InputError(f"unknown texture format {fmt!r}; use one of {', '.join(FORMATS)}")
        self.context = context
        self.format = fmt
        comps, mdtype, _ = FORMATS[fmt]
        self.size = (int(size[0]), int(size[1]))
        self.tex = context.mgl.texture(self.size, comps, dtype=mdtype)
        self.unit = 0
        self.set_filter(filter)
        self.set_wrap(wrap)
        if data is not None:
            self.write(data)
        self.levels = 1
        if mipmaps:
            self.tex.build_mipmaps()
            self.levels = int(np.floor(np.log2(max(self.size)))) + 1
            self.tex.filter = (moderngl.LINEAR_MIPMAP_LINEAR if filter == "linear" else moderngl.NEAREST_MIPMAP_NEAREST,
                               _FILTER[filter])  # fmt: skip
        self._lod(lod_bias, min_lod, max_lod, anisotropy)
        self._key = context._track("Texture", f"{fmt} {self.size[0]}x{self.size[1]}", self)

    @property
    def glo(self) -> int:
        return self.tex.glo

    def set_filter(self, filter: Filter) -> None:
        f = _FILTER[filter]
        self.tex.filter = (f, f)

    def set_wrap(self, wrap: Wrap) -> None:
        self.tex.repeat_x = self.tex.repeat_y = wrap == "repeat"
        if wrap != "repeat":  # moderngl only knows repeat or clamp; set the rest directly
            gl = self.context.gl
            self.tex.use(0)
            for pname in (0x2802, 0x2803):  # GL_TEXTURE_WRAP_S / _T
                gl.glTexParameteri(0x0DE1, pname, _WRAP[wrap])
            if wrap == "border":  # transparent black outside
                black = np.zeros(4, dtype=np.float32)
                gl.glTexParameterfv(0x0DE1, 0x1004, black.ctypes.data)  # GL_TEXTURE_BORDER_COLOR

    def _lod(self, bias: float, min_lod: float, max_lod: float, anisotropy: float) -> None:
        gl = self.context.gl
        self.tex.use(0)
        gl.glTexParameterf(0x0DE1, 0x8501, bias)  # GL_TEXTURE_LOD_BIAS
        gl.glTexParameterf(0x0DE1, 0x813A, min_lod)  # GL_TEXTURE_MIN_LOD
        gl.glTexParameterf(0x0DE1, 0x813B, max_lod)  # GL_TEXTURE_MAX_LOD
        if anisotropy > 1.0:
            limit = float(self.context.mgl.max_anisotropy or 1.0)
            self.tex.anisotropy = min(anisotropy, limit)

    def write(self, data: np.ndarray, level: int = 0) -> None:
        """(H, W[, C]) top row first, like every glslkit image; `level` for a mip level."""
        arr = np.asarray(data)
        w, h = max(1, self.size[0] >> level), max(1, self.size[1] >> level)
        comps, mdtype, _ = FORMATS[self.format]
        want = (h, w) if comps == 1 else (h, w, comps)
        if arr.shape != want and not (comps == 1 and arr.shape == (h, w, 1)):
            raise InputError(
                f"texture level {level} ({w}x{h}, {self.format}) takes an array of shape {want}, got {arr.shape}"
            )
        self.tex.write(
            np.ascontiguousarray(arr[::-1], dtype=_NP_FOR[mdtype]).tobytes(), level=level
        )

    def read(self) -> np.ndarray:
        comps, mdtype, ndtype = FORMATS[self.format]
        w, h = self.size
        data = np.frombuffer(self.tex.read(alignment=1), dtype=ndtype).reshape(h, w, comps)
        return data[::-1].copy()

    def use(self, unit: int) -> None:
        self.unit = unit
        self.tex.use(unit)

    def bind_image(self, unit: int, read: bool = True, write: bool = True) -> None:
        self.tex.bind_to_image(unit, read=read, write=write)

    def release(self) -> None:
        if self.tex is not None:
            self.tex.release()
            self.tex = None  # type: ignore[assignment]
            self.context._untrack(self._key)

    def __enter__(self) -> Texture:
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


def texture_from_file(context: Context, path: str, **sampling: object) -> Texture:
    """An RGBA8 texture from an image file (PNG, JPEG, ...), top row first."""
    from ..images import load_image

    img = np.asarray(load_image(path))
    if img.ndim == 2:
        img = np.stack([img, img, img, np.full_like(img, 255)], axis=-1)
    elif img.shape[2] == 3:
        img = np.concatenate([img, np.full_like(img[..., :1], 255)], axis=-1)
    img = (
        img.astype(np.uint8)
        if img.dtype == np.uint8
        else (img / max(1, img.max()) * 255).astype(np.uint8)
    )
    return Texture(context, (img.shape[1], img.shape[0]), "rgba8", img, **sampling)  # type: ignore[arg-type]


class TextureStack(Texture):
    """A 2D array, 3D or cube-map texture from a (layers, H, W[, C]) array, top row first.

    kind "2d_array": any number of layers; "3d": depth slices; "cube": 6 faces in GL order
    +X, -X, +Y, -Y, +Z, -Z.
    """

    def __init__(self, context: Context, kind: str, data: np.ndarray, fmt: str,
                 *, filter: Filter = "nearest", wrap: Wrap = "clamp"):  # fmt: skip
        if fmt not in FORMATS:
            raise InputError(f"unknown texture format {fmt!r}; use one of {', '.join(FORMATS)}")
        comps, mdtype, _ = FORMATS[fmt]
        arr = np.asarray(data)
        if arr.ndim == 3 and comps == 1:
            arr = arr[..., None]
        if arr.ndim != 4 or arr.shape[3] != comps:
            raise InputError(
                f"a {kind} texture of {fmt} takes (layers, H, W, {comps}), got {arr.shape}"
            )
        layers, h, w = arr.shape[:3]
        if kind == "cube" and (layers != 6 or h != w):
            raise InputError(f"a cube map takes 6 square faces, got {layers} of {w}x{h}")
        raw = np.ascontiguousarray(arr[:, ::-1], dtype=_NP_FOR[mdtype]).tobytes()
        mgl = context.mgl
        if kind == "2d_array":
            tex = mgl.texture_array((w, h, layers), comps, raw, dtype=mdtype)
        elif kind == "3d":
            tex = mgl.texture3d((w, h, layers), comps, raw, dtype=mdtype)
        elif kind == "cube":
            tex = mgl.texture_cube((w, h), comps, raw, dtype=mdtype)
        else:
            raise InputError(f"unknown texture kind {kind!r}: use 2d_array, 3d or cube")
        self.context, self.format, self.kind, self.size, self.tex, self.unit, self.levels = (
            context,
            fmt,
            kind,
            (w, h),
            tex,
            0,
            1,
        )
        f = _FILTER[filter]
        tex.filter = (f, f)
        if hasattr(tex, "repeat_x"):
            tex.repeat_x = tex.repeat_y = wrap == "repeat"
        self._key = context._track("Texture", f"{kind} {fmt} {w}x{h}x{layers}", self)

    def write(self, data: np.ndarray, level: int = 0) -> None:  # noqa: ARG002
        raise InputError("create a new TextureStack to change its contents")

    def read(self) -> np.ndarray:
        raise InputError(
            f"reading back a {self.kind} texture is not supported; sample it in a shader"
        )


class Buffer:
    """Raw bytes on the GPU, for storage buffers a compute shader reads and writes."""

    def __init__(
        self, context: Context, data: bytes | np.ndarray | None = None, *, size: int | None = None
    ):
        self.context = context
        if data is not None:
            raw = data.tobytes() if isinstance(data, np.ndarray) else bytes(data)
            self.buf = context.mgl.buffer(raw)
        else:
            self.buf = context.mgl.buffer(reserve=int(size or 4))
        self._key = context._track("Buffer", f"{self.buf.size} bytes", self)

    @property
    def size(self) -> int:
        return self.buf.size

    def write(self, data: bytes | np.ndarray) -> None:
        self.buf.write(data.tobytes() if isinstance(data, np.ndarray) else data)

    def read(self, dtype: type | str = np.uint8) -> np.ndarray:
        return np.frombuffer(self.buf.read(), dtype=dtype).copy()

    def bind(self, binding: int) -> None:
        self.buf.bind_to_storage_buffer(binding)

    def release(self) -> None:
        if self.buf is not None:
            self.buf.release()
            self.buf = None  # type: ignore[assignment]
            self.context._untrack(self._key)

    def __enter__(self) -> Buffer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()
