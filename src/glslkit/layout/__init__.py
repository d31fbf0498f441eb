"""Uniform and buffer block layouts: a GLSL block parser and std140/std430 engine. No GL."""

from __future__ import annotations

import dataclasses
import re

from ..errors import LayoutError
from ._engine import BlockLayout, Field, Leaf, driver_layout, layout_block
from ._parse import BlockDecl, Declarations, MemberDecl, StructDecl, parse_declarations


def block_layouts(
    text: str,
    path: str = "<string>",
    *,
    std: str | None = None,
    driver_chosen: list[BlockDecl] | None = None,
    vulkan: bool | None = None,
) -> list[BlockLayout]:
    """Every std140/std430 block in `text` laid out. A shared or packed block needs the
    driver: LayoutError, unless `driver_chosen` is a list, which then collects it. Vulkan GLSL
    (`vulkan`, None: told by its sets, push constants, gl_VertexIndex) has no shared layout:
    a uniform block is std140 and a buffer block or push constants std430 unless it says."""
    from ..source._vulkan import is_vulkan_text, push_constant_blocks

    decls = parse_declarations(text, path)
    if vulkan is None:
        vulkan = is_vulkan_text(text)
    if vulkan:
        push = push_constant_blocks(text)
        for quals, name in re.findall(r"\blayout\s*\(([^)]*)\)\s*(?:readonly\s+|writeonly\s+|coherent\s+|"
                                      r"restrict\s+|volatile\s+)*(?:uniform|buffer)\s+(\w+)", text):  # fmt: skip
            words = set(re.findall(r"\w+", quals))
            b = next((b for b in decls.blocks if b.name == name), None)
            line = b.line if b is not None else None
            if "scalar" in words:
                raise LayoutError(f"block {name}: the scalar layout (GL_EXT_scalar_block_layout); "
                                  "glslkit lays out std140 and std430 only", path=path, line=line)  # fmt: skip
            if words & {"shared", "packed"}:
                raise LayoutError(f"block {name}: '{sorted(words & {'shared', 'packed'})[0]}' is not "
                                  "allowed in Vulkan GLSL (glslang refuses it for SPIR-V); use std140 "
                                  "or std430", path=path, line=line)  # fmt: skip
        decls.blocks = [b if b.layout in ("std140", "std430") else dataclasses.replace(
            b, layout="std430" if b.kind == "buffer" or b.name in push else "std140")
            for b in decls.blocks]  # fmt: skip
    out = []
    for b in decls.blocks:
        if driver_chosen is not None and std is None and b.layout not in ("std140", "std430"):
            driver_chosen.append(b)
            continue
        try:
            out.append(layout_block(decls, b, std))
        except LayoutError as exc:
            if exc.path:
                raise
            raise LayoutError(exc.message, path=path, line=exc.line or b.line) from None
    return out


__all__ = [
    "BlockDecl",
    "BlockLayout",
    "Declarations",
    "Field",
    "Leaf",
    "MemberDecl",
    "StructDecl",
    "block_layouts",
    "driver_layout",
    "layout_block",
    "parse_declarations",
]
