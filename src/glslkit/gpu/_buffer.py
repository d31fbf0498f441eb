"""Uniform and storage buffers packed by the layout engine, shared by programs at one binding."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from ..layout import BlockLayout
from ._resource import Resource

if TYPE_CHECKING:
    from ._context import Context


class BlockBuffer(Resource):
    """A GL buffer holding one block's bytes; bind it to effects by block name."""

    kind = "BlockBuffer"

    def __init__(
        self, context: Context, layout: BlockLayout, values: Mapping[str, Any] | None = None
    ):
        self.context = context
        self.layout = layout
        self.kind_of_block = layout.decl.kind
        data = layout.pack(values) if values is not None else None  # bad values fail before GL
        self.buffer = context.mgl.buffer(reserve=max(layout.size, 16))
        if data is not None:
            self.buffer.write(data)
        self._own(context, layout.name)

    @property
    def size(self) -> int:
        return self.buffer.size

    def update(self, values: Mapping[str, Any], *, partial: bool = False) -> None:
        self._alive()
        data = self.layout.pack(values, partial=partial)
        self.context._activate()
        if len(data) > self.buffer.size:
            self.buffer.orphan(len(data))
        self.buffer.write(data)

    def read(self) -> dict[str, Any]:
        self._alive()
        self.context._activate()
        self.context.mgl.memory_barrier()  # shader writes visible to the read
        return self.layout.unpack(self.buffer.read())

    def bind(self, binding: int) -> None:
        if self.kind_of_block == "buffer":
            self.buffer.bind_to_storage_buffer(binding)
        else:
            self.buffer.bind_to_uniform_block(binding)

    def _free(self) -> None:
        self.buffer.release()
