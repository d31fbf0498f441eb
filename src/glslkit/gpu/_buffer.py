"""Uniform and storage buffers packed by the layout engine, shared by programs at one binding."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from ..layout import BlockLayout
from ._resource import Resource

if TYPE_CHECKING:
    from ._context import Context


class BlockBuffer(Resource):
    """A GL buffer holding one block's bytes; bind it to effects by block name.

    It reads and writes in the block's own terms, members by name (`read()` gives a dict);
    a raw `Buffer` reads in the terms it was made with, bytes as a flat array of a dtype.
    Values are packed by glslkit's std140/std430 engine (or the driver's offsets for shared
    and packed blocks); a wrong value is an InputError naming the member, before any GL."""

    kind = "BlockBuffer"

    def __init__(
        self, context: Context, layout: BlockLayout, values: Mapping[str, Any] | None = None
    ):
        self.context = context
        self.layout = layout
        self.kind_of_block = layout.decl.kind
        data = layout.pack(values) if values is not None else None  # bad values fail before GL
        # a runtime-sized array packs as many elements as it was given: room for all of them
        self.buffer = context.mgl.buffer(reserve=len(data) if data else max(layout.size, 16))
        self.bound_size: int | None = None  # bytes bound (see _given), None: all of it
        if data is not None:
            self.buffer.write(data)
            self._given(data)
        self._own(context, layout.name)

    def _given(self, data: bytes) -> None:
        """A runtime-sized array given no elements still needs a buffer of some bytes: bind
        only the fixed part (at least 1 byte), so that length() is 0, not the padding's."""
        last = self.layout.fields[-1] if self.layout.fields else None
        runtime = last is not None and bool(last.dims) and last.dims[0] is None
        self.bound_size = max(len(data), 1) if runtime and len(data) < self.buffer.size else None

    @property
    def size(self) -> int:
        """Bytes on the GPU: the layout's size, at least 16."""
        return self.buffer.size

    def update(self, values: Mapping[str, Any], *, partial: bool = False) -> None:
        """Write `values` (member name -> value, nested dicts and lists for structs and arrays;
        matrices column-major) into the buffer, the whole block at once: a member not given is an
        error, or with `partial` written as zeros. InputError for a badly shaped member."""
        self._alive()
        data = self.layout.pack(values, partial=partial)
        self.context._activate()
        if len(data) > self.buffer.size:
            self.buffer.orphan(len(data))
        self.buffer.write(data)
        self._given(data)

    def read(self) -> dict[str, Any]:
        """Every member by name, as the GPU holds it now (shader writes made visible first):
        scalars as numbers, vectors and arrays as numpy arrays, structs as dicts."""
        self._alive()
        self.context._activate()
        self.context.mgl.memory_barrier()  # shader writes visible to the read
        return self.layout.unpack(self.buffer.read())

    def bind(self, binding: int, kind: str | None = None) -> None:
        """Bind at uniform-block or storage-block binding point `binding` (by the block's kind;
        `kind` is the block's as the effect sees it, the same)."""
        if self.kind_of_block == "buffer" and self.bound_size is not None:
            self.buffer.bind_to_storage_buffer(binding, size=self.bound_size)
        elif self.kind_of_block == "buffer":
            self.buffer.bind_to_storage_buffer(binding)
        else:
            self.buffer.bind_to_uniform_block(binding)

    def _free(self) -> None:
        self.buffer.release()
