"""Mistakes the driver accepts but runs badly: a loop that can never end. No GL.

llvmpipe stops any loop after 65,535 iterations without a word, so an endless loop renders
something and exits 0; NVIDIA runs it until the GPU watchdog or glslkit's timeout. A loop
whose condition is constant-true and whose body has no break, return or discard cannot end,
whatever the inputs: glslkit refuses it at compile time, with its line.
"""

from __future__ import annotations

import re

from ..errors import Diagnostic
from ._stage import STAGE_TITLES, StageSource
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
