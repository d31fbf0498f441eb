"""Atomic counters (`layout(binding = B, offset = O) uniform atomic_uint n;`): moderngl lists
none, so they are found here through GL's program queries. Each counter buffer binding gets a
zeroed buffer of the size the program needs, bound before every draw or dispatch; the values
are read by name afterwards (`fx.counters()`), and `fx.reset_counters()` zeroes them.
"""

from __future__ import annotations

import ctypes
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from ._program import Effect

GL_ACTIVE_ATOMIC_COUNTER_BUFFERS = 0x92D9
GL_ATOMIC_COUNTER_BUFFER_BINDING = 0x92C1
GL_ATOMIC_COUNTER_BUFFER_DATA_SIZE = 0x92C4
GL_ATOMIC_COUNTER_BUFFER = 0x92C0
GL_UNIFORM = 0x92E1
GL_ACTIVE_RESOURCES = 0x92F5
GL_TYPE = 0x92FA
GL_ARRAY_SIZE = 0x92FB
GL_OFFSET = 0x92FC
GL_ATOMIC_COUNTER_BUFFER_INDEX = 0x9301
GL_UNSIGNED_INT_ATOMIC_COUNTER = 0x92DB


class Counters:
    """The program's atomic counters: name -> (binding, byte offset, array length), and a
    buffer per binding. Raises nothing: a program without counters has an empty one."""

    def __init__(self, effect: Effect):
        self.effect = effect
        gl, prog = effect.context.gl, effect.program.glo
        n = ctypes.c_int(0)
        gl.glGetProgramiv(prog, GL_ACTIVE_ATOMIC_COUNTER_BUFFERS, ctypes.byref(n))
        self.sizes: dict[int, int] = {}  # binding -> bytes
        index_binding: dict[int, int] = {}
        for i in range(n.value):
            where, size = ctypes.c_int(0), ctypes.c_int(0)
            gl.glGetActiveAtomicCounterBufferiv(
                prog, i, GL_ATOMIC_COUNTER_BUFFER_BINDING, ctypes.byref(where)
            )
            gl.glGetActiveAtomicCounterBufferiv(
                prog, i, GL_ATOMIC_COUNTER_BUFFER_DATA_SIZE, ctypes.byref(size)
            )
            index_binding[i] = where.value
            self.sizes[where.value] = max(self.sizes.get(where.value, 0), size.value, 4)
        self.names: dict[str, tuple[int, int, int]] = {}
        if n.value:
            self._find_names(index_binding)
        self.buffers: dict[int, Any] = {}
        for binding, nbytes in self.sizes.items():
            self.buffers[binding] = effect.context.mgl.buffer(reserve=nbytes)
        self.reset()

    def _find_names(self, index_binding: dict[int, int]) -> None:
        gl, prog = self.effect.context.gl, self.effect.program.glo
        count = ctypes.c_int(0)
        gl.glGetProgramInterfaceiv(prog, GL_UNIFORM, GL_ACTIVE_RESOURCES, ctypes.byref(count))
        props = (ctypes.c_uint * 4)(
            GL_TYPE, GL_ARRAY_SIZE, GL_OFFSET, GL_ATOMIC_COUNTER_BUFFER_INDEX
        )
        for i in range(count.value):
            values = (ctypes.c_int * 4)()
            gl.glGetProgramResourceiv(prog, GL_UNIFORM, i, 4, props, 4, None, values)
            if values[0] != GL_UNSIGNED_INT_ATOMIC_COUNTER:
                continue
            buf = ctypes.create_string_buffer(256)
            gl.glGetProgramResourceName(prog, GL_UNIFORM, i, 256, None, buf)
            name = buf.value.decode().removesuffix("[0]")
            self.names[name] = (index_binding.get(values[3], 0), values[2], max(1, values[1]))

    def __bool__(self) -> bool:
        return bool(self.buffers)

    def bind(self) -> None:
        """Each counter buffer at its binding (before a draw or dispatch)."""
        gl = self.effect.context.gl
        for binding, buf in self.buffers.items():
            gl.glBindBufferBase(GL_ATOMIC_COUNTER_BUFFER, binding, buf.glo)

    def reset(self) -> None:
        """Every counter back to 0."""
        for binding, buf in self.buffers.items():
            buf.write(bytes(self.sizes[binding]))

    def read(self) -> dict[str, int | list[int]]:
        """Each counter's value now (an array of counters as a list), by name."""
        self.effect.context.mgl.memory_barrier()
        words = {b: np.frombuffer(buf.read(), np.uint32) for b, buf in self.buffers.items()}
        out: dict[str, int | list[int]] = {}
        for name, (binding, offset, length) in self.names.items():
            vals = [int(v) for v in words[binding][offset // 4 : offset // 4 + length]]
            out[name] = vals[0] if length == 1 else vals
        return out

    def release(self) -> None:
        for buf in self.buffers.values():
            buf.release()
        self.buffers.clear()
