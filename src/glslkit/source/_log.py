"""Driver info logs -> Diagnostics that point into the user's files.

Formats seen in the wild:
  Mesa        0:12(5): error: `foo' undeclared
  NVIDIA      0(12) : error C1008: undefined variable "foo"
  AMD/Intel   ERROR: 0:12: 'foo' : undeclared identifier
"""

from __future__ import annotations

import re

from ..errors import Diagnostic
from ._effect import LINE_BASE, STAGE_TITLES, StageSource

_MESA = re.compile(
    r"^\s*(\d+):(\d+)\((\d+)\):\s*(error|warning|note|preprocessor error)\s*:?\s*(.*)$", re.I
)
_NVIDIA = re.compile(r"^\s*(\d+)\((\d+)\)\s*:\s*(error|warning|note)\s*(\w*)\s*:\s*(.*)$", re.I)
_KHRONOS = re.compile(r"^\s*(ERROR|WARNING|NOTE):\s*(\d+):(\d+):\s*(.*)$", re.I)
_PLAIN = re.compile(r"^\s*(error|warning)\s*:\s*(.*)$", re.I)


def parse_log(log: str, stage: StageSource | None) -> list[Diagnostic]:
    """Every message in a compile or link log, mapped through the stage's source map."""
    out: list[Diagnostic] = []
    title = STAGE_TITLES[stage.stage] if stage else None
    for raw in log.splitlines():
        if not raw.strip():
            continue
        parsed = _parse_line(raw)
        if parsed is None:
            if out and raw.startswith((" ", "\t")):
                last = out[-1]
                out[-1] = Diagnostic(
                    last.severity, f"{last.message} {raw.strip()}", last.path, last.line,
                    last.column, last.stage, last.source_line,
                )  # fmt: skip
            else:
                out.append(Diagnostic("error", raw.strip(), stage=title))
            continue
        severity, source, line, column, message = parsed
        path, text = (None, None)
        if stage is not None and source is not None and line is not None:
            path, text = stage.origin(source, line)
            line = line % LINE_BASE
        out.append(Diagnostic(severity, message, path, line, column, title, text))
    return out


def _parse_line(raw: str) -> tuple[str, int | None, int | None, int | None, str] | None:
    if m := _MESA.match(raw):
        sev = "error" if "error" in m.group(4).lower() else m.group(4).lower()
        return sev, int(m.group(1)), int(m.group(2)), int(m.group(3)), m.group(5).strip()
    if m := _NVIDIA.match(raw):
        code = f" ({m.group(4)})" if m.group(4) else ""
        return m.group(3).lower(), int(m.group(1)), int(m.group(2)), None, m.group(5).strip() + code
    if m := _KHRONOS.match(raw):
        return m.group(1).lower(), int(m.group(2)), int(m.group(3)), None, m.group(4).strip()
    if m := _PLAIN.match(raw):
        return m.group(1).lower(), None, None, None, m.group(2).strip()
    return None
