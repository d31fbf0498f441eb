"""Storage-buffer contents from arrays, in the block's own element type and stride, and back.

A block that is one array of a basic type (`float v[];`, `uint n[64];`, `vec4 p[];`) takes a
numpy array of any numeric dtype: it is converted to the element type (refused where that
would lose values: fractions into integers, out-of-range integers, finite floats that
overflow) and each row padded to the array stride (a std430 `vec3` takes 16 bytes). Read
back, the same block comes out in its element type, one row per element. Any other block
(structs, several members) takes the array's raw bytes, as a structured .npy holds them, or
as a plain array of 4-byte scalars or bytes (uint8) does; other dtypes (numpy's float64) are
refused there.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..errors import GlslkitError, InputError

if TYPE_CHECKING:
    from ..gpu import Effect

_DTYPES = {"float": np.float32, "int": np.int32, "uint": np.uint32, "bool": np.uint32,
           "double": np.float64}  # fmt: skip


@dataclass(frozen=True)
class ArrayFormat:
    """A block that is one array: element dtype and components, the array stride and offset
    in bytes, and its declared length (None: runtime-sized)."""

    block: str
    glsl_type: str
    dtype: np.dtype
    components: int
    stride: int
    offset: int
    length: int | None

    def describe(self) -> str:
        n = "" if self.length is None else str(self.length)
        return f"{self.glsl_type}[{n}] (stride {self.stride} bytes)"


def array_format(fx: Effect, key: str) -> ArrayFormat | None:
    """The block's array format, or None when it is not one array of a basic type."""
    try:
        layout = fx.block_layout(key)
    except GlslkitError:
        return None
    if len(layout.fields) != 1:
        return None
    f = layout.fields[0]
    t = f.type
    if t is None or t.is_matrix or t.base not in _DTYPES or len(f.dims) != 1:
        return None
    stride = f.array_stride or f.element_size
    return ArrayFormat(key, t.name, np.dtype(_DTYPES[t.base]), t.components, stride, f.offset,
                       f.dims[0])  # fmt: skip


def _converted(arr: np.ndarray, dtype: np.dtype, what: str, path: str | None) -> np.ndarray:
    if arr.dtype == dtype:
        return arr
    if arr.dtype.kind not in "biuf":
        raise InputError(f"{what}: a {arr.dtype} array cannot fill it; use numbers", path=path)
    if dtype.kind in "iu":
        if arr.dtype.kind == "f":
            finite = np.isfinite(arr)
            if not finite.all() or not np.array_equal(arr, np.round(arr)):
                bad = arr[~finite] if not finite.all() else arr[arr != np.round(arr)]
                raise InputError(f"{what}: {bad.flat[0].item()!r} is not a whole number; the block holds "
                                 f"{np.dtype(dtype).name} (convert it, or round it yourself)",
                                 path=path)  # fmt: skip
        info = np.iinfo(dtype)
        if arr.size and (arr.min() < info.min or arr.max() > info.max):
            v = (arr.min() if arr.min() < info.min else arr.max()).item()
            raise InputError(f"{what}: {v!r} does not fit the block's {np.dtype(dtype).name} "
                             f"({info.min}..{info.max})", path=path)  # fmt: skip
        return arr.astype(dtype)
    out = arr.astype(dtype)
    if arr.dtype.kind in "iu" and arr.size:  # float32 holds integers exactly to 2^24 only
        back = out.astype(np.float64)
        exact = back == arr.astype(np.float64)
        if not exact.all() or np.abs(arr).max() > 2**53:
            v = arr[~exact].flat[0].item() if not exact.all() else int(np.abs(arr).max())
            raise InputError(f"{what}: the integer {v} is not exactly a {np.dtype(dtype).name} "
                             f"(it holds whole numbers exactly up to 2^{np.finfo(dtype).nmant + 1}); "
                             "convert the array yourself if rounding is meant", path=path)  # fmt: skip
    if arr.dtype.kind == "f" and np.isinf(out).sum() > np.isinf(arr).sum():
        raise InputError(f"{what}: values beyond {np.dtype(dtype).name}'s range "
                         f"(largest {np.abs(arr[np.isfinite(arr)]).max():g})", path=path)  # fmt: skip
    return out


def to_bytes(arr: np.ndarray, fmt: ArrayFormat | None, what: str, path: str | None = None) -> bytes:
    """The bytes for a block from `arr`: converted and padded per `fmt` (see the module), or
    the raw bytes where `fmt` is None or `arr` is structured. InputError where the values do
    not fit (the message names the element type and the array length)."""
    arr = np.asarray(arr)
    if fmt is None and not arr.dtype.names and arr.dtype.itemsize not in (1, 4):
        raise InputError(f"{what}: the block is not one array, so it takes the file's bytes as "
                         f"they are, and a {arr.dtype} array's bytes are not GLSL's: save it as "
                         "float32, int32 or uint32 (the 4-byte scalars), as a structured array "
                         "of the block's members, or as raw bytes (uint8)", path=path)  # fmt: skip
    if fmt is None or arr.dtype.names:
        return np.ascontiguousarray(arr).tobytes()
    comps = fmt.components
    flat = arr.reshape(-1)
    if comps > 1 and not (arr.ndim >= 2 and arr.shape[-1] == comps) and flat.size % comps:
        raise InputError(f"{what}: {arr.shape} values for {fmt.describe()}: give (N, {comps}) "
                         f"or a multiple of {comps}", path=path)  # fmt: skip
    rows = _converted(flat, fmt.dtype, what, path).reshape(-1, comps)
    if fmt.length is not None and len(rows) > fmt.length:
        raise InputError(f"{what}: {len(rows)} elements, but the block holds {fmt.describe()}",
                         path=path)  # fmt: skip
    per = fmt.stride // fmt.dtype.itemsize
    out = np.zeros((len(rows), per), fmt.dtype)
    out[:, :comps] = rows
    return bytes(fmt.offset) + out.tobytes()


def from_bytes(raw: bytes, fmt: ArrayFormat) -> np.ndarray:
    """The block's elements: (N,) for scalars, (N, components) for vectors, in its type."""
    per = fmt.stride // fmt.dtype.itemsize
    data = raw[fmt.offset :]
    n = len(data) // fmt.stride
    if fmt.length is not None:
        n = min(n, fmt.length)
    rows = np.frombuffer(data[: n * fmt.stride], fmt.dtype).reshape(n, per)[:, : fmt.components]
    return rows[:, 0].copy() if fmt.components == 1 else rows.copy()
