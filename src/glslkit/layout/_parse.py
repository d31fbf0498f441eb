"""Block declarations for the layout engine: read by source's one declaration reader. No GL."""

from __future__ import annotations

from ..source import BlockDecl, Declarations, MemberDecl, StructDecl, read_declarations

LAYOUTS = ("std140", "std430", "shared", "packed")


def parse_declarations(text: str, path: str = "<string>") -> Declarations:
    """Every struct and uniform/buffer block of a GLSL file (any effect style), in order."""
    return read_declarations(text, path, guards_unknown=True)


__all__ = ["LAYOUTS", "BlockDecl", "Declarations", "MemberDecl", "StructDecl", "parse_declarations"]
