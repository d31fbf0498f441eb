"""Line-level reading of GLSL text: decoding, GLSL's line breaks, comments, directives. No GL."""

from __future__ import annotations

import re
from pathlib import Path

from .._files import read_bytes
from ..errors import EffectError

_DIRECTIVE = re.compile(r"^\s*#\s*(\w*)\s*(.*)$")
_BREAK = re.compile(r"\r\n|\r|\n")


def read_text(path: Path, display: str) -> str:
    """Read a source file as UTF-8 (regular files only, size-limited), naming the bad line."""
    return decode(read_bytes(path, "source", EffectError, display), display)


def decode(data: bytes, display: str) -> str:
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = len(_BREAK.findall(data[: exc.start].decode("latin-1"))) + 1
        raise EffectError(
            f"byte 0x{data[exc.start]:02x} is not UTF-8 text; save the file as UTF-8",
            path=display,
            line=line,
        ) from None
    if "\x00" in text:
        line = len(_BREAK.findall(text[: text.index("\x00")])) + 1
        raise EffectError("a NUL byte: this is not a text file", path=display, line=line)
    return text.removeprefix("\ufeff")


def split_lines(text: str) -> list[str]:
    """Lines as GLSL counts them: only CR, LF and CRLF end a line (not form feed, NEL, U+2028)."""
    lines = _BREAK.split(text)
    if lines and lines[-1] == "":
        lines.pop()
    return lines


_COMMENT = re.compile(r"//[^\n]*|/\*.*?(?:\*/|\Z)", re.S)


def _blank(m: re.Match[str]) -> str:
    text = m.group(0)
    if text.startswith("//"):
        return ""
    # a block comment: its line breaks kept, one space where it ends (none if never closed)
    return "\n" * text.count("\n") + (" " if text.endswith("*/") and len(text) >= 4 else "")


def code_lines(lines: list[str]) -> list[str]:
    """The lines with // and /* */ comments replaced by one space each, so that directives and
    declarations inside comments are not read."""
    if not lines:
        return []
    return _COMMENT.sub(_blank, "\n".join(lines)).split("\n")


def block_comment_starts(lines: list[str]) -> list[bool]:
    """For each line, whether it begins inside a /* */ comment."""
    out: list[bool] = []
    in_block = False
    for line in lines:
        out.append(in_block)
        i = 0
        while True:
            if in_block:
                end = line.find("*/", i)
                if end < 0:
                    break
                in_block, i = False, end + 2
            else:
                a, b = line.find("//", i), line.find("/*", i)
                if b < 0 or (0 <= a < b):
                    break
                in_block, i = True, b + 2
    return out


def directive(code: str) -> tuple[str, str] | None:
    """('include', '"file"') for a preprocessor line, else None."""
    m = _DIRECTIVE.match(code)
    return (m.group(1), m.group(2).strip()) if m else None


def collapsed_columns(line: str, in_comment: bool = False) -> list[int]:
    """Mesa's glcpp turns every run of whitespace and comments into one space before the
    compiler sees a line, so its columns count in that collapsed text. Index k of the result
    is the 0-based column in `line` of collapsed character k."""
    out: list[int] = []
    i, n = 0, len(line)
    gap = False
    gap_at = 0
    while i < n:
        if in_comment:
            end = line.find("*/", i)
            if end < 0:
                i = n
                break
            in_comment = False
            i = end + 2
            continue
        if line.startswith("//", i):
            if not gap:
                gap, gap_at = True, i
            i = n
            break
        if line.startswith("/*", i):
            if not gap:
                gap, gap_at = True, i
            in_comment = True
            i += 2
            continue
        ch = line[i]
        if ch in " \t\v\f":
            if not gap:
                gap, gap_at = True, i
            i += 1
            continue
        if gap:
            out.append(gap_at)
            gap = False
        out.append(i)
        i += 1
    if gap:
        out.append(gap_at)
    return out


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
