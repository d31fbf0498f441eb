"""Storage-buffer contents from arrays, in the block's own element type and stride, and back.

A block that is one array of a basic type (`float v[];`, `uint n[64];`, `vec4 p[];`) takes a
numpy array of any numeric dtype: it is converted to the element type (refused where that
would lose values: fractions into integers, out-of-range integers, finite floats that
overflow) and each row padded to the array stride (a std430 `vec3` takes 16 bytes). Read
back, the same block comes out in its element type, one row per element. A structured .npy
fills any block member by member at the block's own offsets: one record of its members, or
one record an element of its one array of structs (`Particle particles[];` from records with
pos, mass, vel, id, in any field order and numeric types); read back, such a block comes out as
records at GL's offsets where numpy can view them. Any other block takes a plain array's raw
bytes, of 4-byte scalars or bytes (uint8); other dtypes (numpy's float64) are refused there.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import GlslkitError, InputError
from ..layout import BlockLayout, Field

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
        raise InputError(f"{what}: the block is not one array of numbers (it holds structs, or "
                         "several members), so it takes the file's bytes as they are, and a "
                         f"{arr.dtype} array's bytes are not GLSL's: save a structured array of "
                         "the block's members (each field converted to its member's type), "
                         "float32, int32 or uint32 values, or raw bytes (uint8)", path=path)  # fmt: skip
    if fmt is None or arr.dtype.names:
        return np.ascontiguousarray(arr).tobytes()
    comps = fmt.components
    flat = arr.reshape(-1)
    if comps > 1 and arr.ndim >= 2 and arr.shape[-1] != comps:  # not re-cut into other rows
        k = arr.shape[-1]
        lead = "(0, 0), " * (arr.ndim - 1)
        fix = (f"; pad each row, e.g. np.pad(a, ({lead}(0, {comps - k})), constant_values=1.0)"
               if k < comps else f"; keep {comps} columns, e.g. a[..., :{comps}]")  # fmt: skip
        raise InputError(f"{what}: {arr.shape} values for {fmt.describe()}: give (N, {comps}), "
                         f"rows of {k} are not re-cut into rows of {comps}{fix}", path=path)  # fmt: skip
    if comps > 1 and flat.size % comps:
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


def _element_dtype(f: Field) -> np.dtype | None:
    """One element of member `f` as numpy lays it out, or None where GL's padding inside it
    (a std140 float[] at 16 bytes, a mat3's 16-byte columns) has no numpy subarray."""
    if f.children:
        return records_dtype(f.children, f.strides[-1] if f.strides else f.size)
    t = f.type
    if t is None or t.base not in _DTYPES:
        return None
    base = np.dtype(_DTYPES[t.base])
    if t.is_matrix:
        if f.row_major or f.matrix_stride != t.rows * base.itemsize:
            return None
        return np.dtype((base, (t.columns, t.rows)))  # column-major: [column][row], GL order
    return base if t.components == 1 else np.dtype((base, (t.components,)))


def records_dtype(fields: Sequence[Field], itemsize: int) -> np.dtype | None:
    """A structured dtype with GL's offsets for `fields` (a block's members, or a struct's),
    records `itemsize` bytes apart: `np.frombuffer(raw, records_dtype(...))` reads them in
    place. None where a member has no such view (a runtime-sized array, padded arrays or
    matrix columns)."""
    names, formats, offsets = [], [], []
    for f in fields:
        element = _element_dtype(f)
        if element is None or any(d is None for d in f.dims):
            return None
        dims = tuple(int(d) for d in f.dims)  # type: ignore[arg-type]
        if dims:
            if f.strides[-1] != element.itemsize or any(
                f.strides[i] != f.strides[i + 1] * dims[i + 1] for i in range(len(dims) - 1)
            ):
                return None
            element = np.dtype((element, dims))
        names.append(f.name)
        formats.append(element)
        offsets.append(f.offset)
    return np.dtype({"names": names, "formats": formats, "offsets": offsets, "itemsize": itemsize})


def struct_values(arr: np.ndarray, layout: BlockLayout, what: str, path: str | None) -> Any:
    """What a structured array gives a block: one record of the block's members, or one
    record an element of the block's one array of structs (`Particle particles[];` from
    records with pos, mass, vel, id). Each value is converted as a plain array is (refused
    where that loses values); a matrix field is [column][row], as records come out.
    InputError naming both where the fields are neither."""
    names = list(arr.dtype.names or ())
    fields = layout.fields
    one = fields[0] if len(fields) == 1 else None
    if one is not None and one.children and sorted(names) == sorted(c.name for c in one.children):
        if not one.dims:  # one struct: one record
            if arr.size != 1:
                raise InputError(f"{what}: {arr.size} records for one {one.struct}; give one",
                                 path=path)  # fmt: skip
            return {one.name: _member_values(arr.reshape(-1)[0], one.children, what, path)}
        value = arr.reshape(-1) if len(one.dims) == 1 else arr  # P items[2][3]: (2, 3) records
        return {one.name: _field_values(value, one, what, path)}
    block = [f.name for f in fields]
    if sorted(names) == sorted(block) and arr.size == 1:
        return _member_values(arr.reshape(-1)[0], fields, what, path)
    wanted = (f"the members of {one.struct} ({', '.join(c.name for c in one.children)}), one "
              "record an element" if one is not None and one.children else
              f"the block's members ({', '.join(block)}), one record")  # fmt: skip
    raise InputError(f"{what}: a structured array with fields {', '.join(names)}; give {wanted}",
                     path=path)  # fmt: skip


def _member_values(
    record: Any, fields: Sequence[Field], what: str, path: str | None
) -> dict[str, Any]:
    """One record (np.void) as the packer's values: per member, converted and checked."""
    out = {}
    for f in fields:
        try:
            value = record[f.name]
        except (KeyError, ValueError, IndexError):
            raise InputError(f"{what}: a record has no field {f.name!r}", path=path) from None
        out[f.name] = _field_values(value, f, f"{what}: {f.name}", path)
    return out


def _field_values(value: Any, f: Field, what: str, path: str | None) -> Any:
    if f.children:  # a struct, or an array of them: records all the way down
        arr = np.asarray(value)
        if arr.dtype.names is None:
            raise InputError(f"{what}: give records with the fields of {f.struct}", path=path)
        if arr.ndim == 0:
            return _member_values(arr[()], f.children, what, path)
        return [_field_values(v, dataclasses.replace(f, dims=f.dims[1:]), what, path)
                if arr.ndim > 1 else _member_values(v, f.children, what, path) for v in arr]  # fmt: skip
    t = f.type
    arr = np.asarray(value)
    if t is None or t.base not in _DTYPES or arr.dtype.names is not None:
        return value
    converted = _converted(arr, np.dtype(_DTYPES[t.base]), what, path)
    if t.is_matrix and converted.ndim >= 2:  # [column][row] -> the packer's (rows, columns)
        converted = np.swapaxes(converted, -1, -2)
    return converted


def block_records(layout: BlockLayout, raw: bytes) -> np.ndarray | None:
    """A block's bytes as records (see records_dtype): (N,) of the struct where the block is
    one array of structs (N: its length, or as many as the bytes hold when runtime-sized), (1,)
    of the block's members where none is runtime-sized; None where numpy has no such view."""
    fields = layout.fields
    one = fields[0] if len(fields) == 1 else None
    if one is not None and one.children and len(one.dims) == 1 and one.strides:
        rec = records_dtype(one.children, one.strides[0])
        if rec is None:
            return None
        n = one.dims[0] if one.dims[0] is not None else (len(raw) - one.offset) // one.strides[0]
        n = max(0, min(int(n), (len(raw) - one.offset) // one.strides[0]))
        return np.frombuffer(raw, rec, count=n, offset=one.offset).copy()
    # the data's end, not the size rounded up to 16: NVIDIA sizes `uint count; float total;` 8
    size = layout.size if len(raw) >= layout.size else (layout.min_size or layout.size)
    rec = records_dtype(fields, size)
    if rec is None or len(raw) < size:
        return None
    return np.frombuffer(raw, rec, count=1).copy()
