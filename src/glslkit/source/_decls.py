"""GLSL declarations as written, read once per stage: the one declaration reader. No GL.

The driver tells what is active; this tells what the user wrote: uniforms with their types
and initializers, uniform and buffer blocks with every member (for std140/std430 layouts),
structs, vertex inputs and stage outputs (plain or in interface blocks), and the layout
statements (`layout(vertices = 4) out;`, `layout(triangles) in;`, `layout(std140) uniform;`).
Inactive `#if` branches are skipped and object-like macros are expanded, so
`layout(location = POSITION) in vec2 Position;` reads as location 0 after `#define POSITION 0`.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

from ..errors import LayoutError
from ._preproc import FUNCTION, UNKNOWN, Conditions, _Expr, predefined
from ._stage import GUARDS, EffectSource, Stage, StageSource
from ._text import code_lines, directive, split_lines

_TOKEN = re.compile(
    r"0[xX][0-9a-fA-F]+[uU]?|(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?(?:lf|LF|[fFuU])?|[A-Za-z_]\w*|\S"
)
_QUALIFIERS = {
    "const", "in", "out", "inout", "uniform", "buffer", "shared", "attribute", "varying",
    "centroid", "sample", "patch", "flat", "smooth", "noperspective", "invariant", "precise",
    "highp", "mediump", "lowp", "coherent", "volatile", "restrict", "readonly", "writeonly",
    "subroutine",
}  # fmt: skip
MEMORY = ("coherent", "volatile", "restrict", "readonly", "writeonly")
LAYOUTS = ("std140", "std430", "shared", "packed")
Dim = int | str | None  # a size, an expression glslkit could not evaluate, or [] (runtime-sized)


@dataclass(frozen=True)
class MemberDecl:
    """A member of a block or struct."""

    name: str
    type_name: str  # a GLSL basic type or a struct name
    dims: tuple[Dim, ...]  # outermost first
    row_major: bool | None  # None: inherit the block's default
    line: int
    offset: int | None = None  # layout(offset = N), GL 4.4
    align: int | None = None  # layout(align = N), GL 4.4
    path: str | None = None


@dataclass(frozen=True)
class StructDecl:
    """A struct declaration as written: its name, members in order, and where it is (line, path)."""

    name: str
    members: tuple[MemberDecl, ...]
    line: int
    path: str | None = None


@dataclass(frozen=True)
class BlockDecl:
    """A uniform or buffer block (or an `in`/`out` interface block)."""

    kind: str  # "uniform" | "buffer" | "in" | "out"
    name: str
    instance: str | None
    instance_dims: tuple[Dim, ...]
    layout: str  # std140 | std430 | shared | packed
    binding: int | None
    row_major: bool
    members: tuple[MemberDecl, ...]
    line: int
    memory: frozenset[str] = frozenset()  # readonly, writeonly, coherent, ...
    align: int | None = None
    path: str | None = None
    location: int | None = None


@dataclass(frozen=True)
class UniformDecl:
    name: str
    glsl_type: str
    has_initializer: bool
    array: str | None = None  # the declared size as written, '[3]'
    dims: tuple[Dim, ...] = ()
    location: int | None = None
    binding: int | None = None
    line: int = 0
    path: str | None = None
    format: str | None = None  # an image's layout format qualifier, lower-cased: 'r32f'


# the format qualifiers of image uniforms (GLSL 4.60 4.4.7)
IMAGE_FORMAT = re.compile(r"r(g(ba?)?)?(8|16|32)(f|i|ui|_snorm)?|r11f_g11f_b10f|rgb10_a2(ui)?")


@dataclass(frozen=True)
class VarDecl:
    """A stage input or output outside a block."""

    name: str
    glsl_type: str
    location: int | None
    dims: tuple[Dim, ...] = ()
    qualifiers: frozenset[str] = frozenset()
    line: int = 0
    path: str | None = None

    def __iter__(self) -> Iterator[Any]:  # (type, location) unpacking, as before
        return iter((self.glsl_type, self.location))


@dataclass
class Declarations:
    """Declarations of one stage (or one file), as written."""

    uniforms: dict[str, UniformDecl] = field(default_factory=dict)
    blocks: list[BlockDecl] = field(default_factory=list)  # uniform and buffer blocks
    in_blocks: list[BlockDecl] = field(default_factory=list)
    out_blocks: list[BlockDecl] = field(default_factory=list)
    structs: dict[str, StructDecl] = field(default_factory=dict)
    constants: dict[str, int] = field(default_factory=dict)
    layouts_in: list[dict[str, str | None]] = field(default_factory=list)
    layouts_out: list[dict[str, str | None]] = field(default_factory=list)
    outputs: dict[str, VarDecl] = field(default_factory=dict)
    inputs: dict[str, VarDecl] = field(default_factory=dict)
    functions: set[str] = field(default_factory=set)

    def layout_in(self, key: str) -> str | None:
        """The value of `key` in a `layout(...) in` qualifier as written ('local_size_x' ->
        '16'), the key itself where it stands bare (`layout(triangles) in`), None where no input
        layout names it."""
        for q in self.layouts_in:
            if key in q:
                return q[key] or key
        return None

    def layout_out(self, key: str) -> str | None:
        """The value of `key` in a `layout(...) out` qualifier as written ('vertices' -> '3',
        'max_vertices' -> '4'), the key itself where it stands bare, None where no output layout
        names it."""
        for q in self.layouts_out:
            if key in q:
                return q[key] or key
        return None

    def in_has(self, *words: str) -> str | None:
        """The first of `words` that appears as a bare `layout(word, ...) in` qualifier."""
        for q in self.layouts_in:
            for w in words:
                if w in q and q[w] is None:
                    return w
        return None

    def out_has(self, *words: str) -> str | None:
        """The first of `words` that appears as a bare `layout(word, ...) out` qualifier (a
        geometry shader's 'points', 'line_strip', 'triangle_strip'), else None."""
        for q in self.layouts_out:
            for w in words:
                if w in q and q[w] is None:
                    return w
        return None

    def block(self, name: str) -> BlockDecl | None:
        """The uniform or buffer block declared with block name `name` (not its instance name),
        else None."""
        return next((b for b in self.blocks if b.name == name), None)

    def bindings(self) -> dict[tuple[str, str], int]:
        """(kind, block name) -> N for every block declared with layout(binding = N)."""
        return {(b.kind, b.name): b.binding for b in self.blocks if b.binding is not None}


Token = tuple[str, int]  # (text, compiled line)


def _expand(codes: list[str], lines_active: list[bool], macros: dict[str, object]) -> list[Token]:
    """Tokens of the active lines, object-like macros expanded (a macro does not expand itself)."""
    out: list[Token] = []

    def push(tok: str, line: int, seen: frozenset[str], depth: int) -> None:
        value = macros.get(tok)
        if isinstance(value, str) and tok not in seen and depth < 32:
            for sub in _TOKEN.findall(value):
                push(sub, line, seen | {tok}, depth + 1)
        else:
            out.append((tok, line))

    for n, (code, on) in enumerate(zip(codes, lines_active, strict=True), start=1):
        if on:
            for tok in _TOKEN.findall(code):
                push(tok, n, frozenset(), 0)
    return out


def _active_lines(codes: list[str], macros: dict[str, object],
                  defines: bool = False) -> tuple[list[bool], Conditions]:  # fmt: skip
    """Per line whether the preprocessor may keep it (a branch it cannot decide counts as
    kept); a directive is not kept, unless `defines` and it is a #define in kept code."""
    cond = Conditions(macros)
    keep: list[bool] = []
    for code in codes:
        d = directive(code)
        if d is not None:
            keep.append(defines and d[0] == "define" and cond.active is not False)
            cond.feed(*d)
            continue
        keep.append(cond.active is not False)
    return keep, cond


class _Reader:
    """A cursor over tokens, parsing file-scope declarations; never raises on odd code."""

    def __init__(self, tokens: list[Token], locate: Callable[[int], tuple[str | None, int]],
                 constants: dict[str, int], varying: str = "out"):  # fmt: skip
        self.varying = varying  # what `varying` means here: "in" in a fragment shader
        self.toks = tokens
        self.i = 0
        self.locate = locate
        self.decls = Declarations(constants=constants)
        self.default = {"uniform": ("shared", False), "buffer": ("shared", False)}
        self.default_align: dict[str, int | None] = {"uniform": None, "buffer": None}

    # -- cursor
    def peek(self, k: int = 0) -> str | None:
        j = self.i + k
        return self.toks[j][0] if j < len(self.toks) else None

    def line(self) -> int:
        return self.toks[min(self.i, len(self.toks) - 1)][1] if self.toks else 1

    def take(self) -> str:
        tok = self.peek()
        if tok is None:
            raise _End
        self.i += 1
        return tok

    def where(self, line: int) -> tuple[str | None, int]:
        return self.locate(line)

    def skip_statement(self) -> None:
        """To the end of the statement at this depth: `;`, or the `}` closing a body."""
        depth = 0
        while self.peek() is not None:
            t = self.take()
            if t in "({[":
                depth += 1
            elif t in ")]":
                depth -= 1
            elif t == "}":
                depth -= 1
                if depth <= 0 and self.peek() != ";":
                    return
            elif t == ";" and depth <= 0:
                return

    # -- pieces
    def layout(self) -> dict[str, str | None]:
        out: dict[str, str | None] = {}
        if self.take() != "(":
            raise _Skip
        while True:
            key = self.take()
            if key == ")":
                return out
            if key == ",":
                continue
            if self.peek() == "=":
                self.take()
                expr: list[str] = []
                depth = 0
                while not (depth == 0 and self.peek() in (",", ")")):
                    t = self.take()
                    depth += t == "("
                    depth -= t == ")"
                    expr.append(t)
                value = self.const(expr)
                out[key] = str(value) if isinstance(value, int) else " ".join(expr)
            else:
                out[key] = None

    def const(self, expr: list[str]) -> int | str:
        """An integer constant expression, or its text if it cannot be evaluated here."""
        text = " ".join(expr)
        macros = {k: str(v) for k, v in self.decls.constants.items()}
        clean = re.sub(r"(?<=\d)[uU]\b", "", text)
        e = _Expr(clean, macros)
        v = e.parse() if e.tokens else None
        return v if v is not None else text

    def dims(self) -> tuple[Dim, ...]:
        out: list[Dim] = []
        while self.peek() == "[":
            self.take()
            expr: list[str] = []
            depth = 0
            while not (depth == 0 and self.peek() == "]"):
                t = self.take()
                depth += t == "["
                depth -= t == "]"
                expr.append(t)
            self.take()
            out.append(self.const(expr) if expr else None)
        return tuple(out)

    def qualifiers(self) -> tuple[dict[str, str | None], set[str]]:
        layout: dict[str, str | None] = {}
        words: set[str] = set()
        while True:
            tok = self.peek()
            if tok == "layout":
                self.take()
                layout.update(self.layout())
            elif tok in _QUALIFIERS:
                words.add(self.take())
            else:
                return layout, words

    def members(self, owner: str) -> tuple[MemberDecl, ...]:
        self.take()  # {
        members: list[MemberDecl] = []
        while self.peek() not in ("}", None):
            layout, words = self.qualifiers()
            row_major = (
                True if "row_major" in layout else False if "column_major" in layout else None
            )
            line = self.line()
            type_name = self.take()
            if type_name == "struct":
                path, n = self.where(line)
                raise LayoutError(
                    f"a struct cannot be defined inside {owner}; define it before",
                    path=path,
                    line=n,
                )
            if type_name == ";":
                continue
            type_dims = self.dims()
            while True:
                name = self.take()
                # vec4[2] a[3] is a[3][2]: the name's sizes outermost
                dims = self.dims() + type_dims
                path, n = self.where(line)
                members.append(
                    MemberDecl(
                        name,
                        type_name,
                        dims,
                        row_major,
                        n,
                        _int(layout.get("offset")),
                        _int(layout.get("align")),
                        path,
                    )  # fmt: skip
                )
                sep = self.take()
                if sep == ";":
                    break
                if sep != ",":
                    raise LayoutError(
                        f"expected ';' after member '{name}' of {owner}, found '{sep}'",
                        path=path,
                        line=n,
                    )
        if self.peek() == "}":
            self.take()
        return tuple(members)

    def initializer(self) -> None:
        depth = 0
        while self.peek() is not None:
            t = self.peek()
            if depth == 0 and t in (",", ";"):
                return
            self.take()
            if t is not None and t in "({[":
                depth += 1
            elif t is not None and t in ")}]":
                depth -= 1

    # -- statements
    def run(self) -> Declarations:
        while self.peek() is not None:
            start = self.i
            try:
                self.statement()
            except _Skip:
                self.i = start
                self.skip_statement()
            except _End:
                break
        return self.decls

    def statement(self) -> None:
        line = self.line()
        if self.peek() in ("precision", "#"):
            return self.skip_statement()
        if self.peek() == ";":
            self.take()
            return None
        layout, words = self.qualifiers()
        tok = self.peek()
        if tok is None:
            return None
        if tok == ";":  # a default qualifier: layout(triangles) in;  layout(std140) uniform;
            self.take()
            return self.defaults(layout, words)
        if tok == "struct":
            self.take()
            name = self.take()
            if self.peek() != "{":
                raise _Skip
            path, n = self.where(line)
            self.decls.structs[name] = StructDecl(name, self.members(f"struct {name}"), n, path)
            if self.peek() == ";":
                self.take()
                return None
            return self.variables(name, layout, words, line)
        storage = next((w for w in ("uniform", "buffer", "in", "out") if w in words), None)
        if storage and self.peek(1) == "{" and re.fullmatch(r"[A-Za-z_]\w*", tok):
            return self.block(storage, layout, words, line)
        type_name = self.take()
        if not re.fullmatch(r"[A-Za-z_]\w*", type_name):
            raise _Skip
        if self.peek() == "(":  # a constructor-like call at file scope is not a declaration
            raise _Skip
        if self.peek(1) == "(":  # a function prototype or definition
            self.decls.functions.add(self.peek() or "")
            return self.skip_statement()
        return self.variables(type_name, layout, words, line)

    def defaults(self, layout: dict[str, str | None], words: set[str]) -> None:
        if "in" in words:
            self.decls.layouts_in.append(layout)
        elif "out" in words:
            self.decls.layouts_out.append(layout)
        for kind in ("uniform", "buffer"):
            if kind in words:
                std, row = self.default[kind]
                std = next((q for q in LAYOUTS if q in layout), std)
                if "row_major" in layout:
                    row = True
                if "column_major" in layout:
                    row = False
                self.default[kind] = (std, row)
                if "align" in layout:
                    self.default_align[kind] = _int(layout["align"])

    def block(
        self, storage: str, layout: dict[str, str | None], words: set[str], line: int
    ) -> None:
        name = self.take()
        members = self.members(f"block {name}")
        instance: str | None = None
        idims: tuple[Dim, ...] = ()
        if self.peek() not in (";", None):
            instance = self.take()
            idims = self.dims()
        if self.peek() == ";":
            self.take()
        path, n = self.where(line)
        if storage in ("in", "out"):
            decl = BlockDecl(storage, name, instance, idims, "", None, False, members, n,
                             path=path, location=_int(layout.get("location")))  # fmt: skip
            (self.decls.in_blocks if storage == "in" else self.decls.out_blocks).append(decl)
            return
        std, row = self.default[storage]
        std = next((q for q in LAYOUTS if q in layout), std)
        if "row_major" in layout:
            row = True
        if "column_major" in layout:
            row = False
        self.decls.blocks.append(
            BlockDecl(
                storage,
                name,
                instance,
                idims,
                std,
                _int(layout.get("binding")),
                row,
                members,
                n,
                frozenset(w for w in words if w in MEMORY),
                _int(layout.get("align")) or self.default_align[storage],
                path,
            )  # fmt: skip
        )

    def variables(self, type_name: str, layout: dict[str, str | None], words: set[str],
                  line: int) -> None:  # fmt: skip
        if "attribute" in words:  # GLSL 1.10-1.20 and ES 1.00: a vertex input
            words = words | {"in"}
        if "varying" in words:  # a vertex output, or a fragment input
            words = words | {self.varying}
        type_dims = self.dims()
        while True:
            name = self.take()
            if not re.fullmatch(r"[A-Za-z_]\w*", name):
                raise _Skip
            start = self.i
            dims = self.dims() + type_dims  # vec4[2] a[3] is a[3][2]: the name's sizes outermost
            written = "".join(t for t, _ in self.toks[start : self.i])
            if type_dims:
                written += "[" + "][".join(str(d) for d in type_dims) + "]"
            array = written or None
            init = False
            if self.peek() == "=":
                self.take()
                init = True
                if "const" in words and type_name in ("int", "uint") and not dims:
                    expr_start = self.i
                    self.initializer()
                    value = self.const([t for t, _ in self.toks[expr_start : self.i]])
                    if isinstance(value, int):
                        self.decls.constants[name] = value
                else:
                    self.initializer()
            path, n = self.where(line)
            location = _int(layout.get("location"))
            if "uniform" in words:
                self.decls.uniforms[name] = UniformDecl(
                    name,
                    type_name,
                    init,
                    array,
                    dims,
                    location,
                    _int(layout.get("binding")),
                    n,
                    path,
                    next((k.lower() for k in layout if IMAGE_FORMAT.fullmatch(k.lower())), None),
                )
            elif "in" in words:
                self.decls.inputs[name] = VarDecl(
                    name, type_name, location, dims, frozenset(words), n, path
                )
            elif "out" in words:
                self.decls.outputs[name] = VarDecl(
                    name, type_name, location, dims, frozenset(words), n, path
                )
            sep = self.take()
            if sep == ";":
                return
            if sep != ",":
                raise _Skip


class _Skip(Exception):
    """Not a declaration this reader understands: skip the statement."""


class _End(Exception):
    """The tokens ran out mid-statement."""


def _int(value: str | None) -> int | None:
    if value is None:
        return None
    try:
        return int(value, 0)
    except ValueError:
        return None


def _read(codes: list[str], macros: dict[str, object],
          locate: Callable[[int], tuple[str | None, int]], varying: str = "out") -> Declarations:  # fmt: skip
    keep, cond = _active_lines(codes, macros)
    final = cond.macros
    tokens = _expand(codes, keep, {k: v for k, v in final.items() if v not in (UNKNOWN, FUNCTION)})
    constants = {}
    for k, v in final.items():
        if isinstance(v, str):
            value = _int(re.sub(r"(?<=\d)[uU]$", "", v.strip()))
            if value is not None:
                constants[k] = value
    return _Reader(tokens, locate, constants, varying).run()


def scan(stage: StageSource) -> Declarations:
    """Declarations that survive this stage's #ifdefs (guard style shares one file)."""
    lines = split_lines(stage.text)
    codes = code_lines(lines)
    version = lines[0].removeprefix("#version ") if lines else "400"

    def locate(line: int) -> tuple[str | None, int]:
        path, n, _ = stage.locate(line)
        return path, n or line

    return _read(codes, predefined(version), locate, "in" if stage.stage == "fragment" else "out")


def read_declarations(text: str, path: str = "<string>", defines: dict[str, str] | None = None,
                      *, guards_unknown: bool = False) -> Declarations:  # fmt: skip
    """Every declaration of a file of GLSL (any style; `-- Section` lines are skipped).

    guards_unknown: read every stage of a guard-style file (`#ifdef _VERTEX_` counts as maybe).
    """
    lines = split_lines(text)
    codes = [
        "" if re.match(r"^--\s*[A-Za-z]", ln) else c
        for ln, c in zip(lines, code_lines(lines), strict=True)
    ]
    version = next((d[1] for c in codes if (d := directive(c)) and d[0] == "version"), "400")
    macros: dict[str, object] = predefined(version)
    if guards_unknown:
        macros.update({m: UNKNOWN for names in GUARDS.values() for m in names})
    macros.update(defines or {})

    def locate(line: int) -> tuple[str | None, int]:
        return path, line

    return _read(codes, macros, locate)


class EffectDeclarations(dict[Stage, Declarations]):
    """Every stage's declarations (stage -> Declarations), with the questions a draw or a
    dispatch asks of them answered from the text: no GL needed."""

    @classmethod
    def of(cls, source: EffectSource) -> EffectDeclarations:
        """Scan every stage of `source` (its #ifdefs applied)."""
        return cls({s: scan(st) for s, st in source.stages.items()})

    def declared_uniforms(self) -> dict[str, str]:
        """Every uniform written in any stage: name -> GLSL type."""
        out: dict[str, str] = {}
        for d in self.values():
            out.update({n: u.glsl_type for n, u in d.uniforms.items()})
        return out

    def uniform_stages(self, name: str) -> frozenset[Stage]:
        """The stages that declare uniform `name` (struct members by their struct's name)."""
        base = re.split(r"[.\[]", name, maxsplit=1)[0]
        return frozenset(s for s, d in self.items() if base in d.uniforms)

    def image_format(self, name: str) -> str | None:
        """The format qualifier (`layout(r32f)`) a stage gives image uniform `name`, or None."""
        return next((d.uniforms[name].format for d in self.values()
                     if name in d.uniforms and d.uniforms[name].format), None)  # fmt: skip

    def declared_at(self, name: str) -> tuple[str | None, int | None]:
        """(file, line) where the first stage that declares uniform or block `name` declares it
        (struct members by their struct's name); (None, None) when none does: where an error
        about that uniform points (not at the effect's first file)."""
        base = re.split(r"[.\[]", name, maxsplit=1)[0]
        for d in self.values():
            u = d.uniforms.get(base)
            if u is not None and u.path:
                return u.path, u.line or None
            b = next((b for b in d.blocks if base in (b.name, b.instance)), None)
            if b is not None and b.path:
                return b.path, b.line or None
        return None, None

    def declares_path(self, name: str) -> bool:
        """Whether `name` is a uniform or a path into a struct uniform the source declares
        ('lights[2].position', 'mat.layers[1].tint'), each index inside its array: a name the
        driver may have optimised out, not a misspelling."""
        parts = re.findall(r"(\w+)((?:\[\d+\])*)(?:\.|$)", name)
        if not parts or ".".join(n + i for n, i in parts) != name:
            return False

        def inside(index: str, dims: tuple[Dim, ...]) -> bool:
            at = [int(i) for i in re.findall(r"\d+", index)]
            return len(at) <= len(dims) and all(
                not isinstance(n, int) or i < n for i, n in zip(at, dims, strict=False)
            )

        for d in self.values():
            u = d.uniforms.get(parts[0][0])
            if u is None or not inside(parts[0][1], u.dims):
                continue
            type_name = u.glsl_type
            for member, index in parts[1:]:
                struct = d.structs.get(type_name)
                m = next((m for m in struct.members if m.name == member), None) if struct else None
                if m is None or not inside(index, m.dims):
                    break
                type_name = m.type_name
            else:
                return True
        return False

    def has_initializer(self, name: str) -> bool:
        """Whether a stage gives uniform `name` an initializer (uniform float r = 1.0;)."""
        return any(name in d.uniforms and d.uniforms[name].has_initializer for d in self.values())

    def tcs_vertices(self) -> int | None:
        """The TCS's layout(vertices = N) out, or None."""
        d = self.get("tess_control")
        v = d.layout_out("vertices") if d else None
        return int(v) if v and v.isdigit() else None

    def tess_primitive(self) -> str | None:
        """'triangles' | 'quads' | 'isolines' from the TES's layout(...) in."""
        d = self.get("tess_eval")
        return d.in_has("triangles", "quads", "isolines") if d else None

    def tess_point_mode(self) -> bool:
        """Whether the TES asks for point_mode."""
        d = self.get("tess_eval")
        return bool(d and d.in_has("point_mode"))

    def geometry_input(self) -> str | None:
        """The geometry shader's input primitive (points, lines, triangles, ..._adjacency)."""
        d = self.get("geometry")
        if not d:
            return None
        return d.in_has("points", "lines_adjacency", "lines", "triangles_adjacency", "triangles")

    def local_size(self) -> tuple[int, int, int]:
        """A compute shader's layout(local_size_x, _y, _z) in (1 where not given)."""
        d = self.get("compute")
        if d is None:
            return (1, 1, 1)
        out = []
        for axis in "xyz":
            v = d.layout_in(f"local_size_{axis}")
            out.append(int(v) if v and v.isdigit() else 1)
        return (out[0], out[1], out[2])
