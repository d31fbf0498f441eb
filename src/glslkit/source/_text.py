"""Line-level reading of GLSL text: decoding, comments, directives. No GL."""

from __future__ import annotations

import re
from pathlib import Path

from ..errors import EffectError

_DIRECTIVE = re.compile(r"^\s*#\s*(\w+)\s*(.*)$")


def read_text(path: Path, display: str) -> str:
    """Read a source file as UTF-8, naming the line of the first bad byte if it is not."""
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise EffectError("file not found", path=display) from None
    except IsADirectoryError:
        raise EffectError("is a folder, not a GLSL file", path=display) from None
    except OSError as exc:
        raise EffectError(f"cannot read: {exc.strerror}", path=display) from None
    return decode(data, display)


def decode(data: bytes, display: str) -> str:
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise EffectError(
            f"byte 0x{data[exc.start]:02x} is not UTF-8 text; save the file as UTF-8",
            path=display,
            line=line,
        ) from None
    return text.removeprefix("\ufeff")


def code_lines(lines: list[str]) -> list[str]:
    """The lines with // and /* */ comments blanked, so directives inside comments are ignored."""
    out: list[str] = []
    in_block = False
    for line in lines:
        result = []
        i = 0
        while i < len(line):
            if in_block:
                end = line.find("*/", i)
                if end < 0:
                    i = len(line)
                else:
                    in_block = False
                    i = end + 2
                    result.append(" ")
                continue
            if line.startswith("//", i):
                break
            if line.startswith("/*", i):
                in_block = True
                i += 2
                continue
            result.append(line[i])
            i += 1
        out.append("".join(result))
    return out


def directive(code: str) -> tuple[str, str] | None:
    """('include', '"file"') for a preprocessor line, else None."""
    m = _DIRECTIVE.match(code)
    return (m.group(1), m.group(2).strip()) if m else None


def check_conditionals(codes: list[str], display: str, first_line: int = 1) -> None:
    """Every #if/#ifdef/#ifndef has its #endif, and no #endif/#else stands alone."""
    stack: list[int] = []
    for n, code in enumerate(codes, start=first_line):
        d = directive(code)
        if d is None:
            continue
        name = d[0]
        if name in ("if", "ifdef", "ifndef"):
            stack.append(n)
        elif name in ("else", "elif") and not stack:
            raise EffectError(f"#{name} without a matching #if", path=display, line=n)
        elif name == "endif":
            if not stack:
                raise EffectError(
                    "#endif without a matching #if/#ifdef; remove it or add the opening #ifdef",
                    path=display,
                    line=n,
                )
            stack.pop()
    if stack:
        raise EffectError("#if/#ifdef is never closed; add an #endif", path=display, line=stack[-1])


_DEFINED = re.compile(r"defined\s*\(?\s*(\w+)\s*\)?")


def active_lines(codes: list[str], defined: set[str]) -> list[bool]:
    """Which lines survive #ifdef/#ifndef/#if defined() for the given macros.

    Expressions it cannot evaluate count as true: good enough to tell stages apart
    in a guard-style file, which is what it is for. #define/#undef update `defined`.
    """
    macros = set(defined)
    keep: list[bool] = []
    # Each frame: (parent active, this branch active, some branch taken)
    stack: list[tuple[bool, bool, bool]] = []

    def active() -> bool:
        return all(frame[1] for frame in stack)

    def evaluate(expr: str) -> bool:
        expr = expr.strip()
        if expr in ("0", "false"):
            return False
        names = _DEFINED.findall(expr)
        if names and re.fullmatch(r"[\s!()&|]*(defined\s*\(?\s*\w+\s*\)?[\s!()&|]*)+", expr):
            py = _DEFINED.sub(lambda m: str(m.group(1) in macros), expr)
            py = py.replace("&&", " and ").replace("||", " or ").replace("!", " not ")
            try:
                return bool(eval(py, {"__builtins__": {}}, {}))  # only True/False/and/or/not
            except SyntaxError:
                return True
        return True

    for code in codes:
        d = directive(code)
        if d is None:
            keep.append(active())
            continue
        name, rest = d
        if name in ("ifdef", "ifndef"):
            word = rest.split()[0] if rest.split() else ""
            value = (word in macros) == (name == "ifdef")
            stack.append((active(), value, value))
            keep.append(False)
        elif name == "if":
            value = evaluate(rest)
            stack.append((active(), value, value))
            keep.append(False)
        elif name == "elif" and stack:
            parent, _, taken = stack[-1]
            value = not taken and evaluate(rest)
            stack[-1] = (parent, value, taken or value)
            keep.append(False)
        elif name == "else" and stack:
            parent, _, taken = stack[-1]
            stack[-1] = (parent, not taken, True)
            keep.append(False)
        elif name == "endif" and stack:
            stack.pop()
            keep.append(False)
        else:
            on = active()
            if on and name == "define" and rest:
                macros.add(rest.split()[0].split("(")[0])
            elif on and name == "undef" and rest:
                macros.discard(rest.split()[0])
            keep.append(on)
    return keep
