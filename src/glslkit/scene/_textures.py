"""A texture for every sampler type a shader declares, from files or arrays, by the sampler's
own type: `--texture NAME=SPEC[:OPTIONS]`.

    sampler2D, isampler2D, usampler2D    one image or an (H, W[, C]) .npy
    sampler2DArray, sampler3D            an (L, H, W[, C]) .npy, or several images: a.png,b.png
    samplerCube                          six images (+X,-X,+Y,-Y,+Z,-Z), a (6, H, W[, C]) .npy,
                                         or one image laid out as a horizontal cross (4:3) or
                                         a strip (6:1 or 1:6) in that order
    samplerBuffer (i/u too)              an (N[, C]) .npy: a texture buffer, texelFetch(s, i)
    sampler2DShadow                      depths in 0..1: an (H, W) float .npy or a grey image;
                                         compared with <=, as shadow maps are
    samplerCubeShadow                    six such faces: six grey images or a (6, S, S) .npy

Image uniforms (`--image NAME=SIZE:FORMAT`, zeros; `--texture NAME=FILE` for one to read):
image2D WxH, image3D and image2DArray WxHxD, imageCube WxW (6 faces), imageBuffer N texels;
i/u forms with integer formats (r32i, rgba32ui ...).

OPTIONS, after the last ':': filter=nearest|linear, wrap=repeat|clamp|mirror|border, mipmap.
Images are 8-bit (16-bit PNGs kept as floats 0..1); .npy arrays keep their values: floats for
float samplers, integers (uint8/16/32, int8/16/32) for isampler/usampler. Arrays are in GL
order (row 0 is y = 0, the bottom, as texelFetch counts); image files are pictures (top row
first) and are turned to GL order on load. A Vulkan shader keeps rows top first (its t = 0 and
texelFetch y = 0 are the picture's top): pictures load as they are, and .npy arrays, still
bottom row first, are flipped (cube faces and buffers are the same for both).

A sampler given something of the wrong kind (a 2D image for a samplerCube that is not a cross
or a strip, floats for an isampler) is an InputError naming both.
"""

from __future__ import annotations

import ctypes
import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError, UsageError
from ..gpu import FORMATS, Texture, TextureStack, format_kind
from ..gpu._texture import DepthCube, DepthTexture
from ..images import flip_rows, load_array, load_image

if TYPE_CHECKING:
    from ..gpu import Context

OPTION_WORDS = ("filter", "wrap", "mipmap")
_SHAPES = {"2D", "2DArray", "3D", "Cube", "Buffer", "2DShadow", "CubeShadow"}


@dataclass(frozen=True)
class TextureSpec:
    """What --texture gave: the files (several for layers or cube faces) and the sampling."""

    files: tuple[str, ...]
    filter: str | None = None
    wrap: str | None = None
    mipmap: bool = False

    @classmethod
    def parse(cls, text: str, flag: str) -> TextureSpec:
        """'a.png', 'a.png,b.png', 'cube.npy:filter=linear,mipmap' (UsageError when bad)."""
        files_part, options = text, ""
        head, sep, tail = text.rpartition(":")
        words = all(w.split("=", 1)[0].strip() in OPTION_WORDS for w in tail.split(","))
        last = head.split(",")[-1].strip()
        # options after the last ':'; or what follows a file that exists, where the whole does
        # not (`a.png:filtr=nearest` is a misspelt option, not a file of that name)
        if sep and tail and (words or (last and Path(last).is_file() and not Path(text).exists())):
            files_part, options = head, tail
        files = tuple(f.strip() for f in files_part.split(",") if f.strip())
        if not files:
            raise UsageError(
                f"{flag}: no file given (write NAME=IMAGE[,IMAGE...][:filter=...,wrap=...])"
            )
        found: dict[str, Any] = {}
        for word in (w.strip() for w in options.split(",") if w.strip()):
            key, eq, value = word.partition("=")
            if key == "mipmap" and not eq:
                found["mipmap"] = True
            elif key == "filter" and value in ("nearest", "linear"):
                found["filter"] = value
            elif key == "wrap" and value in ("repeat", "clamp", "mirror", "border"):
                found["wrap"] = value
            else:
                raise UsageError(f"{flag}: option {word!r}: write filter=nearest|linear, "
                                 "wrap=repeat|clamp|mirror|border or mipmap")  # fmt: skip
        return cls(files, **found)


def sampler_shape(type_name: str) -> tuple[str, str]:
    """('f' | 'i' | 'u', shape) of a sampler type: isampler2DArray -> ('i', '2DArray')."""
    m = re.fullmatch(r"([iu]?)sampler(\w+)", type_name)
    if m is None:
        return "f", type_name
    return (m.group(1) or "f"), m.group(2)


def supplied(type_name: str) -> bool:
    """Whether glslkit makes a texture for this sampler type from files."""
    return sampler_shape(type_name)[1] in _SHAPES


def _arrays(spec: TextureSpec, what: str, top_first: bool = False) -> list[np.ndarray]:
    """Each file as texels in memory order for sampler type `what`: GL's (row 0 is the bottom
    of the picture: .npy arrays as they are, picture files flipped) or, with `top_first`, a
    Vulkan shader's (row 0 is the top: picture files as they are, .npy arrays, which hold
    pictures bottom row first for either API, flipped; cube faces and buffers have no such
    rows and are left to the caller)."""
    shape = sampler_shape(what)[1]
    layered = shape in ("2DArray", "3D") and len(spec.files) == 1  # one (L, H, W[, C]) array
    rows = (
        (1 if layered else 0)
        if top_first and shape in ("2D", "2DShadow", "2DArray", "3D")
        else None
    )
    out = []
    for f in spec.files:
        if not Path(f).exists():
            raise UsageError(f"no such file: {f}")
        if Path(f).suffix.lower() == ".exr":
            raise InputError("EXR is not read here: save it as a .npy array (np.save) or a 16-bit "
                             "PNG", path=f)  # fmt: skip
        if Path(f).suffix.lower() == ".npy":
            arr = load_array(f)
            if arr.ndim == 0 or arr.size == 0:
                raise InputError(f"a texture array has texels; this one is {arr.shape} (np.save an "
                                 "(H, W[, C]) array)", path=f)  # fmt: skip
            if rows is not None and arr.ndim > rows + 1:
                arr = flip_rows(arr, axis=rows)
            out.append(arr)
        else:
            img = np.asarray(load_image(f))
            if img.dtype == np.uint16 or img.dtype.kind == "i":  # 16-bit grey: 0..1 floats
                img = img.astype(np.float32) / 65535.0
            if (
                img.ndim == 2
            ):  # a grey picture samples as grey (r = g = b), as an image viewer shows it
                one = np.ones_like(img) if img.dtype.kind == "f" else np.full_like(img, 255)
                img = np.stack([img, img, img, one], axis=-1)
            out.append(img if top_first else flip_rows(img))  # a picture, top row first -> GL order
    return out


def _channels(arr: np.ndarray) -> np.ndarray:
    """(..., H, W) or (..., H, W, C) as (..., H, W, C) with C in 1, 2 or 4."""
    if arr.shape[-1] not in (1, 2, 3, 4) or arr.ndim < 3:
        arr = arr[..., None]
    if arr.shape[-1] == 3:
        one = (
            np.ones_like(arr[..., :1])
            if arr.dtype.kind == "f"
            else np.full_like(arr[..., :1], 255 if arr.dtype == np.uint8 else 1)
        )
        arr = np.concatenate([arr, one], axis=-1)
    return arr


def _format(
    arr: np.ndarray, kind: str, name: str, type_name: str, where: str
) -> tuple[str, np.ndarray]:
    """The GL format for these values and this sampler kind ('f', 'i', 'u')."""
    comps = arr.shape[-1]
    if kind == "f":
        if arr.dtype == np.uint8:
            return {1: "r8", 2: "rg8", 4: "rgba8"}[comps], arr
        if arr.dtype.kind not in "fiub":
            raise InputError(
                f"sampler {type_name} {name}: values of {arr.dtype} cannot fill it", path=where
            )
        return {1: "r32f", 2: "rg32f", 4: "rgba32f"}[comps], arr.astype(np.float32)
    if arr.dtype.kind == "f":
        raise InputError(f"{type_name} {name} reads integers; the values are {arr.dtype} (give an integer "
                         f".npy, or declare a sampler{type_name.split('sampler', 1)[1]})", path=where)  # fmt: skip
    if kind == "u":
        if arr.size and arr.min() < 0:
            raise InputError(f"{type_name} {name} reads unsigned integers; the values go down to {arr.min()}",
                             path=where)  # fmt: skip
        if arr.dtype == np.uint8 and comps in (1, 4):
            return {1: "r8ui", 4: "rgba8ui"}[comps], arr
        return {1: "r32ui", 2: "rg32ui", 4: "rgba32ui"}[comps], arr.astype(np.uint32)
    if comps == 2:
        arr = np.concatenate([arr, np.zeros_like(arr)], axis=-1)
        comps = 4
    return {1: "r32i", 4: "rgba32i"}[comps], arr.astype(np.int32)


def _cube_faces(img: np.ndarray, where: str, name: str, top_first: bool = False) -> np.ndarray:
    """Six faces (+X, -X, +Y, -Y, +Z, -Z) from a horizontal cross (4:3) or a strip (6:1, 1:6);
    the layout is read on the picture (top row first, as `img` is given in GL order, flipped
    back), and each face comes out as the picture shows it: its top row is t = 0, as the GL
    cube-map tables put it (the convention skybox images are drawn in)."""
    return _cut_faces(img if top_first else flip_rows(img), where, name)


def _cut_faces(img: np.ndarray, where: str, name: str) -> np.ndarray:
    h, w = img.shape[:2]
    if w * 3 == h * 4 and w % 4 == 0:  # the cross:      +Y / -X +Z +X -Z / -Y
        s = w // 4
        at = {"+x": (1, 2), "-x": (1, 0), "+y": (0, 1), "-y": (2, 1), "+z": (1, 1), "-z": (1, 3)}
        return np.stack([img[r * s : (r + 1) * s, c * s : (c + 1) * s] for r, c in
                         (at[k] for k in ("+x", "-x", "+y", "-y", "+z", "-z"))])  # fmt: skip
    if w == 6 * h:
        return np.stack([img[:, i * h : (i + 1) * h] for i in range(6)])
    if h == 6 * w:
        return np.stack([img[i * w : (i + 1) * w] for i in range(6)])
    raise InputError(f"samplerCube {name}: one image is a cube map when it is a horizontal cross "
                     f"(4:3) or a strip (6:1 or 1:6); this is {w}x{h}. Give six images, or a (6, H, W, C) "
                     ".npy", path=where)  # fmt: skip


def make_texture(gpu: Context, name: str, type_name: str, spec: TextureSpec, flag: str,
                 top_first: bool = False) -> Any:  # fmt: skip
    """The texture sampler `name` of `type_name` reads, from `spec`. A picture file's top row
    is t = 1, as GL shaders expect, or t = 0 with `top_first` (a Vulkan shader's, as Vulkan
    samples what its loaders upload); .npy arrays are texels in memory order either way, and a
    cube face's top row is t = 0 in both (the cube-map tables). InputError (naming the
    sampler, its type and the file) where what was given does not fit the type."""
    tex = _make_texture(gpu, name, type_name, spec, flag, top_first)
    if top_first and sampler_shape(type_name)[1] not in ("Cube", "CubeShadow", "Buffer"):
        tex.top_first = True  # its picture() is upright without a flip
    return tex


def _make_texture(gpu: Context, name: str, type_name: str, spec: TextureSpec, flag: str,
                  top_first: bool) -> Any:  # fmt: skip
    kind, shape = sampler_shape(type_name)
    where = spec.files[0]
    if shape not in _SHAPES:
        raise UsageError(f"{flag}=...: glslkit does not make textures for a {type_name} from files "
                         f"(supplied: sampler2D, 2DArray, 3D, Cube, Buffer, 2DShadow and CubeShadow, each "
                         "with i/u integer forms where GLSL has them)")  # fmt: skip
    arrays = _arrays(spec, type_name, top_first)
    sampling: dict[str, Any] = {}
    if spec.filter:
        sampling["filter"] = spec.filter
    if spec.wrap:
        sampling["wrap"] = spec.wrap
    if shape in ("2D", "2DShadow"):
        if len(arrays) != 1:
            raise InputError(f"{type_name} {name} takes one image; {len(arrays)} were given (layers are "
                             "a sampler2DArray's)", path=where)  # fmt: skip
        arr = arrays[0]
        if arr.ndim == 4 or (arr.ndim == 3 and arr.shape[-1] not in (1, 2, 3, 4)):
            raise InputError(f"{type_name} {name} takes one image; the array is {arr.shape} (layers: "
                             "declare a sampler2DArray or sampler3D)", path=where)  # fmt: skip
        if shape == "2DShadow":
            depth = np.asarray(arr, dtype=np.float32)
            if depth.ndim == 3:
                depth = depth[..., 0]
            if depth.dtype == np.float32 and np.asarray(arrays[0]).dtype == np.uint8:
                depth = depth / 255.0
            tex = DepthTexture(gpu, (depth.shape[1], depth.shape[0]))
            tex.tex.write(np.ascontiguousarray(depth, np.float32).tobytes())
            tex.tex.compare_func = "<="  # a shadow sampler compares
            return tex
        fmt, data = _format(_channels(arr), kind, name, type_name, where)
        # floats filter linearly by default; integers cannot be filtered (GL: nearest only)
        defaults: dict[str, Any] = {
            "filter": "linear" if kind == "f" else "nearest",
            "wrap": "repeat",
        }
        texels = data[..., 0] if data.shape[-1] == 1 else data
        return Texture(
            gpu,
            (data.shape[1], data.shape[0]),
            fmt,
            texels,
            mipmaps=spec.mipmap,
            **(defaults | sampling),
        )
    if shape == "Buffer":
        arr = arrays[0]
        if len(arrays) != 1 or arr.ndim not in (1, 2):
            raise InputError(f"{type_name} {name} takes one (N[, C]) .npy array; got "
                             f"{len(arrays)} file(s) of shape {arr.shape}", path=where)  # fmt: skip
        data = arr[:, None] if arr.ndim == 1 else arr
        fmt, data = _format(_channels(data[None])[0], kind, name, type_name, where)
        return BufferTexture(gpu, fmt, data)
    if shape in ("Cube", "CubeShadow"):
        pictures = [not str(f).lower().endswith(".npy") for f in spec.files]
        if len(arrays) == 6:  # a face picture's top row is t = 0 (GL's cube-map tables)
            faces = np.stack([_channels(flip_rows(a) if pic and not top_first else a)
                              for a, pic in zip(arrays, pictures, strict=True)])  # fmt: skip
        elif len(arrays) == 1 and (arrays[0].ndim == 4 or (shape == "CubeShadow" and arrays[0].ndim == 3
                                                              and arrays[0].shape[0] == 6)):  # fmt: skip
            faces = arrays[0]
        elif len(arrays) == 1:
            faces = _cube_faces(_channels(arrays[0]), where, name, top_first)
        else:
            raise InputError(f"{type_name} {name}: six images (+X,-X,+Y,-Y,+Z,-Z), one (6, H, W, C) .npy, "
                             f"or a cross; got {len(arrays)} files", path=where)  # fmt: skip
        if faces.shape[0] != 6:
            raise InputError(f"{type_name} {name}: a cube has 6 faces; the array has {faces.shape[0]}",
                             path=where)  # fmt: skip
        if shape == "CubeShadow":  # depths: the first channel, 8-bit images as 0..1
            depth = (
                np.asarray(faces, dtype=np.float32)[..., 0]
                if faces.ndim == 4
                else np.asarray(faces, np.float32)
            )
            if np.asarray(faces).dtype == np.uint8:
                depth = depth / 255.0
            return DepthCube(gpu, depth)
        fmt, data = _format(_channels(faces), kind, name, type_name, where)
        cube: dict[str, Any] = {"filter": "linear"} | sampling
        return TextureStack(gpu, "cube", data, fmt, **cube)
    layers = np.stack([_channels(a) for a in arrays]) if len(arrays) > 1 else _channels(arrays[0])
    if layers.ndim != 4:
        raise InputError(f"{type_name} {name} takes layers: an (L, H, W[, C]) .npy or several images; "
                         f"got one {layers.shape[:2]} image", path=where)  # fmt: skip
    fmt, data = _format(layers, kind, name, type_name, where)
    stack: dict[str, Any] = {"filter": "linear" if kind == "f" else "nearest"} | sampling
    return TextureStack(gpu, "3d" if shape == "3D" else "2d_array", data, fmt, **stack)


IMAGE_SHAPES = ("2D", "3D", "2DArray", "Cube", "Buffer")


def image_shape(type_name: str) -> tuple[str, str]:
    """('f' | 'i' | 'u', shape) of an image type: uimage2DArray -> ('u', '2DArray')."""
    m = re.fullmatch(r"([iu]?)image(\w+)", type_name)
    if m is None:
        return "f", type_name
    return (m.group(1) or "f"), m.group(2)


def make_image(gpu: Context, name: str, type_name: str, size: tuple[int, ...], fmt: str) -> Any:
    """A texture of zeros for image uniform `name` of `type_name`: 2D (W, H), 3D and 2DArray
    (W, H, D), Cube (W, W), Buffer (N,). UsageError naming the declared type where the size or
    the format does not fit it (an integer image takes an integer format)."""
    kind, shape = image_shape(type_name)
    flag = f"--image {name}"
    if shape not in IMAGE_SHAPES:
        raise UsageError(f"{flag}=...: glslkit does not make a {type_name} (supplied: image2D, image3D, "
                         "image2DArray, imageCube, imageBuffer and their i/u forms)")  # fmt: skip
    fmt_kind = format_kind(fmt)
    if fmt_kind != kind:
        want = {"f": "a float or normalized format (rgba32f, r32f, rgba8)", "i": "an integer format (r32i, rgba32i)",
                "u": "an unsigned format (r32ui, rgba32ui, rgba8ui)"}[kind]  # fmt: skip
        raise UsageError(f"{flag}=...:{fmt}: {name} is {_a(type_name)}, which takes {want}")
    dims = {"2D": 2, "3D": 3, "2DArray": 3, "Cube": 2, "Buffer": 1}[shape]
    if len(size) == 1 and shape in ("2D", "Cube"):
        size = (size[0], size[0])
    if len(size) != dims or (shape == "Cube" and size[0] != size[1]):
        spelled = {"2D": "WxH", "3D": "WxHxD", "2DArray": "WxHxLAYERS", "Cube": "WxW (square faces)",
                   "Buffer": "N (texels)"}[shape]  # fmt: skip
        raise UsageError(
            f"{flag}={'x'.join(map(str, size))}:{fmt}: {name} is {_a(type_name)}: give {spelled}"
        )
    comps, mdtype, _ = FORMATS[fmt]
    dtype = {"f1": np.uint8, "f2": np.float16, "f4": np.float32, "u1": np.uint8, "u2": np.uint16,
             "u4": np.uint32, "i4": np.int32}[mdtype]  # fmt: skip
    if shape == "2D":
        return gpu.texture((size[0], size[1]), fmt)
    if shape == "Buffer":
        if fmt not in _GL_FORMATS:
            raise UsageError(
                f"{flag}=...:{fmt}: an imageBuffer takes one of {', '.join(_GL_FORMATS)}"
            )
        return BufferTexture(gpu, fmt, np.zeros((size[0], comps), dtype))
    w, h = size[0], size[1]
    layers = 6 if shape == "Cube" else size[2]
    stack = {"3D": "3d", "2DArray": "2d_array", "Cube": "cube"}[shape]
    return TextureStack(gpu, stack, np.zeros((layers, h, w, comps), dtype), fmt)


_GL_FORMATS = {"r32f": 0x822E, "rg32f": 0x8230, "rgba32f": 0x8814, "r32i": 0x8235, "rgba32i": 0x8D82,
               "r32ui": 0x8236, "rg32ui": 0x823C, "rgba32ui": 0x8D70, "r8": 0x8229, "rg8": 0x822B,
               "rgba8": 0x8058, "r8ui": 0x8232, "rgba8ui": 0x8D7C}  # fmt: skip
GL_TEXTURE_BUFFER = 0x8C2A


class BufferTexture:
    """A texture buffer (samplerBuffer): N texels in one buffer, read with texelFetch(s, i).
    moderngl has none, so the GL texture object is made here; it binds like a Texture."""

    kind = "Texture"
    shape = "Buffer"

    def __init__(self, gpu: Context, fmt: str, data: np.ndarray):
        self.context, self.format = gpu, fmt
        self.size = (len(data), 1)
        self.buffer = gpu.mgl.buffer(np.ascontiguousarray(data).tobytes())
        gl = gpu.gl
        ids = (ctypes.c_uint * 1)()
        gl.glGenTextures(1, ids)
        self.glo_id = ids[0]
        gl.glBindTexture(GL_TEXTURE_BUFFER, self.glo_id)
        gl.glTexBuffer(GL_TEXTURE_BUFFER, _GL_FORMATS[fmt], self.buffer.glo)
        gl.glBindTexture(GL_TEXTURE_BUFFER, 0)
        self.tex = _BoundBuffer(self)
        self._released = False

    def _alive(self) -> None:
        if self._released:
            raise InputError("this texture buffer was released")

    def bind_image(self, unit: int, read: bool = True, write: bool = True) -> None:
        """Bind as an imageBuffer at image unit `unit`."""
        self._alive()
        access = 0x88BA if read and write else 0x88B9 if write else 0x88B8  # GL_READ_WRITE ...
        self.context.gl.glBindImageTexture(
            unit, self.glo_id, 0, 0, 0, access, _GL_FORMATS[self.format]
        )

    def read(self) -> np.ndarray:
        """The texels, (N, C) in the format's type."""
        self._alive()
        self.context._activate()
        self.context.mgl.memory_barrier()
        comps, _, ndtype = FORMATS[self.format]
        return np.frombuffer(self.buffer.read(), dtype=ndtype).reshape(-1, comps).copy()

    def picture(self) -> np.ndarray:
        """read(): a buffer has no rows to turn upright."""
        return self.read()

    def release(self) -> None:
        if self._released:
            return
        self._released = True
        ids = (ctypes.c_uint * 1)(self.glo_id)
        self.context.gl.glDeleteTextures(1, ids)
        self.buffer.release()


class _BoundBuffer:
    """What the draw state asks of a texture (`.glo`, `.use(unit)`), for a texture buffer."""

    def __init__(self, owner: BufferTexture):
        self.owner = owner

    @property
    def glo(self) -> int:
        return self.owner.glo_id

    def use(self, unit: int) -> None:
        gl = self.owner.context.gl
        gl.glActiveTexture(0x84C0 + unit)  # GL_TEXTURE0 + unit
        gl.glBindTexture(GL_TEXTURE_BUFFER, self.owner.glo_id)


def _a(word: str) -> str:
    """'an image3D', 'a uimage2D'."""
    return f"{'an' if word[0] in 'aeio' else 'a'} {word}"
