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
_NP_FOR = {"u1": np.uint8, "f1": np.uint8, "f2": np.float16, "f4": np.float32, "u2": np.uint16, "u4": np.uint32, "i4": np.int32}


class Texture:
    """A 2D texture owned by a Context; `fx["sampler"] = texture` binds it to a free unit."""

    def __init__(self, context: Context, size: tuple[int, int], fmt: str, data: np.ndarray | None = None,
                 *, filter: Filter = "nearest", wrap: Wrap = "repeat", mipmaps: bool = False):  # fmt: skip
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
        if mipmaps:
            self.tex.build_mipmaps()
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

    def write(self, data: np.ndarray) -> None:
        """(H, W[, C]) top row first, like every glslkit image."""
        arr = np.asarray(data)
        w, h = self.size
        comps, mdtype, _ = FORMATS[self.format]
        want = (h, w) if comps == 1 else (h, w, comps)
        if arr.shape != want and not (comps == 1 and arr.shape == (h, w, 1)):
            raise InputError(f"texture {w}x{h} {self.format} takes an array of shape {want}, got {arr.shape}")
        self.tex.write(np.ascontiguousarray(arr[::-1], dtype=_NP_FOR[mdtype]).tobytes())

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


class Buffer:
    """Raw bytes on the GPU, for storage buffers a compute shader reads and writes."""

    def __init__(self, context: Context, data: bytes | np.ndarray | None = None, *, size: int | None = None):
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
