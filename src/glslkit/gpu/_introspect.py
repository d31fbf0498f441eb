"""What the driver says about a linked program's blocks: sizes and every member's offsets."""

from __future__ import annotations

import ctypes
from dataclasses import dataclass
from typing import TYPE_CHECKING

from ..glsltypes import glsl_type

if TYPE_CHECKING:
    from ._gl import GL

GL_UNIFORM = 0x92E1
GL_UNIFORM_BLOCK = 0x92E2
GL_BUFFER_VARIABLE = 0x92E5
GL_SHADER_STORAGE_BLOCK = 0x92E6
GL_ACTIVE_RESOURCES = 0x92F5
GL_TYPE, GL_ARRAY_SIZE, GL_OFFSET, GL_BLOCK_INDEX = 0x92FA, 0x92FB, 0x92FC, 0x92FD
GL_ARRAY_STRIDE, GL_MATRIX_STRIDE, GL_IS_ROW_MAJOR = 0x92FE, 0x92FF, 0x9300
GL_TOP_LEVEL_ARRAY_SIZE, GL_TOP_LEVEL_ARRAY_STRIDE = 0x930C, 0x930D
GL_BUFFER_BINDING, GL_BUFFER_DATA_SIZE = 0x9302, 0x9303


@dataclass(frozen=True)
class DriverMember:
    name: str
    type: str
    offset: int
    array_size: int
    array_stride: int
    matrix_stride: int
    row_major: bool
    top_level_stride: int = 0


@dataclass(frozen=True)
class DriverBlock:
    kind: str  # "uniform" | "buffer"
    name: str
    size: int
    binding: int
    members: dict[str, DriverMember]


def _name(gl: GL, prog: int, iface: int, index: int) -> str:
    buf = ctypes.create_string_buffer(1024)
    gl.glGetProgramResourceName(prog, iface, index, 1024, None, buf)
    return buf.value.decode()


def _props(gl: GL, prog: int, iface: int, index: int, props: list[int]) -> list[int]:
    p = (ctypes.c_uint * len(props))(*props)
    out = (ctypes.c_int * len(props))()
    gl.glGetProgramResourceiv(prog, iface, index, len(props), p, len(props), None, out)
    return list(out)


def _count(gl: GL, prog: int, iface: int) -> int:
    n = ctypes.c_int(0)
    gl.glGetProgramInterfaceiv(prog, iface, GL_ACTIVE_RESOURCES, ctypes.byref(n))
    return n.value


def driver_blocks(gl: GL, prog: int) -> dict[str, DriverBlock]:
    """Every active uniform and shader-storage block of a linked program, as the driver laid it out."""
    out: dict[str, DriverBlock] = {}
    for kind, block_iface, var_iface in (
        ("uniform", GL_UNIFORM_BLOCK, GL_UNIFORM),
        ("buffer", GL_SHADER_STORAGE_BLOCK, GL_BUFFER_VARIABLE),
    ):
        names = []
        for i in range(_count(gl, prog, block_iface)):
            name = _name(gl, prog, block_iface, i)
            size, binding = _props(
                gl, prog, block_iface, i, [GL_BUFFER_DATA_SIZE, GL_BUFFER_BINDING]
            )
            names.append(name)
            out[name] = DriverBlock(kind, name, size, binding, {})
        props = [
            GL_TYPE,
            GL_ARRAY_SIZE,
            GL_OFFSET,
            GL_BLOCK_INDEX,
            GL_ARRAY_STRIDE,
            GL_MATRIX_STRIDE,
            GL_IS_ROW_MAJOR,
        ]
        if kind == "buffer":
            props.append(GL_TOP_LEVEL_ARRAY_STRIDE)
        for i in range(_count(gl, prog, var_iface)):
            v = _props(gl, prog, var_iface, i, props)
            if v[3] < 0:
                continue  # a default-block uniform
            name = _name(gl, prog, var_iface, i)
            block = out[names[v[3]]]
            block.members[name] = DriverMember(
                name,
                glsl_type(v[0]).name,
                v[2],
                v[1],
                v[4],
                v[5],
                bool(v[6]),
                v[7] if kind == "buffer" else 0,
            )
    return out
