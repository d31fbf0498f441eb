"""What the driver says about a linked program's blocks: sizes and every member's offsets."""

from __future__ import annotations

import ctypes
import dataclasses
import re
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from ..errors import LayoutError
from ..glsltypes import glsl_type
from ..source import split_lines
from ..source._stage import INJECTED, EffectSource, StageSource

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
GL_UNSIGNED_INT_ATOMIC_COUNTER = 0x92DB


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
    index: int = 0  # the block's index in its interface (for glUniformBlockBinding)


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


# GL_REFERENCED_BY_{VERTEX, TESS_CONTROL, TESS_EVALUATION, GEOMETRY, FRAGMENT}_SHADER
_REFERENCED_BY = [0x9306, 0x9307, 0x9308, 0x9309, 0x930A]


def fragment_only(gl: GL, prog: int) -> frozenset[str]:
    """The active uniforms (arrays by their name without [0]) that only the fragment shader
    reads, as the driver reports them: what a capture, which discards the rasterizer, never
    needs."""
    out = set()
    for i in range(_count(gl, prog, GL_UNIFORM)):
        *before, frag = _props(gl, prog, GL_UNIFORM, i, _REFERENCED_BY)
        if frag and not any(before):
            out.add(_name(gl, prog, GL_UNIFORM, i).removesuffix("[0]"))
    return frozenset(out)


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
            out[name] = DriverBlock(kind, name, size, binding, {}, i)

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
            if v[3] < 0 or v[3] >= len(names) or v[0] == GL_UNSIGNED_INT_ATOMIC_COUNTER:
                continue  # a default-block uniform; an atomic counter (NVIDIA gives those its
                # atomic-counter buffer's index as their block)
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


# -- verifying glslkit's layouts against the driver -----------------------------------------


def compare_layout(ours: Any, driver: DriverBlock, *, exact_size: bool) -> list[str]:
    """Every difference between glslkit's layout of a block and the driver's: size, member
    names, offsets, strides, majorness, array sizes, types. Empty when they agree."""
    out: list[str] = []
    name = driver.name
    if exact_size:
        if driver.size != ours.size:
            out.append(f"{name}: size {ours.size}, driver {driver.size}")
    elif not ours.min_size <= driver.size <= ours.size:
        out.append(f"{name}: size {ours.min_size}..{ours.size}, driver {driver.size}")
    leaves = _leaves_named(ours, driver, every=True)
    if driver.kind == "uniform" and ours.std == "std140":
        for missing in sorted(set(leaves) - set(driver.members)):
            out.append(f"{missing}: listed by glslkit, not reported by the driver")
    for mname in driver.members:
        if mname not in leaves:
            out.append(f"{mname}: reported by the driver, not by glslkit")
    out += [f"{m}: {what} {a}, driver {b}" for m, what, a, b in member_differences(ours, driver)]
    return out


def _leaves_named(ours: Any, driver: DriverBlock, every: bool = False) -> dict[str, Any]:
    """glslkit's leaves of a block by name: a buffer block's first elements of its top-level
    arrays, as the spec has drivers list them; every element where `every`, or where the
    driver names more (Mesa 22 lists arrays of arrays whole)."""
    leaves = {} if every else {leaf.name: leaf for leaf in ours.leaves()}
    if every or not set(driver.members) <= set(leaves):
        leaves = {leaf.name: leaf for leaf in ours.leaves(every_element=driver.kind == "buffer")}
    return leaves


def member_differences(ours: Any, driver: DriverBlock) -> list[tuple[str, str, Any, Any]]:
    """(member, what, glslkit's, the driver's) for each member both name whose offset, array
    or matrix stride, majorness, array size or type differ; in the driver's order."""
    leaves = _leaves_named(ours, driver)
    out = []
    for mname, dm in driver.members.items():
        lf = leaves.get(mname)
        if lf is None:
            continue
        for what, a, b in (("offset", lf.offset, dm.offset), ("array stride", lf.array_stride, dm.array_stride),
                           ("matrix stride", lf.matrix_stride, dm.matrix_stride),
                           ("row_major", lf.row_major, dm.row_major), ("array size", lf.array_size, dm.array_size),
                           ("type", lf.type, dm.type)):  # fmt: skip
            if a != b:
                out.append((mname, what, a, b))
    return out


def _probe_use(layout: Any) -> str:
    """Statements that make the block active: read (or, for writeonly, write) its first member;
    for a packed block every element of every member, so the driver drops none of them (what
    it lays out then is the block with every member in use)."""
    decl = layout.decl
    leaves = layout.leaves() if decl.layout == "packed" else layout.leaves()[:1]
    out = []
    for leaf in leaves:
        path = leaf.name
        if decl.instance:
            inst = decl.instance + "[0]" * len(decl.instance_dims)
            path = inst + path[len(decl.name) :]
        use = (f"{path} = {leaf.type}(0);" if "writeonly" in decl.memory
               else f"if ({path} != {leaf.type}(0)) k += 1.0;")  # fmt: skip
        if leaf.array_size > 1 and path.endswith("[0]"):  # an array: every element, by a loop
            each = use.replace(path, f"{path[:-3]}[_gk_i]")
            use = f"for (int _gk_i = 0; _gk_i < {leaf.array_size}; ++_gk_i) {{ {each} }}"
        out.append(use)
    return " ".join(out)


def _declare(decls: Any, layout: Any, std: str) -> str:
    """A block re-declared with another layout qualifier (for --std140/--std430 overrides)."""
    d = layout.decl

    def member(m: Any) -> str:
        q = []
        if m.row_major is not None:
            q.append("row_major" if m.row_major else "column_major")
        if m.offset is not None:
            q.append(f"offset = {m.offset}")
        if m.align is not None:
            q.append(f"align = {m.align}")
        lay = f"layout({', '.join(q)}) " if q else ""
        dims = "".join(f"[{x}]" if x is not None else "[]" for x in m.dims)
        return f"{lay}{m.type_name} {m.name}{dims};"

    quals = (
        [std] + (["row_major"] if d.row_major else []) + ([f"align = {d.align}"] if d.align else [])
    )
    memory = " ".join(sorted(d.memory))
    inst = ""
    if d.instance:
        inst = " " + d.instance + "".join(f"[{x}]" for x in d.instance_dims)
    body = " ".join(member(m) for m in d.members)
    return f"layout({', '.join(quals)}) {memory + ' ' if memory else ''}{d.kind} {d.name} {{ {body} }}{inst};"


def verify_layouts(context: Any, text: str, path: str = "<string>", *, std: str | None = None,
                   blocks: list[Any] | None = None) -> tuple[list[Any], list[str]]:  # fmt: skip
    """glslkit's layout of every std140/std430 block in `text`, and its differences from the
    driver's, compiled from the file's own lines (so driver errors point into it)."""

    from ..layout import block_layouts  # 3.4 ms: off the cold-start path

    layouts = blocks if blocks is not None else block_layouts(text, path, std=std)
    if not layouts:
        return [], []
    driver = _driver_blocks_of(context, text, path, layouts, std)
    out: list[str] = []
    for b in layouts:
        names = (
            [b.name]
            if b.name in driver
            else sorted(n for n in driver if n.startswith(b.name + "["))
        )
        if not names:
            out.append(f"{b.name}: the driver reports no such active block")
            continue
        for n in names[:1]:
            out += compare_layout(b, driver[n], exact_size=context.caps.is_software)
    return layouts, out


def shared_layouts(context: Any, text: str, path: str = "<string>") -> list[Any]:
    """The driver's layout of every layout(shared) or layout(packed) block in `text` (their
    offsets are the driver's choice), on the member tree glslkit reads; [] when there is none.
    A block the driver reports inactive is left out."""
    from ..layout import driver_layout, layout_block, parse_declarations

    decls = parse_declarations(text, path)
    chosen = [b for b in decls.blocks if b.layout not in ("std140", "std430")]
    if not chosen:
        return []
    structures = [
        dataclasses.replace(
            layout_block(decls, dataclasses.replace(b, layout="std140"), "std140"), decl=b
        )
        for b in chosen
    ]
    driver = _driver_blocks_of(context, text, path, structures, None)
    return [
        driver_layout(st, driver[st.name].members, driver[st.name].size)
        for st in structures
        if st.name in driver
    ]


def _driver_blocks_of(
    context: Any, text: str, path: str, layouts: list[Any], std: str | None
) -> dict[str, Any]:
    """The driver's view of `layouts`' blocks, declared again from `text` in one probe stage."""
    from ..layout import parse_declarations
    from ._program import Effect

    for b in layouts:
        if std == "std430" and b.decl.kind == "uniform":
            raise LayoutError(f"uniform block '{b.name}' cannot be std430 on the driver (std430 is for "
                              "buffer blocks; a uniform block is std140): --verify without --std430 "
                              "checks it as written", path=path, line=b.decl.line)  # fmt: skip
    decls = parse_declarations(text, path)
    lines = split_lines(text)
    compute = path.lower().endswith((".comp", ".cs")) or bool(re.search(r"\blocal_size_x\b", text))
    version = re.search(r"^\s*#\s*version\s+(\d+)", text, re.M)
    number = max(430, int(version.group(1)) if version else 430)
    # The blocks and the structs they use, declared again from what glslkit read (each line
    # maps back to its declaration), so a file of any style compiles as one probe stage.
    body: list[str] = []
    line_map: list[tuple[int, int]] = []
    for st in decls.structs.values():
        members = " ".join(
            f"{m.type_name} {m.name}{''.join(f'[{x}]' for x in m.dims)};" for m in st.members
        )
        body.append(f"struct {st.name} {{ {members} }};")
        line_map.append((1, st.line))
    for b in layouts:
        body.append(_declare(decls, b, std or b.decl.layout))
        line_map.append((1, b.decl.line))
    uses = " ".join(_probe_use(b) for b in layouts)
    tail = []
    if compute:
        tail.append("layout(local_size_x = 1) in;")
        tail.append(f"void main() {{ float k = 0.0; {uses} }}")
    else:
        tail.append(f"void main() {{ float k = 0.0; {uses} gl_Position = vec4(k); }}")
    head = [f"#version {number} core"]
    all_lines = head + body + tail
    file_lines = (tuple(head + tail), tuple(lines))
    full_map = [(0, 1)] + line_map + [(0, 2 + i) for i in range(len(tail))]
    stage = StageSource("compute" if compute else "vertex", "\n".join(all_lines) + "\n",
                        (INJECTED, path), file_lines, tuple(full_map), frozenset())  # fmt: skip
    source = EffectSource(path, "single", {stage.stage: stage}, f"{number} core")
    with Effect(context, source) as fx:
        return dict(fx.driver_blocks())
