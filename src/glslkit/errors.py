"""One exception family: every error a user can cause says what, where, and what to do."""

from __future__ import annotations

from dataclasses import dataclass, field

__all__ = [
    "Diagnostic",
    "DriverError",
    "EffectError",
    "GLError",
    "GpuTimeout",
    "GlslkitError",
    "InputError",
    "LayoutError",
    "ShaderError",
    "UniformError",
    "UsageError",
]


@dataclass(frozen=True)
class Diagnostic:
    """One compiler message mapped back to the user's file."""

    severity: str  # "error" | "warning" | "note"
    message: str
    path: str | None = None
    line: int | None = None
    column: int | None = None
    stage: str | None = None
    source_line: str | None = None
    detail: tuple[str, ...] = ()  # further lines of the same message (overload candidates)
    raw_line: int | None = field(default=None, compare=False)  # the driver's own line number

    def format(self, max_detail: int = 6) -> str:
        where = self.path or "<glslkit>"
        if self.line is not None:
            where += f":{self.line}"
            if self.column is not None:
                where += f":{self.column}"
        stage = f" [{self.stage}]" if self.stage else ""
        text = f"{where}: {self.severity}: {self.message}{stage}"
        if self.source_line is not None and self.line is not None:
            gutter = f"{self.line:>5} | "
            text += f"\n{gutter}{self.source_line.rstrip()}"
            if self.column is not None and self.column >= 1:
                # Keep tabs so the caret lines up under the same glyph.
                lead = "".join(c if c == "\t" else " " for c in self.source_line[: self.column - 1])
                text += f"\n{' ' * 5} | {lead}^"
        shown = self.detail[:max_detail]
        for more in shown:
            text += f"\n{' ' * 5} |   {more}"
        if len(self.detail) > len(shown):
            text += f"\n{' ' * 5} |   ... and {len(self.detail) - len(shown)} more"
        return text


class GlslkitError(Exception):
    """Base of every error glslkit raises on purpose; the CLI prints it without a traceback."""

    exit_code = 1


class InputError(GlslkitError):
    """A file or value given by the user is wrong (missing, malformed, out of range)."""

    def __init__(self, message: str, *, path: str | None = None, line: int | None = None,
                 column: int | None = None):  # fmt: skip
        self.message = message
        self.path = path
        self.line = line
        self.column = column
        super().__init__(f"{self.where}: {message}" if self.where else message)

    @property
    def where(self) -> str:
        """'path:line:col' as far as known, '' without a path."""
        if not self.path:
            return ""
        out = self.path
        if self.line:
            out += f":{self.line}"
            if self.column:
                out += f":{self.column}"
        return out

    def format(self) -> str:
        """One line in the compiler's shape: `path:line:col: error: message`."""
        return f"{self.where}: error: {self.message}" if self.where else f"error: {self.message}"


class EffectError(InputError):
    """An effect file cannot be split into stages or preprocessed (#include, #version)."""


class ShaderError(GlslkitError):
    """Compilation or linking failed; `diagnostics` holds every mapped message."""

    def __init__(self, summary: str, diagnostics: list[Diagnostic]):
        self.summary = summary
        self.diagnostics = diagnostics
        body = "\n".join(d.format() for d in diagnostics)
        super().__init__(f"{body}\n{summary}" if body else summary)

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.severity == "error"]


class UniformError(InputError):
    """A uniform was set to a value of the wrong type or shape, or does not exist."""


class LayoutError(InputError):
    """A uniform or buffer block declaration cannot be laid out or packed."""


class UsageError(GlslkitError):
    """The invocation is wrong (a bad option value, a missing file): exit code 2."""

    exit_code = 2


class GLError(GlslkitError):
    """The driver reported a GL error after an operation: the output cannot be trusted."""


class GpuTimeout(GlslkitError):
    """GPU work did not finish in the time allowed; the worker that ran it was stopped."""


class DriverError(GlslkitError):
    """No usable OpenGL 4 driver: says what was tried and how to fix it."""

    exit_code = 3
