"""Uniform and storage buffers packed by the layout engine, shared by programs at one binding."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from ..layout import BlockLayout

if TYPE_CHECKING:
    from ._context import Context


class BlockBuffer:
    """A GL buffer holding one block's bytes; bind it to effects by block name."""

    def __init__(
        self, context: Context, layout: BlockLayout, values: Mapping[str, Any] | None = None
    ):
        self.context = context
        self.layout = layout
        self.kind = layout.decl.kind
        self.buffer = context.mgl.buffer(reserve=max(layout.size, 16))
        self._key = context._track("BlockBuffer", layout.name, self)
        if values is not None:
            self.update(values)

    @property
    def size(self) -> int:
        return self.buffer.size

    def update(self, values: Mapping[str, Any], *, partial: bool = False) -> None:
        data = self.layout.pack(values, partial=partial)
        if len(data) > self.buffer.size:
            self.buffer.orphan(len(data))
        self.buffer.write(data)

    def read(self) -> dict[str, Any]:
        return self.layout.unpack(self.buffer.read())

    def bind(self, binding: int) -> None:
        if self.kind == "buffer":
            self.buffer.bind_to_storage_buffer(binding)
        else:
            self.buffer.bind_to_uniform_block(binding)

    def release(self) -> None:
        if self.buffer is not None:
            self.buffer.release()
            self.buffer = None  # type: ignore[assignment]
            self.context._untrack(self._key)

    def __enter__(self) -> BlockBuffer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()
