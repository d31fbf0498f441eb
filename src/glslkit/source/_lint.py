"""Mistakes a driver accepts but runs badly: a loop that can never end, a stage interface
whose two sides disagree. No GL.

llvmpipe stops any loop after 65,535 iterations without a word, so an endless loop renders
something and exits 0; NVIDIA runs it until the GPU watchdog or glslkit's timeout. A loop
whose condition is constant-true and whose body has no break, return or discard cannot end,
whatever the inputs: glslkit refuses it at compile time, with its line.
"""

from __future__ import annotations

import re
from collections.abc import Mapping

from ..errors import Diagnostic
from ._decls import Declarations, Dim, VarDecl
from ._stage import STAGE_TITLES, STAGES, EffectSource, Stage, StageSource
from ._text import code_lines, split_lines

_TOKEN = re.compile(r"[A-Za-z_]\w*|\d+\w*|\S")
_TRUE = ({"true"}, {"1"}, {"(", "true", ")"})
_EXITS = {"break", "return", "discard"}


def _tokens(stage: StageSource) -> list[tuple[str, int]]:
    out = []
    for n, code in enumerate(code_lines(split_lines(stage.text)), start=1):
        if code.lstrip().startswith("#"):
            continue
        out += [(m.group(0), n) for m in _TOKEN.finditer(code)]
    return out


def _matching(tokens: list[tuple[str, int]], i: int, open_: str, close: str) -> int:
    depth = 0
    for j in range(i, len(tokens)):
        t = tokens[j][0]
        if t == open_:
            depth += 1
        elif t == close:
            depth -= 1
            if depth == 0:
                return j
    return len(tokens) - 1


def _body(tokens: list[tuple[str, int]], i: int) -> tuple[int, int]:
    """(first, last) token index of the statement starting at i."""
    if i < len(tokens) and tokens[i][0] == "{":
        return i, _matching(tokens, i, "{", "}")
    j = i
    while j < len(tokens) and tokens[j][0] != ";":
        j += 1
    return i, j


def endless_loops(stage: StageSource) -> list[Diagnostic]:
    toks = _tokens(stage)
    out: list[Diagnostic] = []
    for i, (tok, line) in enumerate(toks):
        if tok not in ("while", "for") or i + 1 >= len(toks) or toks[i + 1][0] != "(":
            continue
        close = _matching(toks, i + 1, "(", ")")
        head = [t for t, _ in toks[i + 2 : close]]
        if tok == "while":
            if i > 0 and toks[i - 1][0] == "}":  # the end of a do ... while: checked from `do`
                continue
            forever = set(head) in _TRUE or head == ["true"]
        else:
            parts = " ".join(head).split(";")
            forever = len(parts) == 3 and parts[1].strip() in ("", "true", "1")
        if not forever:
            continue
        first, last = _body(toks, close + 1)
        if _EXITS & {t for t, _ in toks[first : last + 1]}:
            continue
        path, n, text = stage.locate(line)
        shown = "for (;;)" if tok == "for" else "while (true)"
        out.append(
            Diagnostic(
                "error",
                f"endless loop: {shown} has no break, return or discard, so it "
                "cannot end; the driver would hang (NVIDIA) or silently stop it after "
                "65535 iterations (llvmpipe)",
                path,
                n,
                None,
                STAGE_TITLES[stage.stage],
                text,
            )  # fmt: skip
        )
    for i, (tok, line) in enumerate(toks):
        if tok != "do":
            continue
        first, last = _body(toks, i + 1)
        if last + 2 < len(toks) and toks[last + 1][0] == "while" and toks[last + 2][0] == "(":
            close = _matching(toks, last + 2, "(", ")")
            head = [t for t, _ in toks[last + 3 : close]]
            if set(head) in _TRUE and not (_EXITS & {t for t, _ in toks[first : last + 1]}):
                path, n, text = stage.locate(line)
                out.append(Diagnostic("error", "endless loop: do ... while (true) has no break, return or "
                                      "discard, so it cannot end", path, n, None, STAGE_TITLES[stage.stage], text))  # fmt: skip
    return out


# stages whose inputs are arrays of one element a vertex of the patch or primitive
_ARRAYED_IN = ("tess_control", "tess_eval", "geometry")


def interface_mismatches(
    source: EffectSource, declared: Mapping[Stage, Declarations]
) -> list[Diagnostic]:
    """Outputs and the next stage's inputs of one name whose types differ (`out vec3 vColor;`
    then `in vec4 vColor;`). GL makes that a link error and Mesa refuses it; NVIDIA links it and
    reads what it will, so a shader that runs on one desktop fails on the next. Matched by name
    only where neither side has a location; the per-vertex arrays of tessellation and geometry
    inputs (and tessellation-control outputs) are the element type. Stages glslkit supplied are
    not checked."""
    order = [s for s in STAGES if s in source.stages and s != "compute"]
    out: list[Diagnostic] = []
    for producer, consumer in zip(order, order[1:], strict=False):
        if producer in source.supplied or consumer in source.supplied:
            continue
        if producer not in declared or consumer not in declared:
            continue
        outputs = declared[producer].outputs
        for name, wanted in declared[consumer].inputs.items():
            given = outputs.get(name)
            if given is None or name.startswith("gl_") or given.location is not None \
                    or wanted.location is not None:  # fmt: skip
                continue
            theirs = _element(given, producer == "tess_control")
            ours = _element(wanted, consumer in _ARRAYED_IN)
            if theirs is None or ours is None or theirs == ours:
                continue
            if _declarations(source.stages[producer], name, _OUT) != 1 or _declarations(
                    source.stages[consumer], name, _IN) != 1:  # fmt: skip
                continue  # declared under #if branches the driver decides: not ours to judge
            text = source.stages[consumer].text_at(wanted.path, wanted.line)
            out.append(Diagnostic(
                "error",
                f"the {STAGE_TITLES[consumer]}'s input {name} is {_spelled(wanted, ours)}, the "
                f"{STAGE_TITLES[producer]}'s output is {_spelled(given, theirs)} "
                f"({given.path or source.name}:{given.line}): GL requires one type, so Mesa "
                "refuses to link this and NVIDIA reads undefined values; declare both alike",
                wanted.path, wanted.line, None, STAGE_TITLES[consumer], text,
            ))  # fmt: skip
    return out


_OUT, _IN = frozenset({"out", "varying"}), frozenset({"in", "varying", "attribute"})
_LAYOUT = re.compile(r"\blayout\s*\([^)]*\)")


def _declarations(stage: StageSource, name: str, words: frozenset[str]) -> int:
    """How many statements of the stage's text (every #if branch) declare `name` with one of
    `words`: 1 is a declaration the scanner read for certain."""
    code = _LAYOUT.sub(" ", " ".join(c for c in code_lines(split_lines(stage.text))
                                     if not c.lstrip().startswith("#")))  # fmt: skip
    found = 0
    for statement in re.split(r"[;{}]", code):
        tokens = set(re.findall(r"\w+", statement))
        found += name in tokens and bool(tokens & words) and "(" not in statement
    return found


def _element(var: VarDecl, arrayed: bool) -> tuple[str, tuple[Dim, ...]] | None:
    """(type, array sizes) a variable matches by; None where a size is not known. mat3 and
    mat3x3 are one type."""
    dims = var.dims
    if arrayed and "patch" not in var.qualifiers:
        if not dims:
            return None  # not arrayed where it must be: the driver's own error says so
        dims = dims[1:]
    if any(not isinstance(d, int) for d in dims):
        return None
    return re.sub(r"^(d?mat)([234])$", r"\1\2x\2", var.glsl_type), dims


def _spelled(var: VarDecl, element: tuple[str, tuple[Dim, ...]]) -> str:
    """The type as the file writes it, with the sizes that were compared."""
    return var.glsl_type + "".join(f"[{d}]" for d in element[1])
