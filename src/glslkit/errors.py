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
    "GlslkitWarning",
    "InputError",
    "LayoutError",
    "MissingDependency",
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
        """As a compiler prints it: `path:line:col: severity: message [stage]`, then the source
        line with a caret under the column (1-based) and up to `max_detail` further lines."""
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
    """Base of every error glslkit raises on purpose; the CLI prints it without a traceback.

    Every one renders the same three ways: `format()` for a terminal, `diagnostics` (each
    message with its file, line, column and source line) and `to_json()` for a page or a
    batch index."""

    exit_code = 1
    path: str | None = None
    line: int | None = None
    column: int | None = None

    @property
    def message(self) -> str:
        """The message without its location."""
        return str(self)

    def format(self, prog: str | None = None) -> str:
        """As the terminal shows it: `path:line:col: error: message` where a place is known,
        else `PROG: error: message` (or `error: message`)."""
        return f"{prog}: error: {self}" if prog else f"error: {self}"

    @property
    def diagnostics(self) -> list[Diagnostic]:
        """Every message, each with its place as far as known (one for most errors)."""
        return [Diagnostic("error", self.message, self.path, self.line, self.column)]

    def to_json(self) -> dict[str, object]:
        """{"text": format(), "diagnostics": [{path, line, column, severity, message, source,
        stage}, ...]}: JSON-ready."""
        return {"text": self.format(), "kind": type(self).__name__, "diagnostics": [
            {"path": d.path, "line": d.line, "column": d.column, "severity": d.severity,
             "message": d.message, "source": d.source_line, "stage": d.stage}
            for d in self.diagnostics
        ]}  # fmt: skip


class InputError(GlslkitError):
    """A file or value given by the user is wrong (missing, malformed, out of range)."""

    def __init__(self, message: str, *, path: str | None = None, line: int | None = None,
                 column: int | None = None):  # fmt: skip
        self._message = message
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

    @property
    def message(self) -> str:
        """The message without its location (`where`)."""
        return self._message

    def __reduce__(self) -> tuple:  # pickles whole (worker processes send errors back)
        return (_rebuild, (type(self), (self._message,), {"path": self.path, "line": self.line,
                                                          "column": self.column}))  # fmt: skip

    def format(self, prog: str | None = None) -> str:
        """One line in the compiler's shape: `path:line:col: error: message`."""
        if self.where:
            return f"{self.where}: error: {self.message}"
        return f"{prog}: error: {self.message}" if prog else f"error: {self.message}"


class EffectError(InputError):
    """An effect file cannot be split into stages or preprocessed (#include, #version)."""


class ShaderError(GlslkitError):
    """Compilation or linking failed; `diagnostics` holds every mapped message."""

    def __init__(self, summary: str, diagnostics: list[Diagnostic]):
        self.summary = summary
        self._diagnostics = list(diagnostics)
        body = "\n".join(d.format() for d in diagnostics)
        super().__init__(f"{body}\n{summary}" if body else summary)

    @property
    def message(self) -> str:
        """The summary ('FILE: 2 errors in the fragment shader', 'FILE: linking failed') without
        the mapped messages."""
        return self.summary

    def __reduce__(self) -> tuple:
        return (_rebuild, (type(self), (self.summary, self._diagnostics), {}))

    @property
    def diagnostics(self) -> list[Diagnostic]:
        """Every mapped message (errors, warnings, notes) in order, each with its file, line,
        column, stage and source line; the summary as one error when the driver gave none."""
        return self._diagnostics or [Diagnostic("error", self.summary)]

    def format(self, prog: str | None = None) -> str:
        """Every mapped message (with its source line and caret), then the summary."""
        return str(self)

    @property
    def errors(self) -> list[Diagnostic]:
        """The diagnostics of severity 'error' (warnings and notes left out)."""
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
    """No usable OpenGL 4 driver: says what was tried and how to fix it (exit code 3)."""

    exit_code = 3


class MissingDependency(DriverError):
    """This machine lacks an optional package or tool the request needs (trimesh, imageio,
    Ray, glfw, playwright, glslang): exit code 3, as a missing driver, with the line that
    installs it; `path` names the file that needed it."""

    def __init__(self, message: str, *, path: str | None = None):
        self._message, self.path = message, path
        super().__init__(f"{path}: {message}" if path else message)

    @property
    def message(self) -> str:
        """The message without its path."""
        return self._message

    def __reduce__(self) -> tuple:  # pickles whole (worker processes send errors back)
        return (_rebuild, (type(self), (self._message,), {"path": self.path}))

    def format(self, prog: str | None = None) -> str:
        """`path: error: message` with a path, else `PROG: error: message`."""
        if self.path:
            return f"{self.path}: error: {self.message}"
        return f"{prog}: error: {self.message}" if prog else f"error: {self.message}"


class GlslkitWarning(UserWarning):
    """Something the user probably did not mean, that still works (a sampler with no texture,
    a uniform the driver optimised out)."""


def _rebuild(cls: type, args: tuple, kwargs: dict) -> GlslkitError:
    return cls(*args, **kwargs)
