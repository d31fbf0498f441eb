"""Effect files: split into stages, expand #include, place #version, map every line back."""

from __future__ import annotations

import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

from ..errors import EffectError
from ._text import check_conditionals, code_lines, decode, directive, read_text

Stage = Literal["vertex", "tess_control", "tess_eval", "geometry", "fragment", "compute"]
STAGES: tuple[Stage, ...] = (
    "vertex",
    "tess_control",
    "tess_eval",
    "geometry",
    "fragment",
    "compute",
)
STAGE_TITLES: dict[Stage, str] = {
    "vertex": "vertex shader",
    "tess_control": "tessellation control shader",
    "tess_eval": "tessellation evaluation shader",
    "geometry": "geometry shader",
    "fragment": "fragment shader",
    "compute": "compute shader",
}

_SECTION_NAMES: dict[str, Stage] = {}
for _stage, _names in {
    "vertex": "vertex vert vs",
    "tess_control": "tesscontrol tessellationcontrol tesc tcs hull control",
    "tess_eval": "tesseval tessevaluation tessellationevaluation tese tes domain evaluation",
    "geometry": "geometry geom gs",
    "fragment": "fragment frag fs pixel",
    "compute": "compute comp cs",
}.items():
    for _n in _names.split():
        _SECTION_NAMES[_n] = _stage  # type: ignore[assignment]

GUARDS: dict[Stage, tuple[str, str]] = {
    "vertex": ("_VERTEX_", "VERTEX_SHADER"),
    "tess_control": ("_TESSCONTROL_", "TESS_CONTROL_SHADER"),
    "tess_eval": ("_TESSEVAL_", "TESS_EVALUATION_SHADER"),
    "geometry": ("_GEOMETRY_", "GEOMETRY_SHADER"),
    "fragment": ("_FRAGMENT_", "FRAGMENT_SHADER"),
    "compute": ("_COMPUTE_", "COMPUTE_SHADER"),
}
_GUARD_STAGE = {macro: stage for stage, macros in GUARDS.items() for macro in macros}

EXTENSIONS: dict[str, Stage] = {
    ".vert": "vertex",
    ".vs": "vertex",
    ".tesc": "tess_control",
    ".tcs": "tess_control",
    ".tese": "tess_eval",
    ".tes": "tess_eval",
    ".geom": "geometry",
    ".gs": "geometry",
    ".frag": "fragment",
    ".fs": "fragment",
    ".comp": "compute",
    ".cs": "compute",
}

_SECTION = re.compile(r"^--\s*([A-Za-z]\w*)(?:\.[\w.]*)?\s*$")
_GUARD_USE = re.compile(
    r"^\s*#\s*(?:ifdef|ifndef|if|elif)\b.*?\b(" + "|".join(_GUARD_STAGE) + r")\b"
)
_INCLUDE = re.compile(r'^\s*(?:"([^"]+)"|<([^>]+)>)\s*$')

INJECTED = "<glslkit>"
# Mesa 22 drops the source-string number of `#line N S` from semantic errors ("0:12(5)"),
# so each file's lines are also numbered from its own base: line L of source S is
# compiled as S * LINE_BASE + L, and any driver's line number alone finds the file.
LINE_BASE = 100_000


@dataclass(frozen=True)
class StageSource:
    """The text one stage is compiled from, and where each of its lines came from."""

    stage: Stage
    text: str
    files: tuple[str, ...]  # source-string number -> display path ("<glslkit>" for 0)
    file_lines: tuple[tuple[str, ...], ...]  # source-string number -> that file's lines
    defines: frozenset[str]  # macros defined for this stage (guards, --define)

    def origin(self, source: int, line: int) -> tuple[str, str | None]:
        """(display path, text of that line) for a driver's (source string, line)."""
        if line >= LINE_BASE:
            source, line = divmod(line, LINE_BASE)
        if 0 <= source < len(self.files):
            lines = self.file_lines[source]
            text = lines[line - 1] if 1 <= line <= len(lines) else None
            return self.files[source], text
        return f"<source {source}>", None


@dataclass(frozen=True)
class EffectSource:
    """Every stage of an effect, ready for the driver."""

    name: str
    style: Literal["sections", "guards", "files"]
    stages: dict[Stage, StageSource]
    version: str
    notes: tuple[str, ...] = field(default=())

    @property
    def is_compute(self) -> bool:
        return "compute" in self.stages


@dataclass
class _Options:
    defines: Mapping[str, str | None]
    include_path: tuple[Path, ...]
    default_version: str


def _display(path: Path) -> str:
    try:
        rel = os.path.relpath(path)
    except ValueError:
        return str(path)
    return rel if not rel.startswith("..") else str(path)


class _Unit:
    """One file as lines, with its comment-free view."""

    def __init__(self, path: Path | None, display: str, text: str):
        self.path = path
        self.display = display
        self.lines = text.splitlines()
        self.codes = code_lines(self.lines)


class _Builder:
    """Assembles one stage's text: #version, injected defines, then files under #line."""

    def __init__(self, options: _Options, roots: tuple[Path, ...]):
        self.options = options
        self.roots = roots
        self.files: list[str] = [INJECTED]
        self.file_lines: list[tuple[str, ...]] = [()]
        self.numbers: dict[str, int] = {}
        self.out: list[str] = []
        self.once: set[Path] = set()

    def number(self, unit: _Unit) -> int:
        key = str(unit.path) if unit.path else unit.display
        if key not in self.numbers:
            self.numbers[key] = len(self.files)
            self.files.append(unit.display)
            self.file_lines.append(tuple(unit.lines))
        return self.numbers[key]

    def emit(self, unit: _Unit, start: int, end: int, chain: tuple[Path, ...]) -> None:
        """Lines start..end (1-based, inclusive) of `unit`, with includes expanded."""
        n = self.number(unit)
        self.out.append(f"#line {n * LINE_BASE + start} {n}")
        for lineno in range(start, end + 1):
            code = unit.codes[lineno - 1]
            d = directive(code)
            if d and d[0] == "version":
                self.out.append("")  # placed at the top by the caller
            elif d and d[0] == "include":
                child = self.resolve(unit, lineno, d[1], chain)
                if child is not None:
                    self.emit(child, 1, len(child.lines), (*chain, child.path))  # type: ignore[arg-type]
                self.out.append(f"#line {n * LINE_BASE + lineno + 1} {n}")
            elif d and d[0] == "pragma" and d[1] == "once":
                self.out.append("")
            else:
                self.out.append(unit.lines[lineno - 1])

    def resolve(self, unit: _Unit, lineno: int, arg: str, chain: tuple[Path, ...]) -> _Unit | None:
        m = _INCLUDE.match(arg)
        if not m:
            raise EffectError(
                f'malformed #include {arg!r}; write #include "file.glsl"',
                path=unit.display,
                line=lineno,
            )
        name = m.group(1) or m.group(2)
        here = unit.path.parent if unit.path else Path.cwd()
        candidates = [here / name, *(p / name for p in self.options.include_path)]
        found = next((c for c in candidates if c.is_file()), None)
        if found is None:
            looked = ", ".join(_display(c.parent) for c in candidates)
            raise EffectError(
                f'#include "{name}": no such file (looked in {looked}); '
                "add its folder with --include-path",
                path=unit.display,
                line=lineno,
            )
        real = found.resolve()
        if not any(real.is_relative_to(root) for root in self.roots):
            allowed = ", ".join(_display(r) for r in self.roots)
            raise EffectError(
                f'#include "{name}" resolves to {real}, outside the allowed roots ({allowed}); '
                "add its folder with --include-path if it is meant to be included",
                path=unit.display,
                line=lineno,
            )
        if real in chain:
            names = " -> ".join(_display(p) for p in (*chain, real))
            raise EffectError(f"#include cycle: {names}", path=unit.display, line=lineno)
        if real in self.once:
            return None
        child = _Unit(real, _display(real), read_text(real, _display(real)))
        check_conditionals(child.codes, child.display)
        for i, code in enumerate(child.codes, start=1):
            d = directive(code)
            if d and d[0] == "version":
                raise EffectError(
                    "#version belongs in the main effect file, not in an included file",
                    path=child.display,
                    line=i,
                )
            if d and d[0] == "pragma" and d[1] == "once":
                self.once.add(real)
        return child

    def finish(self, stage: Stage, version: str, defines: dict[str, str | None]) -> StageSource:
        head = [f"#version {version}"]
        head += [
            f"#define {k} {v}" if v is not None else f"#define {k}" for k, v in defines.items()
        ]
        self.file_lines[0] = tuple(head)
        return StageSource(
            stage=stage,
            text="\n".join(head + self.out) + "\n",
            files=tuple(self.files),
            file_lines=tuple(self.file_lines),
            defines=frozenset(defines),
        )


def _find_version(unit: _Unit, start: int, end: int) -> tuple[str, int] | None:
    for lineno in range(start, end + 1):
        d = directive(unit.codes[lineno - 1])
        if d and d[0] == "version":
            return " ".join(d[1].split()), lineno
    return None


def _check_version(version: str, unit: _Unit, lineno: int) -> str:
    parts = version.split()
    if not parts or not parts[0].isdigit():
        raise EffectError(
            f"malformed #version {version!r}; write e.g. #version 400 core",
            path=unit.display,
            line=lineno,
        )
    if len(parts) > 1 and parts[1] == "compatibility":
        raise EffectError(
            "#version ... compatibility is not available: glslkit runs a core-profile context "
            "(no gl_ModelViewMatrix and friends; pass matrices as uniforms). Use 'core'.",
            path=unit.display,
            line=lineno,
        )
    if int(parts[0]) < 330:
        raise EffectError(
            f"#version {parts[0]} predates GLSL 3.30; the lecture's features need #version 400 core",
            path=unit.display,
            line=lineno,
        )
    return version


def _user_defines(options: _Options) -> dict[str, str | None]:
    out: dict[str, str | None] = {}
    for name, value in options.defines.items():
        if not re.fullmatch(r"[A-Za-z_]\w*", name):
            raise EffectError(f"--define {name!r}: not a macro name")
        out[name] = value
    return out


def _sections(unit: _Unit) -> list[tuple[Stage, int, int]]:
    """(stage, first body line, last body line) for each `-- Stage` header."""
    heads: list[tuple[Stage, int]] = []
    for lineno, (line, code) in enumerate(zip(unit.lines, unit.codes, strict=True), start=1):
        m = _SECTION.match(line)
        if not m or not code.startswith("--"):
            continue
        key = m.group(1).lower().replace("_", "")
        stage = _SECTION_NAMES.get(key)
        if stage is None:
            raise EffectError(
                f"unknown stage '-- {m.group(1)}'; sections are -- Vertex, -- TessControl, "
                "-- TessEval, -- Geometry, -- Fragment, -- Compute",
                path=unit.display,
                line=lineno,
            )
        if any(s == stage for s, _ in heads):
            raise EffectError(f"a second '-- {m.group(1)}' section", path=unit.display, line=lineno)
        heads.append((stage, lineno))
    out = []
    for i, (stage, lineno) in enumerate(heads):
        end = heads[i + 1][1] - 1 if i + 1 < len(heads) else len(unit.lines)
        out.append((stage, lineno + 1, end))
    return out


def _guards(unit: _Unit) -> list[Stage]:
    found: list[Stage] = []
    for code in unit.codes:
        m = _GUARD_USE.match(code)
        if m and _GUARD_STAGE[m.group(1)] not in found:
            found.append(_GUARD_STAGE[m.group(1)])
    return [s for s in STAGES if s in found]


def _version_for(
    unit: _Unit, ranges: list[tuple[int, int]], options: _Options, notes: list[str]
) -> str:
    for start, end in ranges:
        found = _find_version(unit, start, end)
        if found:
            return _check_version(found[0], unit, found[1])
    note = (
        f"{unit.display}: no #version; using #version {options.default_version} "
        "(a file without #version would mean GLSL 1.10)"
    )
    if note not in notes:
        notes.append(note)
    return options.default_version


def _validate(stages: dict[Stage, StageSource], name: str) -> None:
    if not stages:
        raise EffectError(
            "no shader stage found: start one with '-- Vertex' (section style) or wrap it in "
            "'#ifdef _VERTEX_' ... '#endif' (guard style), or pass files named *.vert, *.frag ...",
            path=name,
        )
    if "compute" in stages and len(stages) > 1:
        others = ", ".join(STAGE_TITLES[s] for s in stages if s != "compute")
        raise EffectError(
            f"a compute shader cannot share a program with {others}; put it in its own effect",
            path=name,
        )
    if "compute" not in stages and "vertex" not in stages:
        raise EffectError("the effect has no vertex stage; every draw needs one", path=name)
    if "tess_control" in stages and "tess_eval" not in stages:
        raise EffectError(
            "a tessellation control stage needs a tessellation evaluation stage (-- TessEval)",
            path=name,
        )


def _assemble_single(
    unit: _Unit, options: _Options, roots: tuple[Path, ...], notes: list[str]
) -> tuple[str, dict[Stage, StageSource]]:
    stages: dict[Stage, StageSource] = {}
    sections = _sections(unit)
    n = len(unit.lines)
    if sections:
        preamble_end = sections[0][1] - 2  # the line before the first header
        for stage, start, end in sections:
            version = _version_for(unit, [(start, end), (1, preamble_end)], options, notes)
            b = _Builder(options, roots)
            root = unit.path.resolve() if unit.path else Path.cwd()
            if preamble_end >= 1:
                b.emit(unit, 1, preamble_end, (root,))
            b.emit(unit, start, end, (root,))
            stages[stage] = b.finish(stage, version, _user_defines(options))
        return "sections", stages
    version = _version_for(unit, [(1, n)], options, notes)
    for stage in _guards(unit):
        b = _Builder(options, roots)
        root = unit.path.resolve() if unit.path else Path.cwd()
        b.emit(unit, 1, n, (root,))
        defines: dict[str, str | None] = {macro: "1" for macro in GUARDS[stage]}
        defines.update(_user_defines(options))
        stages[stage] = b.finish(stage, version, defines)
    return "guards", stages


def _roots(paths: Sequence[Path], options: _Options) -> tuple[Path, ...]:
    roots = [p.resolve().parent for p in paths] + [p.resolve() for p in options.include_path]
    return tuple(dict.fromkeys(roots))


def load_effect(
    paths: str | os.PathLike | Sequence[str | os.PathLike],
    *,
    defines: Mapping[str, str | None] | None = None,
    include_path: Sequence[str | os.PathLike] = (),
    default_version: str = "400 core",
) -> EffectSource:
    """Read an effect: one file (section or guard style) or one file per stage."""
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    files = [Path(p) for p in paths]
    if not files:
        raise EffectError("no effect file given")
    options = _Options(dict(defines or {}), tuple(Path(p) for p in include_path), default_version)
    roots = _roots(files, options)
    notes: list[str] = []
    units = []
    for f in files:
        display = _display(f) if f.is_absolute() else str(f)
        unit = _Unit(f, display, read_text(f, display))
        check_conditionals(unit.codes, unit.display)
        units.append(unit)
    if len(units) == 1 and _stage_of_file(files[0]) is None:
        style, stages = _assemble_single(units[0], options, roots, notes)
    else:
        style, stages = "files", {}
        for f, unit in zip(files, units, strict=True):
            stage = _stage_of_file(f)
            if stage is None:
                exts = " ".join(EXTENSIONS)
                raise EffectError(
                    f"cannot tell which stage this file is; name it with one of {exts}",
                    path=unit.display,
                )
            if stage in stages:
                raise EffectError(f"a second {STAGE_TITLES[stage]} file", path=unit.display)
            version = _version_for(unit, [(1, len(unit.lines))], options, notes)
            b = _Builder(options, roots)
            b.emit(unit, 1, len(unit.lines), (f.resolve(),))
            stages[stage] = b.finish(stage, version, _user_defines(options))
    name = units[0].display
    _validate(stages, name)
    ordered = {s: stages[s] for s in STAGES if s in stages}
    first = next(iter(ordered.values()))
    version = first.text.split("\n", 1)[0].removeprefix("#version ")
    return EffectSource(name, style, ordered, version, tuple(notes))  # type: ignore[arg-type]


def parse_effect(
    text: str | bytes,
    name: str = "<string>",
    *,
    defines: Mapping[str, str | None] | None = None,
    include_path: Sequence[str | os.PathLike] = (),
    default_version: str = "400 core",
) -> EffectSource:
    """An effect from a string (section or guard style); includes resolve from the cwd."""
    if isinstance(text, bytes):
        text = decode(text, name)
    options = _Options(dict(defines or {}), tuple(Path(p) for p in include_path), default_version)
    roots = tuple(
        dict.fromkeys([Path.cwd().resolve(), *(p.resolve() for p in options.include_path)])
    )
    notes: list[str] = []
    unit = _Unit(None, name, text)
    check_conditionals(unit.codes, name)
    style, stages = _assemble_single(unit, options, roots, notes)
    _validate(stages, name)
    ordered = {s: stages[s] for s in STAGES if s in stages}
    version = next(iter(ordered.values())).text.split("\n", 1)[0].removeprefix("#version ")
    return EffectSource(name, style, ordered, version, tuple(notes))  # type: ignore[arg-type]


def _stage_of_file(path: Path) -> Stage | None:
    for suffix in reversed(path.suffixes):
        if suffix.lower() in EXTENSIONS:
            return EXTENSIONS[suffix.lower()]
    return None
