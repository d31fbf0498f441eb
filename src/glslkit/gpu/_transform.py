"""Transform feedback from buffer to buffer, on the GPU: the lecture-era way to simulate.

The vertex stage of an effect linked with `varyings=[...]` runs once per record of a source
Buffer (its attributes read in moderngl's layout notation, e.g. "4f 4f") and what it writes
to those varyings lands in a destination Buffer, with the rasterizer off. Two buffers taking
turns are a particle system with no readback; compute shaders do the same job today.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import moderngl

from ..errors import InputError
from ._resource import Resource

if TYPE_CHECKING:
    from ._context import Context
    from ._program import Effect
    from ._texture import Buffer


class Transform(Resource):
    """`run(source, dest, count)`: `count` records of `source` through the vertex stage into
    `dest`. Vertex arrays are made once per source buffer and kept."""

    kind = "Transform"

    def __init__(self, context: Context, effect: Effect, layout: str, attributes: Sequence[str]):
        if not effect.varyings:
            raise InputError(
                f"{effect.source.name}: link the effect with varyings=[...] to capture them "
                "(gpu.effect(path, varyings=['outPosition', ...]))"
            )
        if effect.has_tessellation or "geometry" in effect.source.stages:
            raise InputError(
                f"{effect.source.name}: Transform runs a vertex stage alone (use capture() "
                "for tessellation and geometry stages)"
            )
        missing = [a for a in attributes if a not in effect.attributes]
        if missing:
            raise InputError(
                f"{effect.source.name}: no active vertex input {missing[0]!r} "
                f"(inputs: {', '.join(effect.attributes) or 'none'})"
            )
        self.effect = effect
        self.layout = layout
        self.attributes = tuple(attributes)
        self._vaos: dict[int, tuple[Buffer, moderngl.VertexArray]] = {}
        self._own(context, f"{effect.source.name} ({layout})")

    def run(self, source: Buffer, dest: Buffer, count: int) -> None:
        """One pass: records 0..count-1 of `source` in, the varyings of each into `dest`."""
        self._alive()
        source._alive()
        dest._alive()
        if source is dest:
            raise InputError("Transform.run: source and destination must be different buffers")
        ctx = self.context
        ctx._activate()
        entry = self._vaos.get(id(source))
        if entry is None or entry[0] is not source or source.released:
            vao = ctx.mgl.vertex_array(self.effect.program,
                                       [(source.buf, self.layout, *self.attributes)])  # fmt: skip
            self._vaos[id(source)] = (source, vao)
        else:
            vao = entry[1]
        self.effect._use_blocks()
        vao.transform(dest.buf, mode=moderngl.POINTS, vertices=count)
        ctx.state.forget()  # moderngl bound its own program and vertex array

    def _free(self) -> None:
        for _, vao in self._vaos.values():
            vao.release()
        self._vaos.clear()
