"""Uniform and buffer block layouts: a GLSL block parser and std140/std430 engine. No GL."""

from __future__ import annotations

from ..errors import LayoutError
from ._engine import BlockLayout, Field, Leaf, driver_layout, layout_block
from ._parse import BlockDecl, Declarations, MemberDecl, StructDecl, parse_declarations


def block_layouts(
    text: str, path: str = "<string>", *, std: str | None = None
) -> list[BlockLayout]:
    """Every std140/std430 block in `text` laid out (others need the driver: LayoutError)."""
    decls = parse_declarations(text, path)
    out = []
    for b in decls.blocks:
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
