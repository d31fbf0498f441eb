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


# GL_ARB_pipeline_statistics_query (core in GL 4.6): what each stage was asked to do
PIPELINE_STATISTICS = {
    "vertices_submitted": 0x82EE,
    "primitives_submitted": 0x82EF,
    "vertex_shader_invocations": 0x82F0,
    "tess_control_patches": 0x82F1,
    "tess_eval_invocations": 0x82F2,
    "geometry_shader_invocations": 0x887F,
    "geometry_primitives_emitted": 0x82F3,
    "fragment_shader_invocations": 0x82F4,
    "compute_shader_invocations": 0x82F5,
    "clipping_input_primitives": 0x82F6,
    "clipping_output_primitives": 0x82F7,
}


class PipelineStatistics:
    """Invocation counts of every stage around a block of GL calls (`counts` after the block;
    empty where the driver lacks GL_ARB_pipeline_statistics_query). Counts are the driver's
    and may include its own work (a vertex cache, a clipping pass); they are not exact
    invariants across drivers."""

    def __init__(self, context: object):
        self.gl = context.gl  # type: ignore[attr-defined]
        caps = context.caps  # type: ignore[attr-defined]
        self.supported = (
            caps.version >= (4, 6) or "GL_ARB_pipeline_statistics_query" in caps.extensions
        )
        n = len(PIPELINE_STATISTICS)
        self.ids = (ctypes.c_uint * n)()
        self.counts: dict[str, int] = {}
        if self.supported:
            self.gl.glGenQueries(n, self.ids)

    def __enter__(self) -> PipelineStatistics:
        if self.supported:
            for i, target in enumerate(PIPELINE_STATISTICS.values()):
                self.gl.glBeginQuery(target, self.ids[i])
        return self

    def __exit__(self, *exc: object) -> None:
        if not self.supported:
            return
        for target in PIPELINE_STATISTICS.values():
            self.gl.glEndQuery(target)
        for i, name in enumerate(PIPELINE_STATISTICS):
            v = ctypes.c_uint64(0)
            self.gl.glGetQueryObjectui64v(self.ids[i], GL_QUERY_RESULT, ctypes.byref(v))
            self.counts[name] = v.value
        self.gl.glDeleteQueries(len(PIPELINE_STATISTICS), self.ids)
