"""Textures from numpy arrays, with sampling state by name; raw buffers for compute."""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import moderngl
import numpy as np

from ..errors import InputError
from ..images import flip_rows, load_array, load_image
from ._resource import Resource
from ._target import BYTES, FORMATS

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


def _texels(arr: np.ndarray, mdtype: str, fmt: str) -> np.ndarray:
    """`arr` as the format stores it: floats for an 8-bit normalized format are 0..1 (scaled
    to 0..255, clamped, as GL clamps them); an integer format takes whole numbers that fit and
    a half-float one finite values below 65504 (InputError naming the range otherwise)."""
    a = np.asarray(arr)
    if mdtype == "f1" and a.dtype.kind == "f":
        return np.ascontiguousarray(np.clip(np.nan_to_num(a), 0.0, 1.0) * 255.0 + 0.5, np.uint8)
    target = np.dtype(_NP_FOR[mdtype])
    hint = " (floats 0..1 for an 8-bit format)" if mdtype == "f1" else ""
    if target.kind in "iu" and a.dtype.kind == "f" and a.size:
        whole = np.isfinite(a) & (a == np.round(a))
        if not whole.all():
            bad = a[~whole].flat[0].item()
            raise InputError(f"a {fmt} texture holds whole numbers; the array has {bad!r}{hint}")
        a = a.astype(np.float64)
    if a.dtype.kind in "iubf" and target.kind in "iu" and a.size:
        info = np.iinfo(str(target))
        lo, hi = a.min().item(), a.max().item()
        if lo < info.min or hi > info.max:
            raise InputError(f"a {fmt} texture holds {info.min}..{info.max}; the array has "
                             f"{lo:g}..{hi:g}{hint}")  # fmt: skip
    if target == np.float16 and a.dtype.kind == "f" and a.size:
        finite = a[np.isfinite(a)]
        if finite.size and np.abs(finite).max() > 65504:
            raise InputError(f"a {fmt} texture holds half floats (to 65504); the array has "
                             f"{np.abs(finite).max():g}: use a 32-bit float format")  # fmt: skip
    return np.ascontiguousarray(a, dtype=target)


def _check_choice(kind: str, value: str, table: dict[str, Any]) -> None:
    if value not in table:
        raise InputError(f"unknown {kind} {value!r}; use one of {', '.join(table)}")


def _start_clean(context: Context, tex: Any, fmt: str) -> None:
    """Fill level 0 of a texture made without data: GL leaves such storage undefined (llvmpipe
    happens to zero it, a GPU hands back whatever the memory held). Colors and integers start
    at 0, depth at 1.0 (the far plane, as a cleared depth buffer)."""
    gl = context.gl
    one = np.ones(1, np.float32)
    if fmt == "depth":
        fmt_type: tuple[int, int, Any] = (0x1902, 0x1406, one.ctypes.data)  # DEPTH_COMPONENT, FLOAT
    elif FORMATS[fmt][1][0] == "u":
        fmt_type = (0x8D99, 0x1405, None)  # GL_RGBA_INTEGER, GL_UNSIGNED_INT: zeros
    elif FORMATS[fmt][1][0] == "i":
        fmt_type = (0x8D99, 0x1404, None)  # GL_RGBA_INTEGER, GL_INT (signedness must match)
    else:
        fmt_type = (0x1908, 0x1406, None)  # GL_RGBA, GL_FLOAT: zeros
    if context.caps.version >= (4, 4):  # glClearTexImage: on the GPU, no upload
        gl.glClearTexImage(tex.glo, 0, *fmt_type)
    elif fmt == "depth":  # a GL 4.0-4.3 driver: draw-free fallback through a framebuffer
        fbo = context.mgl.framebuffer(depth_attachment=tex)
        fbo.clear(depth=1.0)
        fbo.release()
        context.state.unknown(fbo=True)
    else:
        comps, mdtype, _ = FORMATS[fmt]
        w, h = tex.size
        tex.write(bytes(w * h * comps * BYTES[mdtype]))


# Buffers up to this size (bytes) start as an upload of zeros, bigger ones as a GPU clear. On
# NVIDIA 580.178.04 (H200) a debug buffer's first write, right after its glClearBufferData,
# was lost now and then (the record-counter test read zeros where it had written).
_UPLOAD_ZEROS = 16 << 20


def _zero_buffer(context: Context, buf: Any) -> None:
    """Zero a buffer made without data (GL leaves its contents undefined)."""
    if context.caps.version >= (4, 3):
        gl = context.gl
        gl.glBindBuffer(0x8F37, buf.glo)  # GL_COPY_WRITE_BUFFER: no draw state uses it
        gl.glClearBufferData(0x8F37, 0x8232, 0x8D94, 0x1401, None)  # R8UI, RED_INTEGER, UBYTE
        gl.glBindBuffer(0x8F37, 0)
    else:
        buf.clear()


class Texture(Resource):
    """A 2D texture owned by a Context; `fx["sampler"] = texture` binds it to the sampler's unit.

    Arrays are in GL order, as moderngl and RenderDoc give texels: `data[y, x]` is the texel
    `texelFetch(s, ivec2(x, y), 0)` reads (row 0 is y = 0, the bottom of a picture); an image
    file is turned upright-to-GL once, by `texture_from_file`. `picture()` reads top row first.
    Sizes are (width, height) in texels. Errors are InputError."""

    kind = "Texture"
    shape = "2D"  # what a sampler of its kind names: sampler2D, sampler2DArray ...

    def __init__(self, context: Context, size: tuple[int, int], fmt: str, data: np.ndarray | None = None,
                 *, filter: Filter = "nearest", wrap: Wrap = "repeat", mipmaps: bool = False,
                 lod_bias: float = 0.0, min_lod: float = -1000.0, max_lod: float = 1000.0,
                 anisotropy: float = 1.0):  # fmt: skip
        if fmt not in FORMATS:
            raise InputError(f"unknown texture format {fmt!r}; use one of {', '.join(FORMATS)}")
        _check_choice("filter", filter, _FILTER)
        _check_choice("wrap mode", wrap, _WRAP)
        self.context = context
        self.format = fmt
        comps, mdtype, _ = FORMATS[fmt]
        try:
            self.size = (int(size[0]), int(size[1]))
        except (TypeError, ValueError, IndexError):
            raise InputError(f"texture size {size!r}: give (width, height)") from None
        w, h = self.size
        limit = context.caps.limit("GL_MAX_TEXTURE_SIZE")
        if w < 1 or h < 1 or max(w, h) > limit:
            raise InputError(
                f"a {w}x{h} texture: sides must be 1..{limit} on this driver (GL_MAX_TEXTURE_SIZE)"
            )
        if mipmaps and mdtype[0] in "iu":
            raise InputError(f"a {fmt} texture has no mipmaps: GL filters no integer format "
                             "(read it with texelFetch at level 0, or use a float format)")  # fmt: skip
        context.check_memory(
            w * h * comps * BYTES[mdtype] * (2 if mipmaps else 1), f"a {w}x{h} {fmt} texture"
        )
        self.tex = context.mgl.texture(self.size, comps, dtype=mdtype)
        try:
            self.set_filter(filter)
            self.set_wrap(wrap)
            if data is not None:
                self.write(data)
            else:
                _start_clean(context, self.tex, fmt)
            self.mipmaps = mipmaps
            if mipmaps:
                self.tex.build_mipmaps()
                self.tex.filter = (moderngl.LINEAR_MIPMAP_LINEAR if filter == "linear" else moderngl.NEAREST_MIPMAP_NEAREST,
                                   _FILTER[filter])  # fmt: skip
            self._lod(lod_bias, min_lod, max_lod, anisotropy)
            context.check_gl(f"creating a {w}x{h} {fmt} texture")
        except BaseException:
            self.tex.release()
            raise
        self._own(context, f"{fmt} {w}x{h}")

    @property
    def glo(self) -> int:
        """The GL texture name (for raw GL calls)."""
        return self.tex.glo

    def set_filter(self, filter: Filter) -> None:
        """'nearest' or 'linear' for both minification and magnification."""
        _check_choice("filter", filter, _FILTER)
        f = _FILTER[filter]
        self.tex.filter = (f, f)

    def set_wrap(self, wrap: Wrap) -> None:
        """'repeat', 'clamp' (to edge), 'mirror' or 'border' (transparent black) on S and T."""
        _check_choice("wrap mode", wrap, _WRAP)
        self.tex.repeat_x = self.tex.repeat_y = wrap == "repeat"
        if wrap != "repeat":  # moderngl only knows repeat or clamp; set the rest directly
            gl = self.context.gl
            self.tex.use(0)
            self.context.state.touched_unit(0)
            for pname in (0x2802, 0x2803):  # GL_TEXTURE_WRAP_S / _T
                gl.glTexParameteri(0x0DE1, pname, _WRAP[wrap])
            if wrap == "border":  # transparent black outside
                black = np.zeros(4, dtype=np.float32)
                gl.glTexParameterfv(0x0DE1, 0x1004, black.ctypes.data)  # GL_TEXTURE_BORDER_COLOR

    def _lod(self, bias: float, min_lod: float, max_lod: float, anisotropy: float) -> None:
        gl = self.context.gl
        self.tex.use(0)
        self.context.state.touched_unit(0)
        gl.glTexParameterf(0x0DE1, 0x8501, bias)  # GL_TEXTURE_LOD_BIAS
        gl.glTexParameterf(0x0DE1, 0x813A, min_lod)  # GL_TEXTURE_MIN_LOD
        gl.glTexParameterf(0x0DE1, 0x813B, max_lod)  # GL_TEXTURE_MAX_LOD
        if anisotropy > 1.0:
            limit = float(self.context.mgl.max_anisotropy or 1.0)
            self.tex.anisotropy = min(anisotropy, limit)

    def write(self, data: np.ndarray, level: int = 0) -> None:
        """Replace mip `level` with `data`, (H, W[, C]) in GL order (`data[y, x]` is texel (x, y));
        converted to the format's type. InputError for another shape, or a level the texture
        has not (a texture made without mipmaps has level 0 only)."""
        self._alive()
        arr = np.asarray(data)
        top = max(self.size).bit_length() - 1 if getattr(self, "mipmaps", False) else 0
        if (
            isinstance(level, bool)
            or not isinstance(level, int | np.integer)
            or not 0 <= level <= top
        ):
            raise InputError(f"texture level {level!r}: this texture has levels 0..{top}"
                             + ("" if top else " (make it with mipmaps=True for more)"))  # fmt: skip
        w, h = max(1, self.size[0] >> level), max(1, self.size[1] >> level)
        comps, mdtype, _ = FORMATS[self.format]
        want = (h, w) if comps == 1 else (h, w, comps)
        if arr.shape != want and not (comps == 1 and arr.shape == (h, w, 1)):
            raise InputError(
                f"texture level {level} ({w}x{h}, {self.format}) takes an array of shape {want}, got {arr.shape}"
            )
        self.context._activate()
        self.tex.write(_texels(arr, mdtype, self.format).tobytes(), level=level)

    def read(self) -> np.ndarray:
        """Level 0 as (H, W, C) in GL order: `read()[y, x]` is what `imageStore(img, ivec2(x, y))`
        or a draw into it left there (shader writes made visible first)."""
        self._alive()
        self.context._activate()
        self.context.mgl.memory_barrier()  # shader writes (SSBO, image stores) visible to the read
        comps, mdtype, ndtype = FORMATS[self.format]
        w, h = self.size
        data = np.frombuffer(self.tex.read(alignment=1), dtype=ndtype).reshape(h, w, comps)
        return data.copy()

    top_first = False
    """Whether row 0 is the top of the picture: a Vulkan shader drew it, or it was made for
    one (a Vulkan image's row 0 is its top, as its files hold it); GL's row 0 is the bottom."""

    def picture(self) -> np.ndarray:
        """read() turned upright (row 0 is the top), for saving or showing."""
        data = self.read()
        return data if self.top_first else flip_rows(data, axis=1 if data.ndim == 4 else 0)

    def _repr_png_(self) -> bytes:
        """A notebook shows the texture as a picture (layers side by side, at most 8; floats
        stretched, depth near black, as images.display says)."""
        from ..images import notebook_png

        pic = self.picture()
        if pic.ndim == 4:
            pic = np.concatenate(list(pic[:8]), axis=1)
        elif pic.ndim == 2:  # a buffer texture: one row
            pic = pic[None]
        return notebook_png(pic, "depth" if self.format == "depth" else "")

    def use(self, unit: int) -> None:
        """Bind for sampling at texture unit `unit`."""
        self._alive()
        self.context.state.use_texture(unit, self)

    def bind_image(self, unit: int, read: bool = True, write: bool = True) -> None:
        """Bind level 0 at image unit `unit` for imageLoad/imageStore, with the given access."""
        self._alive()
        self.tex.bind_to_image(unit, read=read, write=write)

    def _free(self) -> None:
        self.context.state.units.clear()
        self.tex.release()


def texture_from_file(
    context: Context, path: str | os.PathLike[str], **sampling: object
) -> Texture:
    """A texture from an image file (RGBA8; the picture's bottom row becomes y = 0, so uv (0, 0)
    is its bottom-left corner) or a .npy array of shape (H, W[, C]) in GL order (r/rg/rgba in
    32-bit float, or 8-bit for uint8 arrays). InputError for an unreadable file or shape."""

    p = Path(path)
    if p.suffix.lower() == ".npy":
        arr = load_array(p)
        if arr.ndim == 2:
            arr = arr[..., None]
        if arr.ndim != 3 or arr.shape[2] not in (1, 2, 3, 4):
            raise InputError(
                f"a texture array is (H, W[, 1..4]); got shape {arr.shape}", path=str(path)
            )
        if arr.shape[2] == 3:
            arr = np.concatenate([arr, np.ones_like(arr[..., :1])], axis=2)
        comps = arr.shape[2]
        if arr.dtype == np.uint8:
            fmt = {1: "r8", 2: "rg8", 4: "rgba8"}[comps]
        else:
            fmt = {1: "r32f", 2: "rg32f", 4: "rgba32f"}[comps]
            arr = arr.astype(np.float32)
        data = arr[..., 0] if comps == 1 else arr
        return Texture(context, (arr.shape[1], arr.shape[0]), fmt, data, **sampling)  # type: ignore[arg-type]
    img = np.asarray(load_image(path, max_side=context.caps.limit("GL_MAX_TEXTURE_SIZE")))
    if img.ndim == 2:
        img = np.stack(
            [img, img, img, np.full_like(img, 255 if img.dtype == np.uint8 else img.max())], axis=-1
        )
    elif img.shape[2] == 3:
        img = np.concatenate(
            [img, np.full_like(img[..., :1], 255 if img.dtype == np.uint8 else 65535)], axis=-1
        )
    img = (
        img.astype(np.uint8)
        if img.dtype == np.uint8
        else (img / max(1, img.max()) * 255).astype(np.uint8)
    )
    return Texture(context, (img.shape[1], img.shape[0]), "rgba8", flip_rows(img), **sampling)  # type: ignore[arg-type]


class DepthTexture(Texture):
    """A depth buffer that later passes can sample (sampler2D: depth in .r, 0..1)."""

    kind = "Texture"

    def __init__(self, context: Context, size: tuple[int, int], *, filter: Filter = "nearest"):
        _check_choice("filter", filter, _FILTER)
        self.context = context
        self.format = "depth"
        w, h = self.size = (int(size[0]), int(size[1]))
        limit = context.caps.limit("GL_MAX_TEXTURE_SIZE")
        if w < 1 or h < 1 or max(w, h) > limit:
            raise InputError(
                f"a {w}x{h} depth texture: sides must be 1..{limit} (GL_MAX_TEXTURE_SIZE)"
            )
        context.check_memory(w * h * 4, f"a {w}x{h} depth texture")
        self.tex = context.mgl.depth_texture(self.size)
        _start_clean(context, self.tex, "depth")
        self.tex.compare_func = ""  # sampled as values, not as shadow comparisons
        f = _FILTER[filter]
        self.tex.filter = (f, f)
        self.tex.repeat_x = self.tex.repeat_y = False
        self._own(context, f"depth {w}x{h}")

    def write(self, data: np.ndarray, level: int = 0) -> None:
        raise InputError("a depth texture is written by drawing into it")

    def read(self) -> np.ndarray:
        self._alive()
        self.context._activate()
        self.context.mgl.memory_barrier()  # shader writes (SSBO, image stores) visible to the read
        w, h = self.size
        data = np.frombuffer(self.tex.read(alignment=1), dtype=np.float32).reshape(h, w, 1)
        return data.copy()


class DepthCube(Texture):
    """Six depth faces (+X, -X, +Y, -Y, +Z, -Z; each (S, S) in 0..1 in GL order, `faces[f, t, s]`
    at face texel (s, t)) that a samplerCubeShadow compares against with `compare` ('<=' by
    default)."""

    kind = "Texture"
    shape = "Cube"

    def __init__(self, context: Context, faces: np.ndarray, *, compare: str = "<="):
        arr = np.asarray(faces, dtype=np.float32)
        if arr.ndim != 3 or arr.shape[0] != 6 or arr.shape[1] != arr.shape[2]:
            raise InputError(f"a depth cube takes 6 square faces (6, S, S), got {arr.shape}")
        self.context, self.format = context, "depth"
        s = arr.shape[1]
        self.size = (s, s)
        context.check_memory(arr.nbytes, f"a {s}x{s} depth cube")
        raw = np.ascontiguousarray(arr).tobytes()
        self.tex = context.mgl.depth_texture_cube((s, s), raw)  # type: ignore[assignment]
        self.tex.compare_func = compare
        self.tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
        self._own(context, f"depth cube {s}x{s}")

    def write(self, data: np.ndarray, level: int = 0) -> None:
        raise InputError("create a new DepthCube to change its contents")


# GL's internal format enums of FORMATS, for glBindImageTexture
GL_INTERNAL_FORMATS = {
    "r8": 0x8229, "rg8": 0x822B, "rgb8": 0x8051, "rgba8": 0x8058, "r16f": 0x822D, "rg16f": 0x822F,
    "rgb16f": 0x881B, "rgba16f": 0x881A, "r32f": 0x822E, "rg32f": 0x8230, "rgb32f": 0x8815,
    "rgba32f": 0x8814, "r8ui": 0x8232, "rgba8ui": 0x8D7C, "r32ui": 0x8236, "rg32ui": 0x823C,
    "rgba32ui": 0x8D70, "r32i": 0x8235, "rg32i": 0x823B, "rgba32i": 0x8D82, "r16ui": 0x8234, "rgba16ui": 0x8D76,
}  # fmt: skip


class TextureStack(Texture):
    """A 2D array, 3D or cube-map texture from a (layers, H, W[, C]) array in GL order:
    `data[z, y, x]` is texel (x, y) of layer (slice, face) z.

    kind "2d_array": any number of layers; "3d": depth slices; "cube": 6 faces in GL order
    +X, -X, +Y, -Y, +Z, -Z.
    """

    kind = "Texture"

    @property
    def shape(self) -> str:  # type: ignore[override]
        """'2DArray', '3D' or 'Cube', as its sampler names it."""
        return {"2d_array": "2DArray", "3d": "3D", "cube": "Cube"}[self.stack_kind]

    def __init__(self, context: Context, kind: str, data: np.ndarray, fmt: str,
                 *, filter: Filter = "nearest", wrap: Wrap = "clamp"):  # fmt: skip
        if fmt not in FORMATS:
            raise InputError(f"unknown texture format {fmt!r}; use one of {', '.join(FORMATS)}")
        _check_choice("filter", filter, _FILTER)
        _check_choice("wrap mode", wrap, _WRAP)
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
        if layers < 1 or h < 1 or w < 1:
            raise InputError(
                f"a {kind} texture of {layers} layers of {w}x{h}: every side is at least 1"
            )
        limit = context.caps.limit(
            "GL_MAX_3D_TEXTURE_SIZE" if kind == "3d" else "GL_MAX_TEXTURE_SIZE"
        )
        most = context.caps.limit("GL_MAX_ARRAY_TEXTURE_LAYERS") if kind == "2d_array" else limit
        if max(w, h) > limit or layers > most:
            raise InputError(f"a {kind} texture of {w}x{h}x{layers}: this driver allows sides up to "
                             f"{limit}" + (f" and {most} layers" if kind == "2d_array" else ""))  # fmt: skip
        raw = _texels(arr, mdtype, fmt).tobytes()
        mgl = context.mgl
        tex: Any
        if kind == "2d_array":
            tex = mgl.texture_array((w, h, layers), comps, raw, dtype=mdtype)
        elif kind == "3d":
            tex = mgl.texture3d((w, h, layers), comps, raw, dtype=mdtype)
        elif kind == "cube":
            tex = mgl.texture_cube((w, h), comps, raw, dtype=mdtype)
        else:
            raise InputError(f"unknown texture kind {kind!r}: use 2d_array, 3d or cube")
        self.context, self.format, self.stack_kind, self.size = context, fmt, kind, (w, h)
        self.tex = tex
        self.layers = layers
        f = _FILTER[filter]
        tex.filter = (f, f)
        if hasattr(tex, "repeat_x"):
            tex.repeat_x = tex.repeat_y = wrap == "repeat"
        self._own(context, f"{kind} {fmt} {w}x{h}x{layers}")

    def write(self, data: np.ndarray, level: int = 0) -> None:
        """Not possible: a TextureStack's contents are fixed when it is made; InputError (make a
        new TextureStack)."""
        raise InputError("create a new TextureStack to change its contents")

    def bind_image(self, unit: int, read: bool = True, write: bool = True) -> None:
        """Bind every layer (slice, face) at image unit `unit`: image3D, image2DArray, imageCube."""
        self._alive()
        access = 0x88BA if read and write else 0x88B9 if write else 0x88B8  # GL_READ_WRITE ...
        self.context.gl.glBindImageTexture(
            unit, self.tex.glo, 0, 1, 0, access, GL_INTERNAL_FORMATS[self.format]
        )

    def read(self) -> np.ndarray:
        """Every layer (or face, or slice): (layers, H, W, C) in GL order (`read()[z, y, x]`)."""
        self._alive()
        self.context._activate()
        self.context.mgl.memory_barrier()  # shader writes (SSBO, image stores) visible to the read
        comps, mdtype, _ = FORMATS[self.format]
        dtype = _NP_FOR[mdtype]
        w, h = self.size
        if self.stack_kind == "cube":
            raw = b"".join(self.tex.read(face) for face in range(6))
        else:
            raw = self.tex.read()
        arr = np.frombuffer(raw, dtype=dtype).reshape(self.layers, h, w, comps)
        return arr.copy()


class Buffer(Resource):
    """Raw bytes on the GPU, for storage buffers a compute shader reads and writes.

    It reads in the terms it was made with: `read(dtype)` gives the bytes as a flat numpy
    array of `dtype` (a BlockBuffer reads its members by name instead). InputError for an
    empty buffer or a write past its end."""

    kind = "Buffer"
    filled: int | None = None
    """Bytes of it that are the caller's data where the rest is padding (a runtime-sized
    array given fewer bytes than the block's minimum); None: all of it."""
    bound_size: int | None = None
    """Bytes bound as a storage block (glBindBufferRange from 0), so that a runtime-sized
    array's length() counts the elements given, not the padding; None: the whole buffer."""

    def __init__(
        self, context: Context, data: bytes | np.ndarray | None = None, *, size: int | None = None
    ):
        self.context = context
        if data is not None and not isinstance(data, bytes | bytearray | memoryview | np.ndarray):
            raise InputError(f"a buffer from a {type(data).__name__}: give bytes or a numpy array "
                             "in the block's types (np.array(values, np.float32)), or size=BYTES")  # fmt: skip
        if data is not None:
            raw = (
                np.ascontiguousarray(data).tobytes()
                if isinstance(data, np.ndarray)
                else bytes(data)
            )
            if not raw:
                raise InputError("a buffer of 0 bytes; give data or size >= 1")
            context.check_memory(len(raw), f"a buffer of {len(raw)} bytes")
            self.buf = context.mgl.buffer(raw)
        else:
            if size is None or isinstance(size, bool) or int(size) < 1:
                raise InputError(f"buffer size {size!r}: give a number of bytes, at least 1")
            context.check_memory(int(size), f"a buffer of {int(size)} bytes")
            if int(size) <= _UPLOAD_ZEROS:  # one upload, ordered like any write after it
                self.buf = context.mgl.buffer(bytes(int(size)))
            else:
                self.buf = context.mgl.buffer(reserve=int(size))
                _zero_buffer(context, self.buf)
                context.mgl.finish()  # the clear done before anything writes it
        self._own(context, f"{self.buf.size} bytes")

    @property
    def size(self) -> int:
        """Bytes on the GPU."""
        return self.buf.size

    def write(self, data: bytes | np.ndarray, offset: int = 0) -> None:
        """Copy `data` (bytes, or an array's bytes in its own dtype) in at byte `offset`."""
        self._alive()
        raw = np.ascontiguousarray(data).tobytes() if isinstance(data, np.ndarray) else bytes(data)
        if isinstance(offset, bool) or not isinstance(offset, int | np.integer) or offset < 0:
            raise InputError(f"buffer offset {offset!r}: a byte offset, 0 or more")
        if offset + len(raw) > self.size:
            raise InputError(f"writing {len(raw)} bytes at {offset} into a buffer of {self.size}")
        self.context._activate()
        self.buf.write(raw, offset=offset)

    def read(self, dtype: type | str = np.uint8) -> np.ndarray:
        """Every byte, as a flat array of `dtype` (shader writes made visible first)."""
        self._alive()
        self.context._activate()
        self.context.mgl.memory_barrier()  # shader writes (SSBO, image stores) visible to the read
        return np.frombuffer(self.buf.read(), dtype=dtype).copy()

    def bind(self, binding: int, kind: str = "buffer") -> None:
        """Bind at storage-block binding point `binding`, or uniform-block point for `kind`
        "uniform" (a raw buffer bound to a uniform block holds its std140 bytes)."""
        self._alive()
        if kind == "uniform":
            self.buf.bind_to_uniform_block(binding)
        elif self.bound_size is not None:
            self.buf.bind_to_storage_buffer(binding, size=self.bound_size)
        else:
            self.buf.bind_to_storage_buffer(binding)

    def _free(self) -> None:
        self.buf.release()
