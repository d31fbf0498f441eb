"""Driver info logs -> Diagnostics that point into the user's files.

Formats seen in the wild:
  Mesa        0:12(5): error: `foo' undeclared
  NVIDIA      0(12) : error C1008: undefined variable "foo"
  AMD/Intel   ERROR: 0:12: 'foo' : undeclared identifier

glslkit gives the driver one source string with no #line directives, so the line number is
the line of the compiled text, and the stage's line map finds the file and line.
"""

from __future__ import annotations

import re
from collections.abc import Mapping

from ..errors import Diagnostic
from ._stage import INJECTED, STAGE_TITLES, Stage, StageSource
from ._text import collapsed_columns

_MESA = re.compile(
    r"^\s*(\d+):(\d+)\((\d+)\):\s*(error|warning|note|preprocessor error|preprocessor warning)\s*:?\s?(.*)$",
    re.I,
)
_NVIDIA = re.compile(r"^\s*(\d+)\((\d+)\)\s*:\s*(error|warning|note)\s*(\w*)\s*:\s*(.*)$", re.I)
_NVIDIA_NO_LINE = re.compile(r"^\s*\((\d+)\)\s*:\s*(error|warning|note)\s*(\w*)\s*:\s*(.*)$", re.I)
_KHRONOS = re.compile(r"^\s*(ERROR|WARNING|NOTE):\s*(\d+):(\d+):\s*(.*)$", re.I)
_PLAIN = re.compile(r"^\s*(error|warning)\s*:\s*(.*)$", re.I)
_BANNER = re.compile(
    r"^\s*(GLSL (Compiler|Linker) failed|[a-z_]+_shader|compute_shader|Program|=+|-+|"
    r"(Vertex|Fragment|Geometry|Tessellation \w+|Compute) info|ERROR: \d+ compilation errors?\..*)\s*$",
    re.I,
)
_INFO = re.compile(
    r"^\s*(Vertex|Tessellation control|Tessellation evaluation|Geometry|Fragment|Compute) info\s*$",
    re.I,
)
_INFO_STAGES: dict[str, Stage] = {"vertex": "vertex", "tessellation control": "tess_control",
                                  "tessellation evaluation": "tess_eval", "geometry": "geometry",
                                  "fragment": "fragment", "compute": "compute"}  # fmt: skip
_UNTERMINATED = re.compile(r"unterminated comment|end of file in comment|EOF inside comment", re.I)
_AT_END = re.compile(r'"<EOF>"|unexpected \$end|unexpected end of file', re.I)
_NAMES = re.compile(r"`([A-Za-z_]\w*)'|\"([A-Za-z_]\w*)\"|'([A-Za-z_]\w*)'")


def parse_log(log: str, stage: StageSource | None) -> list[Diagnostic]:
    """Every message in a compile or link log, mapped through the stage's line map."""
    out: list[Diagnostic] = []
    title = STAGE_TITLES[stage.stage] if stage else None
    for raw in log.splitlines():
        if not raw.strip() or _BANNER.match(raw):
            continue
        parsed = _parse_line(raw)
        if parsed is None:
            if out and raw.startswith((" ", "\t")):
                out[-1] = _extend(out[-1], raw.strip())
            else:
                out.append(Diagnostic("error", raw.strip(), stage=title))
            continue
        severity, line, column, message, mesa = parsed
        # Mesa lists overload candidates as further "errors" at the same place, indented
        if (
            out
            and message[:1].isspace()
            and out[-1].raw_line == line
            and out[-1].severity == severity
        ):
            out[-1] = _detail(out[-1], message.strip())
            continue
        message = message.strip()
        path, text, fline = None, None, None
        if stage is not None and line is not None:
            path, fline, text = stage.locate(line)
            if mesa and column is not None and text is not None:
                column = _user_column(text, column, stage.in_comment_at(line))
            elif column is None and text is not None:
                column = _named_column(message, text)
        if stage is not None and _UNTERMINATED.search(message) and path not in (None, INJECTED):
            opens = stage.open_comment(path)  # the driver names the end; the fix is at the start
            if opens is not None:
                fline, column = opens
                text = stage.text_at(path, fline)
                message = f"{message} (the comment opens here and is never closed with */)"
        if stage is not None and path is not None and path.startswith("<SPIRV-Cross of"):
            found = _users_line(stage, message)  # a Vulkan stage: the line of the user's own file
            if found is not None:
                path, fline, text = found
                column = _named_column(message, text)
        at_end = path in (None, INJECTED) and _AT_END.search(message)
        if stage is not None and stage.line_map and at_end:
            # NVIDIA puts the end of the file on no line of the text: it is the user's last line
            path, fline, text = stage.locate(len(stage.line_map))
        out.append(Diagnostic(severity, message, path, fline if path else line, column, title, text,
                              raw_line=line))  # fmt: skip
    return out


def _users_line(stage: StageSource, message: str) -> tuple[str, int, str] | None:
    """(file, line, text) of the first line of the stage's own files (not glslkit's, not a
    translation's) that names the first name `message` quotes; None without one."""
    names = [next(g for g in m if g) for m in _NAMES.findall(message)]
    return stage.first_use(names[0]) if names else None


def _extend(d: Diagnostic, more: str) -> Diagnostic:
    return Diagnostic(d.severity, f"{d.message} {more}", d.path, d.line, d.column, d.stage,
                      d.source_line, d.detail, d.raw_line)  # fmt: skip


def _detail(d: Diagnostic, more: str) -> Diagnostic:
    return Diagnostic(d.severity, d.message, d.path, d.line, d.column, d.stage, d.source_line,
                      (*d.detail, more), d.raw_line)  # fmt: skip


def _user_column(text: str, column: int, in_comment: bool) -> int | None:
    """Mesa's 1-based column in its whitespace-collapsed line -> the column in the user's line."""
    cols = collapsed_columns(text, in_comment)
    if 1 <= column <= len(cols):
        return cols[column - 1] + 1
    return None


def _named_column(message: str, text: str) -> int | None:
    """The 1-based column of the one name a message quotes, where the line has it once: NVIDIA
    and AMD/Intel logs give a line but no column (`undefined variable "intensity"`)."""
    for m in _NAMES.finditer(message):
        name = next(g for g in m.groups() if g)
        hits = [h.start() for h in re.finditer(rf"\b{re.escape(name)}\b", text)]
        if len(hits) == 1:
            return hits[0] + 1
    return None


def _parse_line(raw: str) -> tuple[str, int | None, int | None, str, bool] | None:
    """(severity, compiled line, column, message, is Mesa) of one log line."""
    if m := _MESA.match(raw):
        sev = "error" if "error" in m.group(4).lower() else m.group(4).lower().split()[-1]
        return sev, int(m.group(2)), int(m.group(3)), m.group(5), True
    if m := _NVIDIA.match(raw):
        code = f" ({m.group(4)})" if m.group(4) else ""
        return m.group(3).lower(), int(m.group(2)), None, m.group(5).strip() + code, False
    if m := _NVIDIA_NO_LINE.match(raw):  # "(0) : error C3001: no program defined"
        code = f" ({m.group(3)})" if m.group(3) else ""
        return m.group(2).lower(), None, None, m.group(4).strip() + code, False
    if m := _KHRONOS.match(raw):
        return m.group(1).lower(), int(m.group(3)), None, m.group(4).strip(), False
    if m := _PLAIN.match(raw):
        return m.group(1).lower(), None, None, m.group(2).strip(), False
    return None


def parse_link_log(log: str, stages: Mapping[Stage, StageSource],
                   declared: Mapping[Stage, object]) -> list[Diagnostic]:  # fmt: skip
    """A link log; each message that names a variable points at its declaration, one that
    names an undefined function at its call; NVIDIA's, which heads each stage's part ("Fragment
    info") and numbers its lines, through that stage's line map.

    `declared` maps stages to source.Declarations (inputs, outputs, uniforms, blocks).
    """
    out = []
    for section, text in _sections(log):
        st = stages.get(section) if section else None
        for d in parse_log(text, st):
            if st is not None and d.line is not None and d.path not in (None, INJECTED):
                out.append(d)  # NVIDIA's "Fragment info" part gives that stage's line: mapped
                continue
            out.append(_placed(d, section, stages, declared))
    return out


def _sections(log: str) -> list[tuple[Stage | None, str]]:
    """A link log cut where NVIDIA heads each stage's messages ("Fragment info"): (stage or
    None, text)."""
    out: list[tuple[Stage | None, str]] = []
    stage: Stage | None = None
    lines: list[str] = []
    for raw in log.splitlines():
        m = _INFO.match(raw)
        if m is None:
            lines.append(raw)
            continue
        if lines:
            out.append((stage, "\n".join(lines)))
        stage, lines = _INFO_STAGES[m.group(1).lower()], []
    if lines or not out:
        out.append((stage, "\n".join(lines)))
    return out


def _placed(d: Diagnostic, section: Stage | None, stages: Mapping[Stage, StageSource],
            declared: Mapping[Stage, object]) -> Diagnostic:  # fmt: skip
    """A link message with no line of its own, placed at the declaration or call it names,
    else on the files linked."""
    names = [next(g for g in m.groups() if g) for m in _NAMES.finditer(d.message)]
    where = _declaration(d.message, names, stages, declared) or _use_site(d.message, stages)
    if where is None and section is not None and section in stages and (
            "no program defined" in d.message):  # fmt: skip
        st = stages[section]  # NVIDIA's words for a stage without main()
        if len(st.files) > 1 and st.files[1] != INJECTED:
            where = (st.files[1], None, None, section)
    if where is None:  # no place to point at: say which stages were linked, from which files
        files = list(
            dict.fromkeys(f for st in stages.values() for f in st.files[1:2] if f != INJECTED)
        )
        linked = ", ".join(STAGE_TITLES[s].removesuffix(" shader") for s in stages)
        return Diagnostic(d.severity, d.message, " + ".join(files) or None, None, None,
                          f"linking the {linked} shaders", None, d.detail)  # fmt: skip
    path, line, text, stage = where
    if path.startswith("<SPIRV-Cross of") and stage in stages:  # a Vulkan stage: the user's line
        path, line, text = _users_line(stages[stage], d.message) or (path, line, text)
    return Diagnostic(d.severity, d.message, path, line, None, STAGE_TITLES[stage], text,
                      d.detail)  # fmt: skip


def _declaration(message: str, names: list[str], stages: Mapping[Stage, StageSource],
                 declared: Mapping[Stage, object]) -> tuple[str, int, str | None, Stage] | None:  # fmt: skip
    """(path, line, text, stage) of the first named declaration, preferring the stage the
    message names last ("... but fragment shader input ...")."""
    lowered = message.lower()

    def named_at(s: Stage) -> int:  # where the message last names stage s (-1: nowhere)
        title = STAGE_TITLES[s].removesuffix(" shader")  # "tessellation evaluation", "vertex"
        words = {title, s.replace("_", " "), title.replace("tessellation", "tess")}
        return max(lowered.rfind(w) for w in words)

    order = sorted(stages, key=lambda s: -named_at(s))
    for name in names:
        for stage in order:
            decls = declared.get(stage)
            if decls is None:
                continue
            for table in ("inputs", "outputs", "uniforms"):
                var = getattr(decls, table, {}).get(name)
                if var is not None and getattr(var, "path", None):
                    return var.path, var.line, stages[stage].text_at(var.path, var.line), stage
            for block in [*getattr(decls, "blocks", []), *getattr(decls, "in_blocks", []),
                          *getattr(decls, "out_blocks", [])]:  # fmt: skip
                if name in (block.name, block.instance) and block.path:
                    return (
                        block.path,
                        block.line,
                        stages[stage].text_at(block.path, block.line),
                        stage,
                    )
    return None


def _use_site(
    message: str, stages: Mapping[Stage, StageSource]
) -> tuple[str, int | None, str | None, Stage] | None:
    """Where a link message with no variable points: the first call of an unresolved
    function, or the stage file that lacks main()."""
    # Mesa: unresolved reference to function `shade'; NVIDIA: call to undefined function
    # "vec4 shade();" (its whole prototype)
    m = re.search(r"(?:unresolved reference to|call to undefined) function\s*[`'\"]?(?:[\w\[\]]+\s+)?(\w+)",
                  message)  # fmt: skip
    if m:
        call = re.compile(rf"\b{re.escape(m.group(1))}\s*\(")
        for stage, st in stages.items():
            for n, text in enumerate(st.text.split("\n"), start=1):
                code = text.split("//", 1)[0]
                if call.search(code) and not re.search(
                    rf"\b\w+\s+{re.escape(m.group(1))}\s*\(", code
                ):
                    path, line, source_line = st.locate(n)
                    return path, line, source_line, stage
    m = re.search(r"(\w+(?: \w+)?) shader lacks [`'\"]?main", message)
    if m:
        for stage, st in stages.items():
            if STAGE_TITLES[stage].startswith(m.group(1).lower()) and len(st.files) > 1:
                return st.files[1], None, None, stage
    return None
