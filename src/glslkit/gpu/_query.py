"""GL queries with 64-bit results (moderngl reads 32 bits: timers wrap at 4.3 s)."""

from __future__ import annotations

import ctypes
import weakref
from collections.abc import Callable
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ._gl import GL

GL_PRIMITIVES_GENERATED = 0x8C87
GL_TIME_ELAPSED = 0x88BF
GL_QUERY_RESULT = 0x8866


class DrawStats:
    """What one draw produced: primitives out of the last vertex stage (GL_PRIMITIVES_
    GENERATED) and GPU time in ns (GL_TIME_ELAPSED; not meaningful on llvmpipe), the mode,
    vertices (or indices) a copy, instances and patch size.

    A draw does not wait for its counts: `primitives` and `gpu_ns` are read from the GPU the
    first time either is asked for (that read waits for the draw to finish)."""

    __slots__ = ("__weakref__", "_gpu_ns", "_pending", "_primitives", "instances", "mode",
                 "notes", "patch_vertices", "vertices")  # fmt: skip

    def __init__(self, primitives: int, gpu_ns: int, mode: str, vertices: int, instances: int,
                 patch_vertices: int | None, notes: tuple[str, ...] = (), *,
                 pending: tuple[QueryRing, int] | None = None):  # fmt: skip
        self._primitives, self._gpu_ns = primitives, gpu_ns
        self.mode, self.vertices, self.instances = mode, vertices, instances
        self.patch_vertices, self.notes = patch_vertices, notes
        self._pending = pending

    def _resolve(self) -> None:
        if self._pending is not None:
            ring, slot = self._pending
            self._pending = None
            self._primitives, self._gpu_ns = ring.read(slot)

    @property
    def primitives(self) -> int:
        """Primitives out of the last vertex-processing stage (GL_PRIMITIVES_GENERATED); the
        first read of it or gpu_ns waits for the draw."""
        self._resolve()
        return self._primitives

    @property
    def gpu_ns(self) -> int:
        """GPU time of the draw in nanoseconds (GL_TIME_ELAPSED; not meaningful on llvmpipe, see
        Caps.timer_trustworthy); the first read of it or primitives waits for the draw."""
        self._resolve()
        return self._gpu_ns

    @property
    def gpu_ms(self) -> float:
        """gpu_ns in milliseconds."""
        return self.gpu_ns / 1e6

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, DrawStats):
            return NotImplemented
        return (self.primitives, self.gpu_ns, self.mode, self.vertices, self.instances,
                self.patch_vertices, self.notes) == (other.primitives, other.gpu_ns, other.mode,
                other.vertices, other.instances, other.patch_vertices, other.notes)  # fmt: skip

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return (f"DrawStats(primitives={self.primitives}, gpu_ns={self.gpu_ns}, mode={self.mode!r}, "
                f"vertices={self.vertices}, instances={self.instances})")  # fmt: skip


class QueryRing:
    """Primitives-generated and time-elapsed query pairs reused round a ring, so that a draw
    with counts neither makes GL objects nor waits: its DrawStats reads the pair when asked.
    A pair about to be reused first hands its result to the stats that still hold it."""

    def __init__(self, gl: GL, size: int = 1024, activate: Callable[[], None] | None = None):
        self.gl, self.size = gl, size
        self.activate = activate  # makes the ring's context current: a stats read later,
        # with another context current, would ask that context about names it does not have
        self.ids = (ctypes.c_uint * (2 * size))()
        gl.glGenQueries(2 * size, self.ids)
        self.owners: list[weakref.ref[DrawStats] | None] = [None] * size  # who still wants a result
        self.next = 0

    def begin(self) -> int:
        slot = self.next
        self.next = (slot + 1) % self.size
        ref = self.owners[slot]
        owner = ref() if ref is not None else None
        if (
            owner is not None
        ):  # still held: it gets its result now (16 draws on, no wait in practice)
            owner._resolve()
        self.owners[slot] = None
        self.gl.glBeginQuery(GL_PRIMITIVES_GENERATED, self.ids[2 * slot])
        self.gl.glBeginQuery(GL_TIME_ELAPSED, self.ids[2 * slot + 1])
        return slot

    def end(self, slot: int, stats: DrawStats) -> None:
        self.gl.glEndQuery(GL_TIME_ELAPSED)
        self.gl.glEndQuery(GL_PRIMITIVES_GENERATED)
        self.owners[slot] = weakref.ref(stats)

    def read(self, slot: int) -> tuple[int, int]:
        if self.activate is not None:
            self.activate()
        values = []
        for i in (2 * slot, 2 * slot + 1):
            v = ctypes.c_uint64(0)
            self.gl.glGetQueryObjectui64v(self.ids[i], GL_QUERY_RESULT, ctypes.byref(v))
            values.append(v.value)
        if self.owners[slot] is not None:
            self.owners[slot] = None
        return values[0], values[1]

    def release(self) -> None:
        """Every pending result read (so no stats is left without one), then the queries freed."""
        for ref in self.owners:
            owner = ref() if ref is not None else None
            if owner is not None:
                owner._resolve()
        self.gl.glDeleteQueries(2 * self.size, self.ids)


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
        self.context = context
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
        """Start counting. InputError inside another `pipeline_statistics()` of the same
        context: GL runs one query of each kind at a time (the inner one would count 0)."""
        if getattr(self.context, "_counting", False):
            from ..errors import InputError

            raise InputError("pipeline_statistics() inside another: GL counts with one query of "
                             "each kind at a time; end the outer block first")  # fmt: skip
        self.context._counting = True  # type: ignore[attr-defined]
        if self.supported:
            for i, target in enumerate(PIPELINE_STATISTICS.values()):
                self.gl.glBeginQuery(target, self.ids[i])
        return self

    def __exit__(self, *exc: object) -> None:
        self.context._counting = False  # type: ignore[attr-defined]
        if not self.supported:
            return
        for target in PIPELINE_STATISTICS.values():
            self.gl.glEndQuery(target)
        for i, name in enumerate(PIPELINE_STATISTICS):
            v = ctypes.c_uint64(0)
            self.gl.glGetQueryObjectui64v(self.ids[i], GL_QUERY_RESULT, ctypes.byref(v))
            self.counts[name] = v.value
        self.gl.glDeleteQueries(len(PIPELINE_STATISTICS), self.ids)
