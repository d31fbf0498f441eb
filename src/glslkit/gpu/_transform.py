"""Transform feedback from buffer to buffer, on the GPU: the lecture-era way to simulate.

The vertex stage of an effect linked with `varyings=[...]` runs once per record of a source
Buffer (its attributes read in moderngl's layout notation, e.g. "4f 4f") and what it writes
to those varyings lands in a destination Buffer, with the rasterizer off. Two buffers taking
turns are a particle system with no readback; compute shaders do the same job today.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from typing import TYPE_CHECKING

import moderngl
import numpy as np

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
        """One pass: records 0..count-1 of `source` in, the varyings of each into `dest`.
        InputError for a count the source does not hold or the destination has no room for."""
        self._alive()
        source._alive()
        dest._alive()
        if source is dest:
            raise InputError("Transform.run: source and destination must be different buffers")
        if isinstance(count, bool) or not isinstance(count, int | np.integer) or count < 0:
            raise InputError(f"Transform.run: count {count!r}: a number of records, 0 or more")
        stride = _layout_bytes(self.layout)
        if stride and count * stride > source.size:
            raise InputError(f"Transform.run: {count} records of {stride} bytes ({self.layout!r}) "
                             f"need {count * stride} bytes; the source holds {source.size}")  # fmt: skip
        out = self._record_bytes()
        if out and count * out > dest.size:
            raise InputError(f"Transform.run: {count} records of {out} bytes of varyings need "
                             f"{count * out} bytes; the destination holds {dest.size}")  # fmt: skip
        ctx = self.context
        ctx._activate()
        entry = self._vaos.get(id(source))
        if entry is None or entry[0] is not source or source.released:
            try:
                vao = ctx.mgl.vertex_array(self.effect.program,
                                           [(source.buf, self.layout, *self.attributes)])  # fmt: skip
            except moderngl.Error as exc:
                raise InputError(f"Transform: layout {self.layout!r} does not fit the inputs "
                                 f"{', '.join(self.attributes)}: one format each, e.g. "
                                 f"{' '.join('4f' for _ in self.attributes)!r} ({exc})") from None  # fmt: skip
            self._vaos[id(source)] = (source, vao)
        else:
            vao = entry[1]
        self.effect._use_blocks()
        vao.transform(dest.buf, mode=moderngl.POINTS, vertices=count)
        ctx.state.forget()  # moderngl bound its own program and vertex array

    def _record_bytes(self) -> int:
        """Bytes the varyings of one record take (0 where a type is unknown)."""
        from ..glsltypes import GLSL_TYPES

        outs = (
            self.effect.declarations["vertex"].outputs
            if "vertex" in self.effect.declarations
            else {}
        )
        total = 0
        for name in self.effect.varyings:
            var = outs.get(name)
            t = GLSL_TYPES.get(var.glsl_type) if var is not None else None
            if t is None:
                return 0
            total += t.components * (8 if t.base == "double" else 4)
        return total

    def _free(self) -> None:
        for _, vao in self._vaos.values():
            vao.release()
        self._vaos.clear()


def _layout_bytes(layout: str) -> int:
    """Bytes a record takes in moderngl's layout notation ("4f 4f", "3f 2x4", "2i"); 0 where
    a token is not one glslkit reads (then moderngl checks it)."""
    total = 0
    for token in layout.split():
        m = re.fullmatch(r"(\d*)([fiux])(\d?)", token)
        if m is None or token.endswith("/i") or token.endswith("/v"):
            return 0
        n, kind, size = int(m.group(1) or 1), m.group(2), m.group(3)
        total += n * (int(size) if size else (1 if kind == "x" else 4))
    return total
