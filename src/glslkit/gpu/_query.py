"""GL queries with 64-bit results (moderngl reads 32 bits: timers wrap at 4.3 s)."""

from __future__ import annotations

import ctypes
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ._gl import GL

GL_PRIMITIVES_GENERATED = 0x8C87
GL_TIME_ELAPSED = 0x88BF
GL_QUERY_RESULT = 0x8866


@dataclass(frozen=True)
class DrawStats:
    """What one draw produced: primitives out of the last vertex stage, GPU time."""

    primitives: int
    gpu_ns: int
    mode: str
    vertices: int
    instances: int
    patch_vertices: int | None
    notes: tuple[str, ...] = ()

    @property
    def gpu_ms(self) -> float:
        return self.gpu_ns / 1e6


class Queries:
    """Primitives-generated and time-elapsed around a block of GL calls."""

    def __init__(self, gl: GL):
        self.gl = gl
        self.ids = (ctypes.c_uint * 2)()
        gl.glGenQueries(2, self.ids)

    def __enter__(self) -> Queries:
        self.gl.glBeginQuery(GL_PRIMITIVES_GENERATED, self.ids[0])
        self.gl.glBeginQuery(GL_TIME_ELAPSED, self.ids[1])
        return self

    def __exit__(self, *exc: object) -> None:
        self.gl.glEndQuery(GL_TIME_ELAPSED)
        self.gl.glEndQuery(GL_PRIMITIVES_GENERATED)
        values = []
        for i in range(2):
            v = ctypes.c_uint64(0)
            self.gl.glGetQueryObjectui64v(self.ids[i], GL_QUERY_RESULT, ctypes.byref(v))
            values.append(v.value)
        self.gl.glDeleteQueries(2, self.ids)
        self.primitives, self.elapsed_ns = values
