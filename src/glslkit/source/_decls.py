"""What a stage declares, read from its text: uniforms, layout qualifiers, outputs. No GL.

The driver tells what is active; this tells what the user wrote, so glslkit can say
"declared but optimised out", default the patch size from `layout(vertices=N) out`,
and check a draw mode against a geometry shader's input primitive.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from ._effect import StageSource
from ._text import active_lines, code_lines

_LAYOUT = re.compile(r"layout\s*\(([^)]*)\)\s*(in|out|uniform|buffer)?\s*;")
_UNIFORM = re.compile(
    r"(?:layout\s*\([^)]*\)\s*)?uniform\s+(?:(?:lowp|mediump|highp)\s+)?(\w+)\s+([^;{]+);"
)
_OUTPUT = re.compile(
    r"(?:layout\s*\(\s*location\s*=\s*(\d+)\s*\)\s*)?\bout\s+(?:(?:lowp|mediump|highp|flat|smooth)\s+)*(\w+)\s+(\w+)\s*(\[[^\]]*\])?\s*;"
)
_INPUT = re.compile(
    r"(?:layout\s*\(\s*location\s*=\s*(\d+)\s*\)\s*)?\bin\s+(?:(?:lowp|mediump|highp|flat|smooth|noperspective)\s+)*(\w+)\s+(\w+)\s*;"
)


@dataclass(frozen=True)
class UniformDecl:
    name: str
    glsl_type: str
    has_initializer: bool
    array: str | None = None


@dataclass
class Declarations:
    """Declarations of one stage, as written."""

    uniforms: dict[str, UniformDecl] = field(default_factory=dict)
    layouts_in: list[dict[str, str | None]] = field(default_factory=list)
    layouts_out: list[dict[str, str | None]] = field(default_factory=list)
    outputs: dict[str, tuple[str, int | None]] = field(default_factory=dict)  # name -> (type, loc)
    inputs: dict[str, tuple[str, int | None]] = field(default_factory=dict)

    def layout_in(self, key: str) -> str | None:
        for q in self.layouts_in:
            if key in q:
                return q[key] or key
        return None

    def layout_out(self, key: str) -> str | None:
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
        for q in self.layouts_out:
            for w in words:
                if w in q and q[w] is None:
                    return w
        return None


def _qualifiers(text: str) -> dict[str, str | None]:
    out: dict[str, str | None] = {}
    for part in text.split(","):
        if "=" in part:
            k, v = part.split("=", 1)
            out[k.strip()] = v.strip()
        elif part.strip():
            out[part.strip()] = None
    return out


def _strip_blocks(code: str) -> str:
    """Remove `uniform Name { ... }` / struct bodies so their members are not read as globals."""
    out, depth = [], 0
    for ch in code:
        if ch == "{":
            depth += 1
            if depth == 1:
                out.append("{")
            continue
        if ch == "}":
            depth = max(0, depth - 1)
            if depth == 0:
                out.append("}")
            continue
        if depth == 0:
            out.append(ch)
    return "".join(out)


def _split_declarators(rest: str) -> list[tuple[str, str | None, bool]]:
    """'a, b[3] = float[3](1,2,3)' -> [('a', None, False), ('b', '[3]', True)]."""
    parts, depth, cur = [], 0, []
    for ch in rest:
        if ch in "([":
            depth += 1
        elif ch in ")]":
            depth -= 1
        if ch == "," and depth == 0:
            parts.append("".join(cur))
            cur = []
        else:
            cur.append(ch)
    parts.append("".join(cur))
    out = []
    for p in parts:
        m = re.match(r"\s*(\w+)\s*(\[[^\]]*\])?\s*(=)?", p)
        if m:
            out.append((m.group(1), m.group(2), m.group(3) is not None))
    return out


def scan(stage: StageSource) -> Declarations:
    """Declarations that survive this stage's #ifdefs (guard style shares one file)."""
    lines = stage.text.splitlines()
    codes = code_lines(lines)
    keep = active_lines(codes, set(stage.defines))
    body = " ".join(
        c for c, k in zip(codes, keep, strict=True) if k and not c.lstrip().startswith("#")
    )
    decls = Declarations()
    # Only statements at file scope carry these, and function bodies never hold `uniform`.
    flat = _strip_blocks(body)
    for m in _LAYOUT.finditer(flat):
        q = _qualifiers(m.group(1))
        if m.group(2) == "in":
            decls.layouts_in.append(q)
        elif m.group(2) == "out":
            decls.layouts_out.append(q)
    for m in _UNIFORM.finditer(flat):
        glsl_type = m.group(1)
        for name, array, init in _split_declarators(m.group(2)):
            decls.uniforms[name] = UniformDecl(name, glsl_type, init, array)
    for m in _OUTPUT.finditer(flat):
        loc = int(m.group(1)) if m.group(1) else None
        decls.outputs[m.group(3)] = (m.group(2), loc)
    for m in _INPUT.finditer(flat):
        loc = int(m.group(1)) if m.group(1) else None
        decls.inputs[m.group(3)] = (m.group(2), loc)
    return decls
