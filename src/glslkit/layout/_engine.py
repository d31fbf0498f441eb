"""std140 and std430 offsets from the GL 4.5 spec (section 7.6.2.2), and packing into bytes.

Vocabulary: N is the scalar size (4, or 8 for double). Base alignment of a scalar is N,
of vec2 2N, of vec3 and vec4 4N. A matrix is an array of its column vectors (row vectors
when row_major). In std140, arrays and structs round their alignment up to a vec4 (16);
std430 does not.
"""

from __future__ import annotations

import difflib
import itertools
import re
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from .._words import plural
from ..errors import LayoutError
from ..glsltypes import GLSL_TYPES, GlslType
from ._parse import BlockDecl, Declarations, MemberDecl


def _round(x: int, a: int) -> int:
    return (x + a - 1) // a * a


def _vec_align(n: int, scalar: int) -> int:
    return scalar * (1 if n == 1 else 2 if n == 2 else 4)


@dataclass(frozen=True)
class Field:
    """One member as laid out: offsets are from the block's start."""

    name: str
    type: GlslType | None  # None for a struct
    struct: str | None
    dims: tuple[int | None, ...]
    offset: int
    align: int
    size: int  # bytes, all array elements included (one element for a runtime array)
    strides: tuple[int, ...]  # per array dimension, outermost first
    element_size: int  # one element, without trailing array padding
    matrix_stride: int
    row_major: bool
    children: tuple[Field, ...] = ()  # a struct's members, offsets relative to one element
    content: int = (
        0  # bytes from `offset` to the end of the last byte of data (no trailing padding)
    )

    @property
    def array_stride(self) -> int:
        """Bytes between elements of the innermost array dimension; 0 for a member that is not an
        array."""
        return self.strides[-1] if self.strides else 0


@dataclass(frozen=True)
class Leaf:
    """A basic-typed member as the driver names it: 'Block.lights[1].color'."""

    name: str
    type: str
    offset: int
    array_size: int  # 1 for a non-array, 0 for a runtime-sized array
    array_stride: int
    matrix_stride: int
    row_major: bool
    size: int
    align: int


def dims_of(m: MemberDecl) -> tuple[int | None, ...]:
    """A member's array sizes as numbers (a size still given by name is resolved by now)."""
    return tuple(d if isinstance(d, int) or d is None else int(d) for d in m.dims)


class _Engine:
    def __init__(self, decls: Declarations, std: str):
        self.decls = decls
        self.std = std

    def element(
        self, m: MemberDecl, row_major: bool
    ) -> tuple[int, int, int, tuple[Field, ...], GlslType | None, int]:
        """(align, size, matrix_stride, children, type, content) of one element of `m`."""
        t = GLSL_TYPES.get(m.type_name)
        if t is None:
            struct = self.decls.structs.get(m.type_name)
            if struct is None:
                raise LayoutError(
                    f"'{m.name}': unknown type '{m.type_name}'", path=m.path, line=m.line
                )
            if not struct.members:
                raise LayoutError(
                    f"struct {struct.name} has no members (GLSL does not allow an empty struct)",
                    path=struct.path,
                    line=struct.line,
                )
            children, offset, align = [], 0, 0
            for c in struct.members:
                f = self.field(c, offset, row_major if c.row_major is None else c.row_major)
                children.append(f)
                offset = f.offset + f.size
                align = max(align, f.align)
            if self.std == "std140":
                align = _round(align, 16)
            content = max((c.offset + c.content for c in children), default=0)
            return align, _round(offset, align), 0, tuple(children), None, content
        if t.base in ("sampler", "image"):
            raise LayoutError(
                f"'{m.name}': {t.name} cannot be a block member", path=m.path, line=m.line
            )
        n = t.scalar_size
        if t.is_matrix:
            vec, count = (t.columns, t.rows) if row_major else (t.rows, t.columns)
            va = _vec_align(vec, n)
            if self.std == "std140":
                va = _round(va, 16)
            return va, va * count, va, (), t, va * (count - 1) + vec * n
        return _vec_align(t.rows, n), t.rows * n, 0, (), t, t.rows * n

    def field(self, m: MemberDecl, offset: int, row_major: bool, *,
              min_align: int | None = None) -> Field:  # fmt: skip
        """`m` laid out at the next offset from `offset`, honouring layout(offset=, align=)."""
        for d in m.dims:
            if isinstance(d, str):
                raise LayoutError(
                    f"'{m.name}': array size '{d}' is not a constant glslkit can evaluate",
                    path=m.path,
                    line=m.line,
                )
            if isinstance(d, int) and d < 1:
                raise LayoutError(
                    f"'{m.name}': array size {d} must be positive", path=m.path, line=m.line
                )
        align, size, mstride, children, t, content = self.element(m, row_major)
        esize = size
        strides: list[int] = []
        if m.dims:
            if self.std == "std140":
                align = _round(align, 16)
            stride = _round(size, align)
            dims = [d if isinstance(d, int) else None for d in m.dims]  # sizes resolved by now
            for d in reversed(dims):
                strides.insert(0, stride)
                stride *= d if d is not None else 1
            size = stride
            content += sum(((d or 1) - 1) * st for d, st in zip(dims, strides, strict=True))
        base = align
        for asked, what in ((m.align, "align"), (min_align if m.align is None else None, "align")):
            if asked is None:
                continue
            if asked < 1 or asked & (asked - 1):
                raise LayoutError(f"'{m.name}': layout({what} = {asked}) must be a power of 2",
                                  path=m.path, line=m.line)  # fmt: skip
            align = max(align, asked)
        start = offset
        if m.offset is not None:
            if m.offset % base:
                raise LayoutError(
                    f"'{m.name}': layout(offset = {m.offset}) is not a multiple of its base "
                    f"alignment {base}",
                    path=m.path,
                    line=m.line,
                )
            if m.offset < offset:
                raise LayoutError(
                    f"'{m.name}': layout(offset = {m.offset}) lies within the previous member "
                    f"(the next free offset is {offset})",
                    path=m.path,
                    line=m.line,
                )
            start = m.offset
        off = _round(start, align)
        return Field(m.name, t, m.type_name if t is None else None, dims_of(m), off, align, size,
                     tuple(strides), esize, mstride, bool(row_major and t is not None and t.is_matrix), children,
                     content)  # fmt: skip


@dataclass(frozen=True)
class BlockLayout:
    """A block's members laid out by std140 or std430, with pack/unpack."""

    decl: BlockDecl
    std: str
    fields: tuple[Field, ...]
    size: int  # the end of the data rounded up to 16: what Mesa reports, and a safe allocation
    min_size: int = 0  # the end of the last byte of data: the least any driver may report
    dropped: frozenset[str] = frozenset()  # members the driver optimised out (packed layout)

    def __repr__(self) -> str:
        tops = ", ".join(f.name for f in self.fields[:6]) + (
            ", ..." if len(self.fields) > 6 else ""
        )
        return f"<BlockLayout {self.name} {self.std}: {self.size} bytes; {tops}>"

    @property
    def name(self) -> str:
        """The block's name (the block name, not its instance name)."""
        return self.decl.name

    def leaves(self, *, every_element: bool = False) -> list[Leaf]:
        """Basic-typed members named as glGetProgramResourceName names them.

        For a buffer block the spec lists only the first element of a top-level array of
        aggregates; `every_element` lists them all (Mesa 22 does so for arrays of arrays).
        """
        prefix = f"{self.decl.name}." if self.decl.instance else ""
        out: list[Leaf] = []
        for f in self.fields:
            _leaves(
                f, prefix, 0, out, top_level_buffer=self.decl.kind == "buffer" and not every_element
            )
        return out

    # -- packing -----------------------------------------------------------------
    def pack(self, values: Mapping[str, Any] | np.ndarray, *, partial: bool = False) -> bytes:
        """Values by member name (nested dicts/lists for structs and arrays) -> the block's bytes
        (a runtime-sized array given: the fixed part and exactly its elements, none included)."""
        if isinstance(values, np.ndarray | np.void) and values.dtype.names:
            values = _from_structured(values)
        buf = bytearray(self.size)
        if self.dropped and isinstance(values, Mapping):
            values = {k: v for k, v in values.items() if k not in self.dropped}
        _pack_fields(self.fields, values, buf, 0, self.name, partial)
        last = self.fields[-1] if self.fields else None
        if (last is not None and last.dims and last.dims[0] is None and last.strides
                and isinstance(values, Mapping) and last.name in values):  # fmt: skip
            n = len(values[last.name])  # a runtime-sized array holds what it was given: no more
            return bytes(buf[: last.offset + n * last.strides[0]])
        return bytes(buf)

    def pack_paths(self, values: Mapping[str, Any], base: bytes | None = None) -> bytes:
        """Values by member path ('MVP', 'lights[1].color', 'weights') -> the block's bytes;
        members no path reaches stay zero (or as in `base`)."""
        buf = bytearray(base if base is not None else bytes(self.size))
        if len(buf) < self.size:
            buf.extend(bytes(self.size - len(buf)))
        for path, value in values.items():
            f, offset, dim = self._resolve(path)
            if dim < len(f.dims):
                _pack_array(f, dim, value, buf, offset, path, True)
            else:
                _pack_element(f, value, buf, offset, path, True)
        return bytes(buf)

    def _resolve(self, path: str) -> tuple[Field, int, int]:
        """(field, byte offset, array dimensions already indexed) of a member path."""

        tokens = re.findall(r"[A-Za-z_]\w*|\[\s*\d+\s*\]|\S", path)
        fields, offset, i = self.fields, 0, 0
        while i < len(tokens):
            name = tokens[i]
            by_name = {f.name: f for f in fields}
            if name not in by_name:
                close = difflib.get_close_matches(name, by_name, n=1)
                hint = f"; did you mean '{close[0]}'?" if close else ""
                raise LayoutError(
                    f"block '{self.name}' has no member '{path}'{hint} "
                    f"(members: {', '.join(by_name)})"
                )
            f = by_name[name]
            offset += f.offset
            i += 1
            dim = 0
            while i < len(tokens) and tokens[i].startswith("["):
                index = int(tokens[i].strip("[] "))
                if dim >= len(f.dims):
                    raise LayoutError(
                        f"'{path}': '{name}' has only {len(f.dims)} array dimension(s)"
                    )
                n = f.dims[dim]
                if n is not None and not 0 <= index < n:
                    raise LayoutError(f"'{path}': index {index} is outside {name}[{n}]")
                offset += index * f.strides[dim]
                dim += 1
                i += 1
            if i < len(tokens):
                if tokens[i] != "." or not f.children or dim != len(f.dims):
                    raise LayoutError(f"cannot read '{path}' as a path into block '{self.name}'")
                fields = f.children
                i += 1
                continue
            return f, offset, dim
        raise LayoutError(f"empty member path for block '{self.name}'")

    def unpack(self, data: bytes) -> dict[str, Any]:
        """The block's bytes -> values by member name, as pack() takes them: scalars, vectors as
        arrays, matrices as (rows, columns) arrays in math convention, arrays, dicts for structs
        (a runtime-sized array: every whole element the bytes hold, none included). LayoutError
        for fewer bytes than the block's fixed part."""
        last = self.fields[-1] if self.fields else None
        runtime = (
            last is not None and bool(last.dims) and last.dims[0] is None and bool(last.strides)
        )
        need = last.offset if runtime and last is not None else self.size
        if len(data) < need:
            raise LayoutError(f"block '{self.name}' needs {need} bytes, got {len(data)}")
        out = {}
        for f in self.fields:
            if f.dims and f.dims[0] is None and f.strides:  # runtime-sized: as many as there are
                n = max(0, (len(data) - f.offset) // f.strides[0])
                f = replace(f, dims=(n, *f.dims[1:]))
            out[f.name] = _unpack_field(f, data, 0)
        return out


def _leaves(f: Field, prefix: str, base: int, out: list[Leaf], top_level_buffer: bool) -> None:
    name = prefix + f.name
    dims = f.dims
    if f.type is not None:
        outer = dims[:-1]
        ranges = [
            range(1 if (top_level_buffer and i == 0) else (d or 1)) for i, d in enumerate(outer)
        ]
        for idx in itertools.product(*ranges):
            off = base + f.offset + sum(i * s for i, s in zip(idx, f.strides, strict=False))
            suffix = "".join(f"[{i}]" for i in idx) + ("[0]" if dims else "")
            count = 1 if not dims else (dims[-1] or 0)
            out.append(Leaf(name + suffix, f.type.name, off, count, f.array_stride, f.matrix_stride,
                            f.row_major, f.element_size, f.align))  # fmt: skip
        return
    ranges = [range(1 if (top_level_buffer and i == 0) else (d or 1)) for i, d in enumerate(dims)]
    for idx in itertools.product(*ranges):
        off = base + f.offset + sum(i * s for i, s in zip(idx, f.strides, strict=True))
        suffix = "".join(f"[{i}]" for i in idx)
        for c in f.children:
            _leaves(c, f"{name}{suffix}.", off, out, top_level_buffer=False)


def layout_block(decls: Declarations, block: BlockDecl, std: str | None = None) -> BlockLayout:
    """`block` laid out by `std` (default: its own layout) with the structs of `decls`: offsets
    and sizes in bytes. LayoutError for a shared or packed block (the driver's choice:
    Effect.block_layout reads it), an unknown type, a bad layout(offset/align), a runtime-sized
    array not last in a buffer block, or a block larger than any driver allows."""
    std = std or block.layout
    if std not in ("std140", "std430"):
        raise LayoutError(
            f"block '{block.name}' is layout({std}): its offsets are the driver's choice; "
            "use --verify (or Effect.block_layout) to read them, or declare it std140",
            path=block.path,
            line=block.line,
        )
    engine = _Engine(decls, std)
    if not block.members:
        raise LayoutError(f"block '{block.name}' has no members", path=block.path, line=block.line)
    fields, offset = [], 0
    for i, m in enumerate(block.members):
        if None in m.dims and (
            block.kind != "buffer" or i != len(block.members) - 1 or m.dims[0] is not None
        ):
            raise LayoutError(
                f"'{m.name}[]': only the last member of a buffer block may be runtime-sized",
                path=m.path,
                line=m.line,
            )
        row = block.row_major if m.row_major is None else m.row_major
        f = engine.field(m, offset, row, min_align=block.align)
        fields.append(f)
        offset = f.offset + f.size
    # The spec leaves the block's data size to the implementation (the minimum buffer size).
    # Mesa 22.3 reports the end of the last byte of data (trailing struct padding excluded)
    # rounded up to 16 in both layouts; NVIDIA 580 agrees for std140 and reports a std430
    # block ending in a vec2[] at 24 where Mesa says 32.
    end = max((f.offset + f.content for f in fields), default=0)
    if end > MAX_BLOCK_BYTES:
        raise LayoutError(
            f"block '{block.name}' would be {end:,} bytes; no driver allows a block over "
            f"{MAX_BLOCK_BYTES:,} (GL_MAX_SHADER_STORAGE_BLOCK_SIZE is 2^27 or more, "
            "GL_MAX_UNIFORM_BLOCK_SIZE about 64 KiB)",
            path=block.path,
            line=block.line,
        )
    return BlockLayout(block, std, tuple(fields), _round(end, 16), end)


MAX_BLOCK_BYTES = 1 << 31


# -- packing helpers ----------------------------------------------------------------

_NP = {
    "float": np.float32,
    "double": np.float64,
    "int": np.int32,
    "uint": np.uint32,
    "bool": np.uint32,
}


def _pack_fields(
    fields: tuple[Field, ...], values: Any, buf: bytearray, base: int, where: str, partial: bool
) -> None:
    if not isinstance(values, Mapping):
        raise LayoutError(
            f"'{where}' is a block or struct: give a dict of its members, not {type(values).__name__}"
        )
    names = {f.name for f in fields}
    for key in values:
        if key not in names:
            close = difflib.get_close_matches(key, names, n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            raise LayoutError(
                f"'{where}' has no member '{key}'{hint} (members: {', '.join(sorted(names))})"
            )
    for f in fields:
        path = f"{where}.{f.name}"
        if f.name not in values:
            if partial:
                continue
            raise LayoutError(f"member '{path}' is missing (pass partial=True to leave it zero)")
        _pack_value(f, values[f.name], buf, base + f.offset, path, partial)


def _pack_value(
    f: Field, value: Any, buf: bytearray, offset: int, path: str, partial: bool
) -> None:
    if f.dims:
        _pack_array(f, 0, value, buf, offset, path, partial)
    else:
        _pack_element(f, value, buf, offset, path, partial)


def _pack_array(
    f: Field, dim: int, value: Any, buf: bytearray, offset: int, path: str, partial: bool
) -> None:
    n = f.dims[dim]
    items = list(value) if not isinstance(value, np.ndarray) else list(value)
    if n is not None and len(items) != n:
        raise LayoutError(f"'{path}' is an array of {n}; got {len(items)} element(s)")
    if n is None and offset + len(items) * f.strides[dim] > len(buf):
        buf.extend(bytes(offset + len(items) * f.strides[dim] - len(buf)))
    for i, item in enumerate(items):
        at = offset + i * f.strides[dim]
        if dim + 1 < len(f.dims):
            _pack_array(f, dim + 1, item, buf, at, f"{path}[{i}]", partial)
        else:
            _pack_element(f, item, buf, at, f"{path}[{i}]", partial)


def _pack_element(
    f: Field, value: Any, buf: bytearray, offset: int, path: str, partial: bool
) -> None:
    if f.type is None:
        if isinstance(value, np.void) and value.dtype.names:
            value = _from_structured(value)
        _pack_fields(f.children, value, buf, offset, path, partial)
        return
    t = f.type
    try:
        arr = np.asarray(value, dtype=np.float64 if t.base in ("float", "double") else np.int64)
    except (TypeError, ValueError):
        raise LayoutError(f"'{path}' is {t.name}; cannot read {value!r} as numbers") from None
    dtype = _NP[t.base]
    if t.is_matrix:
        if arr.shape != (t.rows, t.columns):
            if arr.size != t.components:
                raise LayoutError(
                    f"'{path}' is {t.name} ({t.rows}x{t.columns}); got shape {arr.shape}"
                )
            arr = arr.reshape(t.columns, t.rows).T  # a flat list is column-major, as in GLSL
        vectors = arr if f.row_major else arr.T  # rows, or columns
        for i, vec in enumerate(vectors):
            data = vec.astype(dtype).tobytes()
            buf[offset + i * f.matrix_stride : offset + i * f.matrix_stride + len(data)] = data
        return
    if arr.size != t.rows:
        raise LayoutError(
            f"'{path}' is {t.name} ({plural(t.rows, 'component')}); got {plural(arr.size, 'value')}"
        )
    if t.base == "bool":
        arr = (arr != 0).astype(np.int64)
    data = arr.reshape(-1).astype(dtype).tobytes()
    buf[offset : offset + len(data)] = data


def _unpack_field(f: Field, data: bytes, base: int) -> Any:
    offset = base + f.offset
    if not f.dims:
        return _unpack_element(f, data, offset)
    shape = [1 if d is None else d for d in f.dims]

    def rec(dim: int, at: int) -> Any:
        if dim == len(shape):
            return _unpack_element(f, data, at)
        return [rec(dim + 1, at + i * f.strides[dim]) for i in range(shape[dim])]

    out = rec(0, offset)
    if f.type is None:
        return out
    if 0 in shape:  # an empty runtime array: still its element's type and shape
        t = f.type
        inner = (t.rows, t.columns) if t.is_matrix else ((t.rows,) if t.rows > 1 else ())
        return np.zeros((*shape, *inner), bool if t.base == "bool" else _NP[t.base])
    return np.array(out)


def _unpack_element(f: Field, data: bytes, offset: int) -> Any:
    if f.type is None:
        return {c.name: _unpack_field(c, data, offset) for c in f.children}
    t = f.type
    dtype = _NP[t.base]
    if t.is_matrix:
        count, vec = (t.rows, t.columns) if f.row_major else (t.columns, t.rows)
        vecs = [np.frombuffer(data, dtype, vec, offset + i * f.matrix_stride) for i in range(count)]
        m = np.array(vecs)
        return m if f.row_major else m.T
    v = np.frombuffer(data, dtype, t.rows, offset).copy()
    if t.base == "bool":
        v = v != 0
    return v[0] if t.rows == 1 else v


def _from_structured(value: np.ndarray | np.void) -> dict[str, Any]:
    return {name: value[name] for name in value.dtype.names}  # type: ignore[union-attr]


def driver_layout(structure: BlockLayout, members: Mapping[str, Any], size: int) -> BlockLayout:
    """`structure`'s members at the offsets a driver reported (for shared and packed blocks).

    `members` maps the driver's names ('B.lights[0].color') to objects with offset,
    array_stride, matrix_stride and row_major; members the driver dropped (packed) are left
    out, so packing them is skipped.
    """
    prefix = f"{structure.decl.name}." if structure.decl.instance else ""
    kept = {f.name: _relayout(f, prefix, members, 0) for f in structure.fields}
    fields = tuple(f for f in kept.values() if f is not None)
    dropped = frozenset(name for name, f in kept.items() if f is None)
    return BlockLayout(structure.decl, structure.decl.layout, fields, size, size, dropped)


def _first_leaf(f: Field, name: str, members: Mapping[str, Any], index: str | None = None) -> Any:
    """The driver's entry for element `index` (default the first) of the basic-typed `f`,
    named `name`; None if the driver dropped it."""
    return members.get(name + (index if index is not None else "[0]" * len(f.dims)))


def _relayout(f: Field, prefix: str, members: Mapping[str, Any], base: int) -> Field | None:
    name = prefix + f.name
    if f.type is None:
        return _restruct(f, name, members, base)
    first = _first_leaf(f, name, members)
    if first is None:
        return None  # optimised out (packed layout)
    offset = first.offset - base
    strides = list(f.strides)
    for d in range(len(f.dims)):
        if (f.dims[d] or 1) < 2:
            continue
        idx = ["[0]"] * len(f.dims)
        idx[d] = "[1]"
        if d == len(f.dims) - 1:
            strides[d] = first.array_stride
            continue
        second = _first_leaf(f, name, members, "".join(idx))
        if second is not None:
            strides[d] = second.offset - first.offset
    return Field(f.name, f.type, None, f.dims, offset, f.align, f.size, tuple(strides), f.element_size,
                 first.matrix_stride, bool(first.row_major), (), f.content)  # fmt: skip


def _restruct(f: Field, name: str, members: Mapping[str, Any], base: int) -> Field | None:
    """A struct member (or array of structs) at the driver's offsets. A packed layout may keep
    a member in one element and drop it in another (NVIDIA keeps `lights[1].pos` and drops
    `lights[0].pos` where only the first is read), so each element's start comes from
    whichever of its leaves the driver kept, and each child from the first element that has
    it; None where the driver dropped every element."""
    inner: list[Leaf] = []
    for c in f.children:
        _leaves(c, "", 0, inner, top_level_buffer=False)
    ranges = [range(d or 1) for d in f.dims]  # a runtime-sized array: its first element
    known: dict[tuple[int, ...], int | None] = {}

    def start(idx: tuple[int, ...]) -> int | None:  # element idx's start, from what it kept
        if idx not in known:
            element = name + "".join(f"[{i}]" for i in idx)
            kept = [members[f"{element}.{leaf.name}"].offset - leaf.offset
                    for leaf in inner if f"{element}.{leaf.name}" in members]  # fmt: skip
            known[idx] = min(kept) if kept else None
        return known[idx]

    def present() -> Iterator[tuple[tuple[int, ...], int]]:  # elements in order, while asked
        for idx in itertools.product(*ranges):
            at = start(idx)
            if at is not None:
                yield idx, at

    first = next(present(), None)
    if first is None:
        return None  # optimised out (packed layout)
    strides = list(f.strides)
    zero = (0,) * len(f.dims)
    for d in range(len(f.dims)):
        one = tuple(1 if k == d else 0 for k in range(len(f.dims)))
        a, b = (start(zero), start(one)) if (f.dims[d] or 1) > 1 else (None, None)
        if a is not None and b is not None:
            strides[d] = b - a
    offset = first[1] - sum(i * s for i, s in zip(first[0], strides, strict=True))  # element 0
    children = []
    for c in f.children:  # each from the first element that kept it (element 0, mostly)
        for idx, at in present():
            child = _relayout(c, name + "".join(f"[{i}]" for i in idx) + ".", members, at)
            if child is not None:
                children.append(child)
                break
    # children are relative to the element's start
    return Field(f.name, None, f.struct, f.dims, offset - base, f.align, f.size, tuple(strides), f.element_size, 0, False,
                 tuple(children), f.content)  # fmt: skip
