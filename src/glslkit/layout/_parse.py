"""GLSL block declarations, read from source text: uniform and buffer blocks, structs. No GL."""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from ..errors import LayoutError
from ..glsltypes import GLSL_TYPES
from ..source._text import code_lines

_TOKEN = re.compile(r"\d+[uU]?|[A-Za-z_]\w*|\S")
_IGNORED = {
    "highp", "mediump", "lowp", "precise", "invariant", "readonly", "writeonly", "coherent",
    "volatile", "restrict", "flat", "smooth", "noperspective", "const",
}  # fmt: skip
LAYOUTS = ("std140", "std430", "shared", "packed")


@dataclass(frozen=True)
class MemberDecl:
    name: str
    type_name: str  # a GLSL basic type or a struct name
    dims: tuple[int | None, ...]  # outermost first; None is a runtime-sized []
    row_major: bool | None  # None: inherit the block's default
    line: int


@dataclass(frozen=True)
class StructDecl:
    name: str
    members: tuple[MemberDecl, ...]
    line: int


@dataclass(frozen=True)
class BlockDecl:
    kind: str  # "uniform" | "buffer"
    name: str
    instance: str | None
    instance_dims: tuple[int | None, ...]
    layout: str  # std140 | std430 | shared | packed
    binding: int | None
    row_major: bool
    members: tuple[MemberDecl, ...]
    line: int


@dataclass
class Declarations:
    structs: dict[str, StructDecl] = field(default_factory=dict)
    blocks: list[BlockDecl] = field(default_factory=list)
    constants: dict[str, int] = field(default_factory=dict)


class _Tokens:
    def __init__(self, text: str, path: str):
        self.path = path
        self.items: list[tuple[str, int]] = []
        line, pos = 1, 0
        for m in _TOKEN.finditer(text):
            line += text.count("\n", pos, m.start())
            pos = m.start()
            self.items.append((m.group(0), line))
        self.i = 0

    def peek(self, k: int = 0) -> str | None:
        j = self.i + k
        return self.items[j][0] if j < len(self.items) else None

    @property
    def line(self) -> int:
        return self.items[min(self.i, len(self.items) - 1)][1] if self.items else 1

    def next(self) -> str:
        if self.i >= len(self.items):
            raise LayoutError("unexpected end of the source", path=self.path, line=self.line)
        tok = self.items[self.i][0]
        self.i += 1
        return tok

    def expect(self, tok: str) -> None:
        got = self.next()
        if got != tok:
            raise LayoutError(
                f"expected '{tok}', found '{got}'", path=self.path, line=self.items[self.i - 1][1]
            )

    def skip_statement(self) -> None:
        depth = 0
        while self.i < len(self.items):
            t = self.next()
            if t == "{":
                depth += 1
            elif t == "}":
                depth -= 1
                if depth == 0 and self.peek() != ";":
                    return  # a function body
            elif t == ";" and depth == 0:
                return


def _strip(text: str) -> str:
    lines = code_lines(text.splitlines())
    return "\n".join("" if ln.lstrip().startswith("#") else ln for ln in lines)


def _layout_qualifiers(t: _Tokens) -> dict[str, str | None]:
    t.expect("(")
    out: dict[str, str | None] = {}
    while True:
        key = t.next()
        if key == ")":
            break
        if key == ",":
            continue
        if t.peek() == "=":
            t.next()
            out[key] = t.next()
        else:
            out[key] = None
    return out


def _dims(t: _Tokens, consts: dict[str, int]) -> tuple[int | None, ...]:
    dims: list[int | None] = []
    while t.peek() == "[":
        t.next()
        expr = []
        while t.peek() != "]":
            expr.append(t.next())
        t.next()
        if not expr:
            dims.append(None)
            continue
        text = " ".join(str(consts.get(e, e)) for e in expr)
        if not re.fullmatch(r"[\d\s+*()uU-]+", text):
            raise LayoutError(
                f"array size '{' '.join(expr)}' is not a constant glslkit can evaluate",
                path=t.path,
                line=t.line,
            )
        value = int(
            eval(text.replace("u", "").replace("U", ""), {"__builtins__": {}}, {})
        )  # digits and + - * ( ) only
        if value < 1:
            raise LayoutError(f"array size {value} must be positive", path=t.path, line=t.line)
        dims.append(value)
    return tuple(dims)


def _members(t: _Tokens, decls: Declarations) -> tuple[MemberDecl, ...]:
    t.expect("{")
    members: list[MemberDecl] = []
    while t.peek() != "}":
        row_major: bool | None = None
        while True:
            tok = t.peek()
            if tok == "layout":
                t.next()
                q = _layout_qualifiers(t)
                if "row_major" in q:
                    row_major = True
                if "column_major" in q:
                    row_major = False
            elif tok in ("row_major", "column_major"):
                t.next()
                row_major = tok == "row_major"
            elif tok in _IGNORED:
                t.next()
            else:
                break
        line = t.line
        type_name = t.next()
        if type_name == "struct":
            raise LayoutError(
                "a struct cannot be defined inside a block; define it before",
                path=t.path,
                line=line,
            )
        if type_name not in GLSL_TYPES and type_name not in decls.structs:
            raise LayoutError(f"unknown type '{type_name}'", path=t.path, line=line)
        type_dims = _dims(t, decls.constants)
        while True:
            name = t.next()
            dims = type_dims + _dims(t, decls.constants)
            members.append(MemberDecl(name, type_name, dims, row_major, line))
            sep = t.next()
            if sep == ";":
                break
            if sep != ",":
                raise LayoutError(
                    f"expected ';' after member '{name}', found '{sep}'", path=t.path, line=line
                )
    t.next()
    return tuple(members)


def parse_declarations(text: str, path: str = "<string>") -> Declarations:
    """Every struct and uniform/buffer block at file scope, in order."""
    decls = Declarations()
    for m in re.finditer(r"^\s*#\s*define\s+(\w+)\s+(\d+)\s*$", text, re.M):
        decls.constants[m.group(1)] = int(m.group(2))
    for m in re.finditer(r"\bconst\s+u?int\s+(\w+)\s*=\s*(\d+)[uU]?\s*;", text):
        decls.constants[m.group(1)] = int(m.group(2))
    t = _Tokens(_strip(text), path)
    while t.peek() is not None:
        start = t.i
        line = t.line
        qualifiers: dict[str, str | None] = {}
        if t.peek() == "layout":
            t.next()
            qualifiers = _layout_qualifiers(t)
        kind = t.peek()
        if kind == "struct" and t.peek(2) == "{":
            t.next()
            name = t.next()
            decls.structs[name] = StructDecl(name, _members(t, decls), line)
            t.skip_statement()
            continue
        if kind in ("uniform", "buffer") and t.peek(2) == "{":
            t.next()
            name = t.next()
            members = _members(t, decls)
            instance, idims = None, ()
            if t.peek() != ";":
                instance = t.next()
                idims = _dims(t, decls.constants)
            t.expect(";")
            layout = next((q for q in LAYOUTS if q in qualifiers), "shared")
            binding = qualifiers.get("binding")
            decls.blocks.append(
                BlockDecl(
                    kind, name, instance, idims, layout,
                    int(binding) if binding and binding.isdigit() else None,
                    "row_major" in qualifiers, members, line,
                )
            )  # fmt: skip
            continue
        t.i = start
        t.skip_statement()
    return decls
