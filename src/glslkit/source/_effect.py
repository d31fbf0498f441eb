"""Effect files: split into stages, expand #include, place #version, map every line back."""

from __future__ import annotations

import difflib
import functools
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from dataclasses import replace as _replace
from pathlib import Path
from typing import cast

from .._files import display_path
from .._resources import read_shader
from ..errors import EffectError
from ._decls import Declarations, _active_lines, scan
from ._preproc import Conditions, driver_macros, predefined
from ._stage import GUARDS, INJECTED, STAGE_TITLES, STAGES, EffectSource, Stage, StageSource
from ._text import (
    block_comment_starts,
    check_conditionals,
    code_lines,
    decode,
    directive,
    read_text,
    split_lines,
)

_SECTION_NAMES: dict[str, Stage] = {}
for _stage, _names in {
    "vertex": "vertex vert vs vertexshader",
    "tess_control": "tesscontrol tessellationcontrol tesc tcs hull control tesscontrolshader",
    "tess_eval": "tesseval tessevaluation tessellationevaluation tese tes domain evaluation eval",
    "geometry": "geometry geom gs geometryshader",
    "fragment": "fragment frag fs pixel ps fragmentshader",
    "compute": "compute comp cs computeshader",
}.items():
    for _n in _names.split():
        _SECTION_NAMES[_n] = _stage  # type: ignore[assignment]

_GUARD_STAGE = {macro: stage for stage, macros in GUARDS.items() for macro in macros}

EXTENSIONS: dict[str, Stage] = {
    **dict.fromkeys((".vert", ".vs", ".vsh", ".glslv"), "vertex"),
    **dict.fromkeys((".tesc", ".tcs", ".cont", ".tcsh"), "tess_control"),
    **dict.fromkeys((".tese", ".tes", ".eval", ".tesh"), "tess_eval"),
    **dict.fromkeys((".geom", ".gs", ".gsh", ".geo"), "geometry"),
    **dict.fromkeys((".frag", ".fs", ".fsh", ".glslf"), "fragment"),
    **dict.fromkeys((".comp", ".cs", ".csh"), "compute"),
}
# name_vs.glsl, name-frag.glsl, name.vertex.glsl, vertex.glsl: the stage word ends the stem
_STEM_WORDS: dict[str, Stage] = {
    **dict.fromkeys(("vs", "vert", "vertex"), "vertex"),
    **dict.fromkeys(
        ("tcs", "tesc", "tc", "cont", "control", "tesscontrol", "hull"), "tess_control"
    ),
    **dict.fromkeys(("tes", "tese", "te", "eval", "evaluation", "tesseval", "domain"), "tess_eval"),
    **dict.fromkeys(("gs", "geom", "geo", "geometry"), "geometry"),
    **dict.fromkeys(("fs", "frag", "fragment", "pixel", "ps"), "fragment"),
    **dict.fromkeys(("cs", "comp", "compute"), "compute"),
}
STAGE_WORDS: dict[str, Stage] = {  # what --stage FILE=WORD accepts
    **_STEM_WORDS,
    **{s: s for s in STAGES},
    "tess-control": "tess_control",
    "tess-eval": "tess_eval",
}

_SECTION = re.compile(r"^--\s*([A-Za-z][\w.]*)\s*$")
# '-- vertex shader', '-- Tess Control Shader': a header only when the words name a stage
_SECTION_WORDS = re.compile(r"^--\s*([A-Za-z]+(?:[ \t]+[A-Za-z]+){1,3})\s*$")
_GUARD_USE = re.compile(
    r"^\s*#\s*(?:ifdef|ifndef|if|elif)\b.*?\b(" + "|".join(_GUARD_STAGE) + r")\b"
)
_INCLUDE = re.compile(r'^(?:"([^"]*)"|<([^>]*)>|([^\s"<>]+))\s*$')
_MAIN_IMAGE = re.compile(r"\bvoid\s+mainImage\s*\(")
_MAIN = re.compile(r"\bvoid\s+main\s*\(")
MAX_INCLUDE_DEPTH = 64
DESKTOP_VERSIONS = (110, 120, 130, 140, 150, 330, 400, 410, 420, 430, 440, 450, 460)
# GLSL ES versions the desktop driver compiles as they are, and the extension (core since
# GL 4.1, 4.3, 4.5 and, for 3.20, an extension Mesa and NVIDIA expose) that makes it do so
ES_VERSIONS = {"100": "GL_ARB_ES2_compatibility", "300 es": "GL_ARB_ES3_compatibility",
               "310 es": "GL_ARB_ES3_1_compatibility", "320 es": "GL_ARB_ES3_2_compatibility"}  # fmt: skip
# the stages of each GLSL ES version (ES has no tessellation or geometry before 3.20)
ES_STAGES = {"100": ("vertex", "fragment"), "300 es": ("vertex", "fragment"),
             "310 es": ("vertex", "fragment", "compute")}  # fmt: skip
_ES1_CODE = re.compile(r"\b(gl_FragColor|gl_FragData|texture2D|textureCube|varying|attribute)\b")
_PRECISION = re.compile(r"^\s*precision\s+(lowp|mediump|highp)\s+\w+\s*;|\bGL_ES\b", re.M)


# three.js ShaderMaterial: what three.js (WebGL 2) puts before a material's code, name -> its
# declaration; glslkit declares the ones a stage uses and does not declare itself
_THREE_VERTEX = {
    "modelMatrix": "uniform mat4 modelMatrix;", "modelViewMatrix": "uniform mat4 modelViewMatrix;",
    "projectionMatrix": "uniform mat4 projectionMatrix;", "viewMatrix": "uniform mat4 viewMatrix;",
    "normalMatrix": "uniform mat3 normalMatrix;", "cameraPosition": "uniform vec3 cameraPosition;",
    "isOrthographic": "const bool isOrthographic = false;", "position": "in vec3 position;",
    "normal": "in vec3 normal;", "uv": "in vec2 uv;",
}  # fmt: skip
_THREE_FRAGMENT = {
    "viewMatrix": "uniform mat4 viewMatrix;", "cameraPosition": "uniform vec3 cameraPosition;",
    "isOrthographic": "const bool isOrthographic = false;",  # glslkit's camera: perspective
}  # fmt: skip
_THREE_DEFINES = {
    "vertex": ["#define attribute in", "#define varying out", "#define texture2D texture"],
    "fragment": ["#define varying in", "layout(location = 0) out highp vec4 pc_fragColor;",
                 "#define gl_FragColor pc_fragColor", "#define gl_FragDepthEXT gl_FragDepth",
                 "#define texture2D texture", "#define textureCube texture",
                 "#define texture2DProj textureProj", "#define texture2DLodEXT textureLod",
                 "#define textureCubeLodEXT textureLod", "#define texture2DGradEXT textureGrad"],
}  # fmt: skip


def _declares(code: str, name: str) -> bool:
    """Whether `code` declares `name` at file scope (a line that begins with uniform,
    attribute or in, possibly after a layout qualifier); a function's `in` parameter of that
    name is not a declaration."""
    pattern = (rf"^[ \t]*(layout\s*\([^)]*\)\s*)?(uniform|attribute|in)\b[^;{{}}()]*\b{name}\b"
               rf"\s*(\[[^]]*\])?\s*[;,=]")  # fmt: skip
    return bool(re.search(pattern, code, re.M))


def _is_three(unit: _Unit) -> bool:
    """A three.js ShaderMaterial shader: no #version, and its camera matrices used undeclared
    (three.js declares them before the material's code)."""
    code = "\n".join(unit.codes)
    if _find_version(unit, 1, len(unit.lines)) or not _MAIN.search(code):
        return False
    if re.search(r"\bgl_Position\b", code) and any(  # a full-screen material: its attributes
        re.search(rf"\b{n}\b", code) and not _declares(code, n) for n in ("position", "uv")
    ):
        return True
    return any(re.search(rf"\b{n}\b", code) and not _declares(code, n)
               for n in ("projectionMatrix", "modelViewMatrix"))  # fmt: skip


def _is_es1(unit: _Unit) -> bool:
    """A WebGL 1 file: no #version, GLSL ES 1.00's spellings and a precision statement (or
    GL_ES). One such stage makes its whole program GLSL ES 1.00 (a WebGL 1 vertex shader
    usually has no precision statement of its own)."""
    code = "\n".join(unit.codes)
    return (not _find_version(unit, 1, len(unit.lines)) and bool(_ES1_CODE.search(code))
            and bool(_PRECISION.search(code)))  # fmt: skip


def three_prelude(stage: Stage, code: str) -> list[str]:
    """The lines three.js puts before a ShaderMaterial stage (as GLSL ES 3.00): its #defines
    for the GLSL ES 1.00 spellings, precision, and the built-in uniforms and attributes the
    stage uses without declaring them."""
    table = _THREE_VERTEX if stage == "vertex" else _THREE_FRAGMENT
    lines = [*_THREE_DEFINES.get(stage, []), "precision highp float;", "precision highp int;"]
    for name, decl in table.items():
        if re.search(rf"\b{name}\b", code) and not _declares(code, name):
            lines.append(decl)
    return lines


GLSLVIEWER_PASS = re.compile(
    r"^[ \t]*#[ \t]*(?:ifdef|ifndef|if|elif)\b[^\n]*?\b(DOUBLE_)?BUFFER_(\d+)\b", re.M
)


# GLSL Sandbox's previous frame of the picture itself: a one-pass pipeline with feedback
SANDBOX_BACKBUFFER = re.compile(
    r"^[ \t]*uniform\s+(?:(?:lowp|mediump|highp)\s+)?sampler2D\s+backbuffer\s*;", re.M
)


def is_glslviewer(path: str | os.PathLike[str]) -> bool:
    """Whether `path` is a fragment file with glslViewer's BUFFER_N / DOUBLE_BUFFER_N passes,
    or GLSL Sandbox's `uniform sampler2D backbuffer;` (its own last frame): a pipeline in one
    file."""
    p = Path(path)
    if p.suffix.lower() not in (".frag", ".fs", ".glsl", ".fsh") or not p.is_file():
        return False
    st = p.stat()  # a job asks several times; the file is read once per version of it
    return _has_glslviewer_passes(str(p.resolve()), st.st_mtime_ns, st.st_size)


@functools.lru_cache(maxsize=64)
def _has_glslviewer_passes(path: str, _mtime_ns: int, _size: int) -> bool:
    try:
        text = read_text(Path(path), path)
    except EffectError:
        return False
    if GLSLVIEWER_PASS.search(text):
        return True
    codes = code_lines(split_lines(text))
    active, _ = _active_lines(codes, {"GL_ES": 1})  # GLSL Sandbox's files are WebGL's
    return bool(
        SANDBOX_BACKBUFFER.search("\n".join(c for c, on in zip(codes, active, strict=True) if on))
    )


def is_es(version: str) -> bool:
    """Whether `version` (as after #version) is GLSL ES: 100, 300 es, 310 es, 320 es."""
    parts = version.split()
    return bool(parts) and (parts[0] == "100" or parts[1:] == ["es"])


# The first version of each stage, and the extension that brings it to earlier ones
_STAGE_SINCE: dict[Stage, tuple[int, str]] = {
    "geometry": (150, "GL_ARB_geometry_shader4"), "tess_control": (400, "GL_ARB_tessellation_shader"),
    "tess_eval": (400, "GL_ARB_tessellation_shader"), "compute": (430, "GL_ARB_compute_shader"),
}  # fmt: skip
MAX_NAME = 255


@dataclass
class _Options:
    defines: Mapping[str, str | None]
    include_path: tuple[Path, ...]
    default_version: str
    sections: Mapping[str, str]  # stage word or stage -> section name to use


class _Unit:
    """One file as GLSL's lines, with its comment-free view."""

    def __init__(self, path: Path | None, display: str, text: str):
        self.path = path
        self.display = display
        self.lines = split_lines(text)
        self.codes = code_lines(self.lines)
        self.text = text


class _Builder:
    """Assembles one stage's text: #version, injected defines, then the files' lines, with a
    map from every compiled line back to its file and line."""

    def __init__(self, options: _Options, roots: tuple[Path, ...], notes: list[str],
                 version: str, macros: Mapping[str, str | None]):  # fmt: skip
        self.options = options
        self.roots = roots
        self.notes = notes
        self.files: list[str] = [INJECTED]
        self.file_lines: list[tuple[str, ...]] = [()]
        self.comments: list[tuple[bool, ...]] = [()]
        self.numbers: dict[str, int] = {}
        self.out: list[str] = []
        self.map: list[tuple[int, int]] = []
        self.extensions: list[tuple[str, tuple[int, int]]] = []
        self.version_at: tuple[int, int] = (0, 1)
        self.once: set[Path] = set()
        self.read: list[str] = []
        base: dict[str, object] = predefined(version)
        base.update({k: (v if v is not None else "") for k, v in macros.items()})
        self.cond = Conditions(base)

    def number(self, unit: _Unit) -> int:
        key = str(unit.path) if unit.path else unit.display
        if key not in self.numbers:
            self.numbers[key] = len(self.files)
            self.files.append(unit.display)
            self.file_lines.append(tuple(unit.lines))
            self.comments.append(tuple(block_comment_starts(unit.lines)))
            if unit.path is not None:
                self.read.append(unit.display)
        return self.numbers[key]

    def add(self, text: str, file: int, line: int) -> None:
        self.out.append(text)
        self.map.append((file, line))

    def emit(self, unit: _Unit, start: int, end: int, chain: tuple[Path, ...]) -> None:
        """Lines start..end (1-based, inclusive) of `unit`, with includes expanded."""
        n = self.number(unit)
        dropped_line = False
        for lineno in range(start, end + 1):
            raw = unit.lines[lineno - 1]
            d = directive(unit.codes[lineno - 1])
            name = d[0] if d else None
            if d and self.cond.feed(*d):
                self.add(raw, n, lineno)
            elif name == "version":
                self.version_at = (n, lineno)
                self.add("", n, lineno)  # placed at the top by finish()
            elif name == "extension" and self.cond.active is True:
                self.extensions.append((raw.strip(), (n, lineno)))
                self.add("", n, lineno)  # must precede every declaration: hoisted
            elif name == "line":
                dropped_line = True
                self.add("", n, lineno)
            elif name == "include":
                self.include(unit, n, lineno, d[1], chain)  # type: ignore[index]
            elif name == "pragma" and d[1].split() == ["once"]:  # type: ignore[index]
                self.add("", n, lineno)
            else:
                # moderngl rewrites every `#include "x"` it sees, comments included
                self.add(raw.replace("#include", "# include"), n, lineno)
        if dropped_line:
            note = (
                f"{unit.display}: #line directives are dropped; glslkit maps every line "
                "back to its file itself"
            )
            _note(self.notes, note)

    def include(self, unit: _Unit, n: int, lineno: int, arg: str, chain: tuple[Path, ...]) -> None:
        active = self.cond.active
        if active is False:  # the driver skips this branch; keep moderngl from reading it
            self.add(unit.lines[lineno - 1].replace("#include", "# include"), n, lineno)
            return
        try:
            child = self.resolve(unit, lineno, arg, chain)
        except EffectError as exc:
            if active is True:
                raise
            # Under a condition only the driver can evaluate: fail there, if the branch is taken
            message = str(exc).split(": ", 2)[-1].replace('"', "'")
            self.add(f"#error glslkit: {message}", n, lineno)
            return
        self.add("", n, lineno)
        if child is not None:
            self.emit(child, 1, len(child.lines), (*chain, child.path))  # type: ignore[arg-type]

    def resolve(self, unit: _Unit, lineno: int, arg: str, chain: tuple[Path, ...]) -> _Unit | None:
        m = _INCLUDE.match(arg)
        if not m:
            raise EffectError(
                f'malformed #include {arg!r}; write #include "file.glsl"',
                path=unit.display,
                line=lineno,
            )
        name = m.group(1) or m.group(2) or m.group(3) or ""
        if not name or len(name) > 4096 or any(len(p) > MAX_NAME for p in name.split("/")):
            what = "is empty" if not name else f"is longer than a file name can be ({MAX_NAME})"
            raise EffectError(f"#include name {what}", path=unit.display, line=lineno)
        if len(chain) > MAX_INCLUDE_DEPTH:
            tail = " -> ".join(display_path(p) for p in chain[-4:])
            raise EffectError(
                f"includes nest more than {MAX_INCLUDE_DEPTH} deep (... -> {tail}); "
                "is an include guard missing?",
                path=unit.display,
                line=lineno,
            )
        here = unit.path.parent if unit.path else Path.cwd()
        candidates = [here / name, *(p / name for p in self.options.include_path)]
        found = None
        for c in candidates:
            try:
                if c.is_file():
                    found = c
                    break
            except OSError:  # a name the filesystem cannot hold
                continue
        folder = next((c for c in candidates if _is_dir(c)), None) if found is None else None
        if folder is not None:
            raise EffectError(f'#include "{name}": {display_path(folder)} is a folder; include a '
                              f'file in it (#include "{name}/FILE.glsl")', path=unit.display,
                              line=lineno)  # fmt: skip
        if found is None:
            looked = ", ".join(dict.fromkeys(display_path(c.parent) for c in candidates))
            raise EffectError(
                f'#include "{name}": no such file (looked in {looked}); '
                "add its folder with --include-path",
                path=unit.display,
                line=lineno,
            )
        real = found.resolve()
        if not any(real.is_relative_to(root) for root in self.roots):
            allowed = ", ".join(display_path(r) for r in self.roots)
            raise EffectError(
                f'#include "{name}" resolves to {real}, outside the allowed roots ({allowed}); '
                "add its folder with --include-path if it is meant to be included",
                path=unit.display,
                line=lineno,
            )
        if real in chain:
            names = " -> ".join(display_path(p) for p in (*chain, real))
            raise EffectError(f"#include cycle: {names}", path=unit.display, line=lineno)
        if real in self.once:
            return None
        shown = display_path(real)
        child = _Unit(real, shown, read_text(real, shown))
        check_conditionals(child.codes, child.display)
        for i, code in enumerate(child.codes, start=1):
            d = directive(code)
            if d and d[0] == "version":
                raise EffectError(
                    "#version belongs in the main effect file, not in an included file",
                    path=child.display,
                    line=i,
                )
            if d and d[0] == "pragma" and d[1].split() == ["once"]:
                self.once.add(real)
        return child

    def finish(self, stage: Stage, version: str, defines: Mapping[str, str | None],
               extra: Sequence[str] = ()) -> StageSource:  # fmt: skip
        """The stage text: #version, hoisted #extension lines, injected lines, then the body."""
        injected = [
            f"#define {k} {v}" if v is not None else f"#define {k}" for k, v in defines.items()
        ]
        injected += list(extra)
        self.file_lines[0] = (f"#version {version}", *injected)
        head = [(f"#version {version}", self.version_at if self.version_at[0] else (0, 1))]
        head += [(text, at) for text, at in self.extensions]
        head += [(text, (0, i)) for i, text in enumerate(injected, start=2)]
        # The stage's name ends its text: Mesa's on-disk shader cache keys a shader by its text
        # alone, and one text compiled for two stages would skip the second compile ("fragment
        # shader lacks `main'" in place of the real errors)
        tail = f"// glslkit: {stage} stage"
        self.file_lines[0] = (*self.file_lines[0], tail)
        lines = [t for t, _ in head] + self.out + [tail]
        return StageSource(
            stage=stage,
            text="\n".join(lines) + "\n",
            files=tuple(self.files),
            file_lines=tuple(self.file_lines),
            # an error the tail shows (an unterminated comment, a missing `;` at the very end)
            # belongs to the user's last line
            line_map=tuple(
                [at for _, at in head]
                + self.map
                + [self.map[-1] if self.map else (0, len(self.file_lines[0]))]
            ),  # fmt: skip
            defines=frozenset(defines),
            comment_starts=tuple(self.comments),
        )


def _is_dir(path: Path) -> bool:
    try:
        return path.is_dir()
    except OSError:  # a name the filesystem cannot hold
        return False


def _find_version(unit: _Unit, start: int, end: int) -> tuple[str, int] | None:
    for lineno in range(start, end + 1):
        d = directive(unit.codes[lineno - 1])
        if d and d[0] == "version":
            return " ".join(d[1].split()), lineno
    return None


def _check_version(version: str, unit: _Unit, lineno: int, notes: list[str] | None = None) -> str:
    parts = version.split()
    if not parts or not re.fullmatch(r"[0-9]+", parts[0]) or len(parts) > 2:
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
    if len(parts) > 1 and parts[1] not in ("core", "es"):
        raise EffectError(
            f"#version {parts[0]} {parts[1]}: the profile is 'core'", path=unit.display, line=lineno
        )
    number = int(parts[0])
    if (
        number in (110, 120, 130)
        and notes is not None
        and not (len(parts) > 1 and parts[1] == "es")
    ):
        note = (f"{unit.display}: #version {number} is GLSL from before core profiles (attribute, "
                "varying, gl_FragColor): Mesa compiles it in glslkit's core context, "
                "other drivers may not; #version 330 core is the portable spelling")  # fmt: skip
        _note(notes, note)
    if len(parts) > 1 and parts[1] == "es" or number == 100:
        spelled = f"{number} es" if number != 100 else "100"
        if spelled not in ES_VERSIONS or (number == 100 and len(parts) > 1):
            raise EffectError(
                f"#version {version}: GLSL ES is 100 (WebGL 1), 300 es (WebGL 2), 310 es or 320 es",
                path=unit.display,
                line=lineno,
            )
        if notes is not None:
            note = (f"{unit.display}: GLSL ES {number / 100:.2f}, compiled as it is by the desktop "
                    f"driver ({ES_VERSIONS[spelled]}): ES rules hold (precision qualifiers, no "
                    "implicit int-to-float conversion)")  # fmt: skip
            _note(notes, note)
        return spelled
    if number not in DESKTOP_VERSIONS:
        raise EffectError(
            f"#version {number} does not exist; desktop GLSL is "
            f"{', '.join(map(str, DESKTOP_VERSIONS[:-1]))} or {DESKTOP_VERSIONS[-1]}",
            path=unit.display,
            line=lineno,
        )
    return version


def _user_defines(options: _Options) -> dict[str, str | None]:
    out: dict[str, str | None] = {}
    for name, value in options.defines.items():
        if not re.fullmatch(r"[A-Za-z_]\w*", name):
            raise EffectError(f"--define {name!r}: not a macro name")
        if value is not None and (
            any(c in value for c in "\r\n\x00") or not value.isprintable() or not value.isascii()
        ):
            raise EffectError(
                f"--define {name}={value!r}: a macro value is one line of printable ASCII"
            )
        out[name] = value
    return out


def _header(line: str, code: str) -> tuple[Stage | None, str] | None:
    """(stage, name) of a '-- Stage' section header line, or None."""
    if not code.startswith("--"):
        return None
    m = _SECTION.match(line.rstrip())
    if m:
        return _section_key(m.group(1))
    m = _SECTION_WORDS.match(line.rstrip())
    if m:
        stage, name = _section_key("".join(m.group(1).split()))
        if stage is not None:
            return stage, m.group(1)
    return None


def _section_key(name: str) -> tuple[Stage | None, str]:
    """(stage, variant name) of a section header: 'TessEval' -> (tess_eval, 'TessEval');
    'FlatTessEval' and 'TessEval.Flat' are variants of tess_eval."""
    key = name.lower().replace("_", "")
    for part in (key, key.split(".")[0], key.split(".")[-1]):
        if part in _SECTION_NAMES:
            return _SECTION_NAMES[part], name
    for word in sorted(_SECTION_NAMES, key=len, reverse=True):
        if len(word) >= 4 and key.endswith(word):
            return _SECTION_NAMES[word], name
    return None, name


def _sections(unit: _Unit, options: _Options) -> list[tuple[Stage, int, int]]:
    """(stage, first body line, last body line) for the chosen `-- Stage` section of each stage."""
    heads: list[tuple[Stage | None, str, int]] = []
    for lineno, (line, code) in enumerate(zip(unit.lines, unit.codes, strict=True), start=1):
        head = _header(line, code)
        if head is not None:
            heads.append((*head, lineno))
    if not heads:
        named = [v for k, v in options.sections.items() if k == v]  # FILE#Variant
        if named:
            raise EffectError(f"'#{named[0]}': the file has no '-- Stage' sections to pick from "
                              "(drop the '#...', or split the file into sections)", path=unit.display)  # fmt: skip
        return []
    ranges = []
    for i, (stage, name, lineno) in enumerate(heads):
        end = heads[i + 1][2] - 1 if i + 1 < len(heads) else len(unit.lines)
        ranges.append((stage, name, lineno, end))
    names = [name for _, name, _, _ in ranges]
    for stage_word, given in options.sections.items():
        if given not in names:
            close = [n for n in names if n.split(".")[-1] == given]
            close = close or difflib.get_close_matches(given, names, n=1)
            hint = f"did you mean '{close[0]}'? " if close else ""
            asked = f"'#{given}'" if stage_word == given else f"--section {stage_word}={given}"
            raise EffectError(
                f"{asked}: no section '-- {given}' ({hint}sections: {', '.join(names)})",
                path=unit.display,
            )
        if _stage_word(stage_word) is None:
            raise EffectError(_not_a_stage(stage_word, given), path=unit.display)
    wanted = {cast(Stage, _stage_word(k)): v for k, v in options.sections.items()}
    out: list[tuple[Stage, int, int]] = []
    by_stage: dict[Stage, list[tuple[str, int, int]]] = {}
    for stage, name, lineno, end in ranges:
        if stage is None:
            if name in wanted.values():
                stage = next(s for s, v in wanted.items() if v == name)
            else:
                raise EffectError(
                    f"unknown stage '-- {name}'; sections are -- Vertex, -- TessControl, "
                    "-- TessEval, -- Geometry, -- Fragment, -- Compute (variants such as "
                    "-- FlatTessEval are picked with --section TessEval=FlatTessEval)",
                    path=unit.display,
                    line=lineno,
                )
        by_stage.setdefault(stage, []).append((name, lineno, end))
    for stage, wanted_name in wanted.items():
        if stage not in by_stage:  # the pick is another stage's section: never applied
            other = next(r for r in ranges if r[1] == wanted_name)
            word = _HEADER_WORDS[stage]
            raise EffectError(
                f"--section {word}={wanted_name}: '-- {wanted_name}' is a {_HEADER_WORDS[cast(Stage, other[0])]} "
                f"section, not a {word} one, and {unit.display} has no {word} section to replace",
                path=unit.display, line=other[2],
            )  # fmt: skip
    for stage, found in by_stage.items():
        pick = wanted.get(stage)
        if pick is not None:
            chosen = [f for f in found if f[0] == pick]
            if not chosen:
                other = next(r for r in ranges if r[1] == pick)
                word = _HEADER_WORDS[stage]
                what = (
                    f"a {_HEADER_WORDS[other[0]]} section" if other[0] else "taken by another stage"
                )
                raise EffectError(
                    f"--section {word}={pick}: '-- {pick}' is {what}, not a {word} one (the "
                    f"{word} sections: {', '.join(f[0] for f in found)})",
                    path=unit.display,
                    line=other[2],
                )
        else:
            plain = [f for f in found if re.sub(r"[_\s]", "", f[0].lower()) in _SECTION_NAMES]
            if len(plain) > 1:
                raise EffectError(
                    f"a second '-- {plain[1][0]}' section", path=unit.display, line=plain[1][1]
                )
            chosen = plain or (found if len(found) == 1 else [])
            if not chosen:
                variants = ", ".join(f[0] for f in found)
                raise EffectError(
                    f"{len(found)} {STAGE_TITLES[stage]} sections ({variants}) and no plain one; "
                    f"pick one with --section {found[0][0]}=NAME",
                    path=unit.display,
                    line=found[0][1],
                )
        _name, lineno, end = chosen[0]
        out.append((stage, lineno + 1, end))
    out.sort(key=lambda r: r[1])
    return out


_HEADER_WORDS: dict[Stage, str] = {
    "vertex": "Vertex", "tess_control": "TessControl", "tess_eval": "TessEval",
    "geometry": "Geometry", "fragment": "Fragment", "compute": "Compute",
}  # fmt: skip


def _not_a_stage(word: str, given: str) -> str:
    """The message for a section choice keyed by a word that names no stage."""
    if word == given:  # FILE#Variant of a section whose name says no stage
        return (f"'#{given}': '-- {given}' names no stage; name it after the stage it replaces "
                f"('-- Fragment.{given}') or say which: --section Fragment={given}")  # fmt: skip
    words = list(_HEADER_WORDS.values())
    close = difflib.get_close_matches(word, words, n=1, cutoff=0.5)
    hint = f"did you mean {close[0]!r}? " if close else ""
    return f"--section {word}={given}: {word!r} is not a stage; {hint}(stages: {', '.join(words)})"


def _stage_word(word: str) -> Stage | None:
    key = word.lower().replace("_", "").replace("-", "")
    return _SECTION_NAMES.get(key) or STAGE_WORDS.get(word.lower())


def _guards(unit: _Unit) -> list[Stage]:
    found: list[Stage] = []
    for code in unit.codes:
        m = _GUARD_USE.match(code)
        if m and _GUARD_STAGE[m.group(1)] not in found:
            found.append(_GUARD_STAGE[m.group(1)])
    return [s for s in STAGES if s in found]


def guess_stage(text: str) -> Stage:
    """The stage of a single-stage file with no name to go by, from what its code does."""
    code = "\n".join(code_lines(split_lines(text)))
    if re.search(r"\blocal_size_[xyz]\b", code):
        return "compute"
    if re.search(r"\bEmitVertex\s*\(|\bEndPrimitive\s*\(", code):
        return "geometry"
    if re.search(r"\bgl_TessLevel(Inner|Outer)\s*\[", code) and re.search(r"\bvertices\s*=", code):
        return "tess_control"
    if re.search(r"\bgl_TessCoord\b", code):
        return "tess_eval"
    if _MAIN_IMAGE.search(code) or re.search(
        r"\bgl_Frag(Coord|Color|Data|Depth)\b|\bdiscard\b", code
    ):
        return "fragment"
    if re.search(r"\bgl_Position\s*=", code) or re.search(
        r"\bgl_(VertexID|InstanceID|VertexIndex|InstanceIndex|BaseVertex|DrawID|PointSize)\b", code
    ):
        return "vertex"
    return "vertex" if _looks_like_vertex(code) else "fragment"


_IO = re.compile(r"(?:layout\s*\(([^)]*)\)\s*)?\b(?:flat\s+|smooth\s+|noperspective\s+)?"
                 r"\b(in|out)\s+([a-z]\w*)\s+(\w+)\s*(?:\[[^\]]*\])?\s*;")  # fmt: skip


def _looks_like_vertex(code: str) -> bool:
    """A stage-less shader that writes neither gl_Position nor a fragment built-in (a transform
    feedback vertex shader) by its inputs and outputs: attribute-like inputs with locations or
    in_/a_ names, outputs that are not colours; a fragment shader samples, writes vec4s."""
    vertex = fragment = 0
    ios = [m.groups() for m in _IO.finditer(code)]
    if not any(way == "in" for _, way, _, _ in ios) and all(
            glsl in ("vec4", "ivec4", "uvec4") for _, way, glsl, _ in ios):  # fmt: skip
        return False  # no inputs, vec4 outputs: a fragment shader writing uniforms' values
    for m in _IO.finditer(code):
        layout, way, glsl, name = m.groups()
        located = bool(layout and "location" in layout)
        if way == "in":
            vertex += 2 * located + 2 * bool(
                re.match(r"(in|a|attr|vertex|vert)_?[A-Z_]", name + "_")
            )
        elif glsl in ("vec4", "ivec4", "uvec4"):
            fragment += 1 + 2 * located
        else:
            vertex += 1
            fragment += 2 * located
    fragment += 2 * bool(re.search(r"\btexture(Lod|Offset|Proj|Grad)?\s*\(", code))
    return vertex > fragment


def _note(notes: list[str], text: str) -> None:
    """Add `text` to `notes` once (a note is said once a load, however many stages share it)."""
    if text not in notes:
        notes.append(text)


def _version_for(unit: _Unit, ranges: list[tuple[int, int]], options: _Options,
                 notes: list[str], compute: bool = False, three: bool = False,
                 es1: bool = False) -> str:  # fmt: skip
    """The #version of these lines, else the default (430 core at least for a compute stage,
    which GLSL 4.30 brought), noted."""
    for start, end in ranges:
        found = _find_version(unit, start, end)
        if found:
            return _check_version(found[0], unit, found[1], notes)
    if three:
        note = ("a three.js ShaderMaterial (projectionMatrix, modelViewMatrix ... used "
                "undeclared): compiled as three.js does, GLSL ES 3.00 after its #defines and the "
                "built-in uniforms and attributes it declares")  # fmt: skip
        _note(notes, note)
        return "300 es"
    default = options.default_version
    if compute and int(default.split()[0]) < 430:
        default = "430 core"
    code = "\n".join("\n".join(unit.codes[s - 1 : e]) for s, e in ranges)
    if (_ES1_CODE.search(code) or es1) and not compute:
        if es1 or _PRECISION.search(code):
            note = (f"{unit.display}: no #version, written for WebGL 1 (precision statements, "
                    "gl_FragColor, texture2D ...): compiled as GLSL ES 1.00 (#version 100), as a "
                    "browser would")  # fmt: skip
            _note(notes, note)
            return "100"
        note = (f"{unit.display}: no #version, written in GLSL 1.10 (attribute, varying, "
                "gl_FragColor ...): compiled as #version 110, which a file without #version "
                "means")  # fmt: skip
        _note(notes, note)
        return "110"
    note = (
        f"{unit.display}: no #version; using #version {default} "
        "(a file without #version would mean GLSL 1.10)"
    )
    _note(notes, note)
    return default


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
        present = ", ".join(STAGE_TITLES[s] for s in stages)
        raise EffectError(
            f"the effect has a {present} but no vertex shader; glslkit supplies one only for "
            "fragment-only effects",
            path=name,
        )
    if "tess_control" in stages and "tess_eval" not in stages:
        raise EffectError(
            "a tessellation control stage needs a tessellation evaluation stage (-- TessEval)",
            path=name,
        )


class _Loader:
    """State of one load: options, roots, notes, and every file read."""

    def __init__(self, options: _Options, roots: tuple[Path, ...]):
        self.options = options
        self.roots = roots
        self.notes: list[str] = []
        self.read: list[str] = []
        self.three = False  # a three.js ShaderMaterial: its prelude before every stage
        self.es1 = False  # a WebGL 1 program: every stage without #version is GLSL ES 1.00

    def builder(self, version: str, defines: Mapping[str, str | None]) -> _Builder:
        return _Builder(self.options, self.roots, self.notes, version, defines)

    def done(
        self, b: _Builder, stage: Stage, version: str, defines: Mapping[str, str | None]
    ) -> StageSource:
        self.read += [r for r in b.read if r not in self.read]
        extra = three_prelude(stage, "\n".join(b.out)) if self.three else []
        return b.finish(stage, version, defines, extra)

    def single(
        self, unit: _Unit, forced: Stage | None
    ) -> tuple[str, dict[Stage, StageSource], bool]:
        """One file: sections, guards, or one stage told by its name or its code."""
        stages: dict[Stage, StageSource] = {}
        sections = [] if forced else _sections(unit, self.options)
        root = unit.path.resolve() if unit.path else Path.cwd()
        user = _user_defines(self.options)
        self.three = self.three or _is_three(unit)
        self.es1 = self.es1 or _is_es1(unit)
        if sections:
            preamble_end = _first_header(unit) - 1
            for stage, start, end in sections:
                version = _version_for(unit, [(start, end), (1, preamble_end)], self.options,
                                       self.notes, compute=stage == "compute",
                                       three=self.three, es1=self.es1)  # fmt: skip
                b = self.builder(version, user)
                if preamble_end >= 1:
                    b.emit(unit, 1, preamble_end, (root,))
                b.emit(unit, start, end, (root,))
                stages[stage] = self.done(b, stage, version, user)
            return "sections", stages, False
        guards = [] if forced else _guards(unit)
        n = len(unit.lines)
        if guards:
            version = _version_for(unit, [(1, n)], self.options, self.notes,
                                   compute="compute" in guards, three=self.three, es1=self.es1)  # fmt: skip
            for stage in guards:
                defines: dict[str, str | None] = {macro: "1" for macro in GUARDS[stage]}
                defines.update(user)
                b = self.builder(version, defines)
                b.emit(unit, 1, n, (root,))
                stages[stage] = self.done(b, stage, version, defines)
            return "guards", stages, False
        named = forced or (stage_of_file(unit.path) if unit.path else None)
        stage = named or guess_stage(unit.text)
        if named is None:
            _note(self.notes, f"{unit.display}: read as a {STAGE_TITLES[stage]} from its code (a name "
                              "like .frag/.vert, or a `-- Fragment` section, says it outright)")  # fmt: skip
        toy = (
            stage == "fragment"
            and bool(_MAIN_IMAGE.search("\n".join(unit.codes)))
            and not _MAIN.search("\n".join(unit.codes))
        )
        version = (
            _version_for(
                unit,
                [(1, n)],
                self.options,
                self.notes,
                compute=stage == "compute",
                three=self.three,
                es1=self.es1,
            )  # fmt: skip
            if not toy or _find_version(unit, 1, n)
            else "430 core"
        )
        b = self.builder(version, user)
        if toy:
            self._shadertoy(b, unit, root, version)
        else:
            b.emit(unit, 1, n, (root,))
        stages[stage] = self.done(b, stage, version, user)
        return "single", stages, toy

    def _shadertoy(self, b: _Builder, unit: _Unit, root: Path, version: str) -> None:
        """mainImage(out vec4, in vec2) between Shadertoy's uniforms and a main() that calls it.
        Uniforms the file declares itself (a WebGL or glslViewer port) are not declared again;
        an ES file gets a default precision ahead of them (its own statements follow)."""
        from ._preproc import predefined

        active, _ = _active_lines(unit.codes, {**predefined(version), **self.options.defines})
        own = _uniform_names("\n".join(c for c, on in zip(unit.codes, active, strict=True) if on))
        es1 = version.split()[:1] == ["100"] or version.split()[:1] in (["110"], ["120"])
        for part in ("shadertoy_prelude.glsl", "user", "shadertoy_main.glsl"):
            if part == "user":
                b.emit(unit, 1, len(unit.lines), (root,))
                continue
            lines = read_shader(f"source/{part}").split("\n")
            if part == "shadertoy_main.glsl" and es1:  # no `out` variables: gl_FragColor
                lines = [line.replace("out vec4 glslkit_FragColor;", "").replace(
                    "glslkit_FragColor = color;", "gl_FragColor = color;") for line in lines]  # fmt: skip
            if part == "shadertoy_prelude.glsl":
                lines = ["// declared by the shader" if _uniform_names(line) and
                         _uniform_names(line) <= own else line for line in lines]  # fmt: skip
                if is_es(version):
                    lines[0] = "precision highp float; precision highp int;"
            lib = _Unit(None, f"<glslkit {part}>", "\n".join(lines))
            b.emit(lib, 1, len(lib.lines), (root,))
        note = f"{unit.display}: Shadertoy-style mainImage(); iTime, iResolution, iMouse, iChannel0..3 ... are provided"
        _note(self.notes, note)


_UNIFORM_DECL = re.compile(r"\buniform\s+(?:(?:lowp|mediump|highp)\s+)?\w+\s+([^;{}()]+);")


def _uniform_names(code: str) -> set[str]:
    """The names `uniform TYPE a, b[4];` declarations in `code` declare (no blocks)."""
    return {m.group(1) for decl in _UNIFORM_DECL.findall(code)
            for m in [re.match(r"\s*(\w+)", part) for part in decl.split(",")] if m}  # fmt: skip


def _first_header(unit: _Unit) -> int:
    for lineno, (line, code) in enumerate(zip(unit.lines, unit.codes, strict=True), start=1):
        if _header(line, code) is not None:
            return lineno
    return len(unit.lines) + 1


def _roots(paths: Sequence[Path], options: _Options) -> tuple[Path, ...]:
    roots = [p.resolve().parent for p in paths] + [p.resolve() for p in options.include_path]
    return tuple(dict.fromkeys(roots))


# Suffixes two conventions read two ways: ogldev's tessellation .cs (control shader) and .es
# (evaluation shader) beside the compute .cs of others; the file's code decides
_AMBIGUOUS: dict[str, tuple[Stage, ...]] = {
    ".cs": ("compute", "tess_control"),
    ".es": ("tess_eval",),
}


def _told_by_code(path: Path, stages: tuple[Stage, ...]) -> Stage | None:
    """Which of `stages` an existing file's code is (guess_stage), else None."""
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError:
        return None
    guess = guess_stage(text)
    return guess if guess in stages else None


def stage_of_file(path: str | os.PathLike[str]) -> Stage | None:
    """The stage a file's name says: .vert/.frag/..., .cont/.eval, name_vs.glsl, vertex.glsl.
    An ogldev .cs that sets gl_TessLevel* under `layout(vertices = N) out` is tessellation
    control, a .es that reads gl_TessCoord tessellation evaluation (guess_stage decides; a .cs
    is compute otherwise)."""
    p = Path(path)
    for suffix in reversed(p.suffixes):
        if suffix.lower() in _AMBIGUOUS and p.is_file():
            told = _told_by_code(p, _AMBIGUOUS[suffix.lower()])
            if told is not None:
                return told
        if suffix.lower() in EXTENSIONS:
            return EXTENSIONS[suffix.lower()]
    stem = p.name[: -len(p.suffix)] if p.suffix else p.name
    word = re.split(r"[._\-]", stem.lower())[-1]
    if word in _STEM_WORDS and (word != stem.lower() or len(word) >= 4):
        return _STEM_WORDS[word]
    return None


def stage_stem(path: str | os.PathLike[str]) -> str:
    """What files of one effect share: 'a' for a.vert, a.frag, a_vs.glsl, a.vs.glsl."""
    p = Path(path)
    name = p.name
    for suffix in reversed(p.suffixes):
        if suffix.lower() in EXTENSIONS:
            return str(p.parent / name[: name.lower().rindex(suffix.lower())])
    stem = name[: -len(p.suffix)] if p.suffix else name
    parts = re.split(r"([._\-])", stem)
    if len(parts) >= 3 and parts[-1].lower() in _STEM_WORDS:
        return str(p.parent / "".join(parts[:-2]))
    return str(p.parent / stem)


def _split_variant(path: str | os.PathLike[str]) -> tuple[str | os.PathLike[str], list[str]]:
    """'fx.glsl#FlatTessEval' -> ('fx.glsl', ['FlatTessEval']) when fx.glsl is the file."""
    text = os.fspath(path)
    if "#" in text and not Path(text).exists():
        base, _, rest = text.partition("#")
        if Path(base).exists():
            return base, [v for v in re.split(r"[#,]", rest) if v]
    return path, []


def load_effect(
    paths: str | os.PathLike[str] | Sequence[str | os.PathLike[str]],
    *,
    defines: Mapping[str, str | None] | None = None,
    include_path: Sequence[str | os.PathLike[str]] = (),
    default_version: str = "400 core",
    stages: Mapping[str, str] | None = None,
    sections: Mapping[str, str] | None = None,
    vulkan: bool = False,
) -> EffectSource:
    """Read an effect: one file (sections, guards, or one stage), or one file per stage.

    stages: file -> stage word for files whose name does not say it ('tesc', 'fragment'...);
    sections: stage -> section name, to pick a variant ('TessEval': 'FlatTessEval').
    Vulkan GLSL (sets, push constants, gl_VertexIndex) is turned into GL GLSL for the driver,
    unless `vulkan`: then it stays as written (for glslang -V).
    """
    if isinstance(paths, str | os.PathLike):
        paths = [paths]
    chosen: dict[str, str] = dict(sections or {})
    files: list[Path] = []
    for p in paths:
        base, variants = _split_variant(p)
        files.append(Path(base))
        for v in variants:
            stage, _ = _section_key(v)
            chosen[stage or v] = v
    if not files:
        raise EffectError("no effect file given")
    forced = _forced_stages(files, stages or {})
    options = _Options(
        dict(defines or {}), tuple(Path(p) for p in include_path), default_version, chosen
    )
    loader = _Loader(options, _roots(files, options))
    units = []
    for f in files:
        display = display_path(f) if f.is_absolute() else str(f)
        unit = _Unit(f, display, read_text(f, display))
        if not any(code.strip() for code in unit.codes):
            raise EffectError("empty, no shader code (only whitespace or comments)", path=display)
        check_conditionals(unit.codes, unit.display)
        units.append(unit)
    toy = False
    if len(units) == 1:
        style, found, toy = loader.single(units[0], forced.get(0))
    else:
        style, found = "files", {}
        by_stage: dict[Stage, list[_Unit]] = {}
        for i, (f, unit) in enumerate(zip(files, units, strict=True)):
            stage = forced.get(i) or stage_of_file(f)
            if stage is None:
                exts = " ".join(EXTENSIONS)
                raise EffectError(
                    f"cannot tell which stage this file is; name it with one of {exts}, or say "
                    f"--stage {unit.display}=vert|tesc|tese|geom|frag|comp",
                    path=unit.display,
                )
            if _sections(unit, options) or _guards(unit):
                raise EffectError(
                    "holds several stages (sections or guards); pass it alone, not with other "
                    "stage files",
                    path=unit.display,
                )
            by_stage.setdefault(stage, []).append(unit)
        loader.three = any(_is_three(u) for u in units)
        loader.es1 = any(_is_es1(u) for u in units)
        for stage, group in by_stage.items():
            main, libraries = _main_and_libraries(stage, group)
            version = _version_for(main, [(1, len(main.lines))], options, loader.notes,
                                   compute=stage == "compute", three=loader.three,
                                   es1=loader.es1)  # fmt: skip
            b = loader.builder(version, _user_defines(options))
            for unit in (*libraries, main):  # functions before main()'s calls; main's #version
                b.emit(unit, 1, len(unit.lines), (Path(unit.path or ".").resolve(),))
            found[stage] = loader.done(b, stage, version, _user_defines(options))
            toy = toy or (stage == "fragment" and _is_toy(main))
    return _finish(units[0].display, style, found, loader, toy, vulkan=vulkan)


def _main_and_libraries(stage: Stage, units: list[_Unit]) -> tuple[_Unit, list[_Unit]]:
    """The file of a stage with main() and the files beside it that only define functions:
    GL links several shader objects of one stage; glslkit compiles them as one text."""
    if len(units) == 1:
        return units[0], []
    mains = [u for u in units if _MAIN.search("\n".join(u.codes)) or _is_toy(u)]
    title = STAGE_TITLES[stage]
    if len(mains) > 1:
        others = ", ".join(u.display for u in mains[:-1])
        raise EffectError(
            f"a second {title} with main() (the first: {others}); the files of one stage link "
            "as one shader, one main() and the files its functions come from. These are "
            "several programs: render one at a time, or check them all with glslkit check",
            path=mains[-1].display,
        )
    if not mains:
        names = ", ".join(u.display for u in units)
        raise EffectError(f"{len(units)} {title} files ({names}) and none has main()",
                          path=units[0].display)  # fmt: skip
    return mains[0], [u for u in units if u is not mains[0]]


def _is_toy(unit: _Unit) -> bool:
    code = "\n".join(unit.codes)
    return bool(_MAIN_IMAGE.search(code)) and not _MAIN.search(code)


def _forced_stages(files: list[Path], stages: Mapping[str, str]) -> dict[int, Stage]:
    out: dict[int, Stage] = {}
    for key, word in stages.items():
        stage = STAGE_WORDS.get(word.lower().strip())
        if stage is None:
            raise EffectError(
                f"--stage {key}={word}: not a stage; use vert, tesc, tese, geom, frag or comp"
            )
        matches = [
            i for i, f in enumerate(files) if f == Path(key) or f.resolve() == Path(key).resolve()
        ]
        if not matches:
            raise EffectError(f"--stage {key}={word}: {key} is not one of the effect's files")
        out[matches[0]] = stage
    return out


def _has_code(st: StageSource) -> bool:
    """Whether the stage has a line the preprocessor keeps that is more than a directive."""
    lines = split_lines(st.text)
    codes = code_lines(lines)
    version = lines[0].removeprefix("#version ").strip() if lines else "400"
    keep, _ = _active_lines(codes, driver_macros(version, st.text))
    return any(k is not False and c.strip() for k, c in zip(keep, codes, strict=True))


def _finish(name: str, style: str, found: dict[Stage, StageSource], loader: _Loader,
            toy: bool, *, vulkan: bool = False) -> EffectSource:  # fmt: skip
    supplied: set[Stage] = set()
    for stage, st in found.items():
        if not _has_code(st):
            places = (st.locate(n)[0] for n in range(1, len(st.line_map) + 1))
            path = next((p for p in places if p and p != "<glslkit>"), name)
            what = (
                ""
                if len(found) == 1 and style != "sections"
                else f"the {_HEADER_WORDS[stage]} stage: "
            )
            raise EffectError(f"{what}empty, no shader code (only #version, #extension, #define, "
                              "lines under #if 0 or comments)", path=path)  # fmt: skip
    if set(found) == {"fragment"}:
        found["vertex"] = _fullscreen_vertex(found["fragment"])
        supplied.add("vertex")
        loader.notes.append(
            f"{name}: no vertex shader; glslkit supplies a full-screen triangle"
            " (its vec2 outputs run 0..1 across the target)"
        )
    _validate(found, name)
    for stage, st in found.items():
        _check_stage_version(stage, st)
        _check_es3(stage, st)
    versions = {
        s: st.text.split("\n", 1)[0].removeprefix("#version ").strip() for s, st in found.items()
    }
    if (
        len({is_es(v) for v in versions.values()}) > 1
        or len({v for v in versions.values() if is_es(v)}) > 1
    ):
        es = next(s for s, v in versions.items() if is_es(v))
        other = next(s for s, v in versions.items() if v != versions[es])
        path, line, _ = found[other].locate(1)
        raise EffectError(f"the {STAGE_TITLES[es]} is GLSL ES ({versions[es]}) and the "
                          f"{STAGE_TITLES[other]} is #version {versions[other]}: GL links stages of "
                          "one language version; write the same #version in every stage",
                          path=path, line=line)  # fmt: skip
    ordered = {s: found[s] for s in STAGES if s in found}
    first = next(iter(ordered.values()))
    version = first.text.split("\n", 1)[0].removeprefix("#version ")
    source = EffectSource(name, style, ordered, version, tuple(loader.notes),  # type: ignore[arg-type]
                          frozenset(supplied), toy, tuple(loader.read))  # fmt: skip
    from ._vulkan import from_vulkan, is_vulkan  # runs glslang and SPIRV-Cross: Vulkan GLSL only

    return from_vulkan(source) if is_vulkan(source) and not vulkan else source


_ES1_ONLY = {
    "texture2D": "texture()", "texture2DProj": "textureProj()", "texture2DLod": "textureLod()",
    "textureCube": "texture()", "textureCubeLod": "textureLod()",
    "gl_FragColor": "an `out vec4` of your own", "gl_FragData": "`layout(location = N) out` variables",
    "varying": "`in` / `out`", "attribute": "`in`",
}  # fmt: skip
_ES1_WORDS = re.compile(rf"\b({'|'.join(_ES1_ONLY)})\b")


def _check_es3(stage: Stage, st: StageSource) -> None:
    """EffectError for GLSL ES 1.00's words in a GLSL ES 3.x stage (texture2D, gl_FragColor,
    varying ...), unless the stage #defines them (as three.js does for WebGL 2), and for a
    fragment stage of several outputs without locations: WebGL 2 refuses both, and the
    desktop driver glslkit runs on takes them."""
    version = st.text.split("\n", 1)[0].removeprefix("#version ").strip()
    if not is_es(version) or version.startswith("100"):
        return
    codes = code_lines(split_lines(st.text))
    defined = {m.group(1) for c in codes for m in [re.match(r"\s*#\s*define\s+(\w+)", c)] if m}
    for n, code in enumerate(codes, start=1):
        if code.lstrip().startswith("#"):
            continue
        m = _ES1_WORDS.search(code)
        if m and m.group(1) not in defined:
            path, line, _ = st.locate(n)
            if path == "<glslkit>":
                continue
            raise EffectError(f"{m.group(1)} is GLSL ES 1.00's; #version {version} has "
                              f"{_ES1_ONLY[m.group(1)]} (WebGL 2 refuses it, though this machine's "
                              "driver takes it)", path=path, line=line)  # fmt: skip
    if stage == "fragment":
        outs = [(n, c) for n, c in enumerate(codes, start=1)
                if re.match(r"\s*(layout\s*\([^)]*\)\s*)?(\w+\s+)*?out\s+\w+\s+\w+", c)]  # fmt: skip
        loose = [(n, c) for n, c in outs if "location" not in c]
        if len(outs) > 1 and loose:
            path, line, _ = st.locate(loose[0][0])
            es = version.split()[0]
            raise EffectError(f"GLSL ES {es[0]}.{es[1:]}: a fragment shader of {len(outs)} outputs gives each "
                              "a layout(location = N) (WebGL 2 refuses it otherwise)", path=path, line=line)  # fmt: skip


def _check_stage_version(stage: Stage, st: StageSource) -> None:
    """EffectError for a stage its #version does not have (a geometry shader in 1.40, a
    compute shader in GLSL ES 3.00, ...) unless the extension that brings it is enabled."""
    version = st.text.split("\n", 1)[0].removeprefix("#version ").strip()
    if is_es(version):
        allowed = ES_STAGES.get(version)
        if allowed is not None and stage not in allowed:
            path, line, _ = st.locate(1)
            later = "310 es" if stage == "compute" else "320 es"
            raise EffectError(f"GLSL ES {int(version.split()[0]) / 100:.2f} has no {STAGE_TITLES[stage]}s: write "
                              f"#version {later} (or desktop #version 430 core)", path=path,
                              line=line)  # fmt: skip
        return
    if stage not in _STAGE_SINCE:
        return
    since, extension = _STAGE_SINCE[stage]
    first = st.text.split("\n", 1)[0].split()
    number = int(first[1]) if len(first) > 1 and first[1].isdigit() else since
    if number >= since or re.search(rf"#\s*extension\s+{extension}\b", st.text):
        return
    path, line, _ = st.locate(1)
    raise EffectError(f"{STAGE_TITLES[stage]}s came in GLSL {since / 100:.2f}: write #version {since} "
                      f"core or later (or enable {extension})", path=path, line=line)  # fmt: skip


# the overlay's lines: amber (255, 191, 26) as RGBA 0..1, each an exact 8-bit value (no .5 to
# round either way: GL lets a driver pick either neighbour)
WIRE_COLOUR = (1.0, 191 / 255, 26 / 255, 1.0)


def wire_source(source: EffectSource) -> EffectSource:
    """`source` with its fragment stage replaced by glslkit's one-colour stage (WIRE_COLOUR):
    the wireframe overlay drawn by the effect's own geometry. The stage's #version is that of
    the last stage before it."""
    last = [st for s, st in source.stages.items() if s != "fragment"][-1]
    version = last.text.split("\n", 1)[0].removeprefix("#version ")
    lib = _Unit(None, "<glslkit wire.frag>", read_shader("source/wire.frag"))
    b = _Builder(_Options({}, (), version, {}), (), [], version, {})
    b.emit(lib, 1, len(lib.lines), (Path.cwd(),))
    colour = "vec4({}, {}, {}, {})".format(*WIRE_COLOUR)
    frag = b.finish("fragment", version, {}, [f"#define GLSLKIT_WIRE_COLOUR {colour}"])
    stages = {**source.stages, "fragment": frag}
    return _replace(source, stages=stages, supplied=source.supplied | {"fragment"})


def _sandbox_surface(
    fragment: StageSource, decls: Declarations, es1: bool
) -> tuple[str, list[str]]:
    """GLSL Sandbox's `varying vec2 surfacePosition`: the surface centred on 0, one unit high
    and as wide as the aspect ratio (x in -aspect/2..aspect/2, y in -0.5..0.5); the aspect
    from the fragment's `uniform vec2 resolution` where it has one (the same precision)."""
    u = decls.uniforms.get("resolution")
    if u is None or u.glsl_type != "vec2" or u.dims:
        return "_gk_p - 0.5", []
    found = re.findall(r"\bprecision\s+(lowp|mediump|highp)\s+float\s*;", fragment.text)
    prec = f"{found[-1]} " if es1 and found else ""
    return (
        "(_gk_p - 0.5) * vec2(resolution.x / resolution.y, 1.0)",
        [f"uniform {prec}vec2 resolution;"],
    )


def _named_feed(name: str, glsl: str) -> str | None:
    """What a vec3/vec4 input's name asks of the supplied vertex stage: white for a colour
    (v_color, vColour, fragColor as an input), (0, 0, 1) for a normal; None otherwise."""
    if glsl not in ("vec3", "vec4"):
        return None
    words = {w.lower() for w in re.findall(r"[A-Z]?[a-z]+|[A-Z]+(?![a-z])", name)}
    if words & {"color", "colour", "colors", "colours"}:
        return f"{glsl}(1.0)"
    if words & {"normal", "normals"}:  # v_normal, vNormal, worldNormal; not v_normalizedPos
        return "vec3(0.0, 0.0, 1.0)" if glsl == "vec3" else "vec4(0.0, 0.0, 1.0, 0.0)"
    return None


def _fullscreen_vertex(fragment: StageSource) -> StageSource:
    """A vertex stage covering the target, feeding each fragment input something sensible:
    an output of the input's name, type, array size and location (`layout(location = N)`
    where the input has one); vec2 inputs run 0..1 across the target, a vec3/vec4 named for a
    colour is white and one named for a normal faces the viewer (glslViewer's billboard), any
    other vec3/vec4 is the clip-space position."""

    version = fragment.text.split("\n", 1)[0].removeprefix("#version ")
    es1 = version == "100"  # no gl_VertexID, no integer ops: positions from the mesh
    if version.split()[0] in ("110", "120", "130"):  # no gl_VertexID bit tricks there: 1.40 links
        version = "140"
    decls = scan(fragment)
    outs, assigns = [], []
    feed = {"vec2": "_gk_p", "vec3": "vec3(_gk_p * 2.0 - 1.0, 0.0)",
            "vec4": "vec4(_gk_p * 2.0 - 1.0, 0.0, 1.0)", "float": "0.0"}  # fmt: skip
    for var in decls.inputs.values():
        name, glsl = var.name, var.glsl_type
        if name.startswith("gl_"):  # a redeclared built-in (in vec4 gl_FragCoord): not fed
            continue
        value = _named_feed(name, glsl) or feed.get(glsl) or f"{glsl}(0)"
        if name == "surfacePosition" and glsl == "vec2" and not var.dims:
            value, extra = _sandbox_surface(fragment, decls, es1)  # GLSL Sandbox's surface
            outs += extra
        dims = [d for d in var.dims if isinstance(d, int)]
        suffix = "".join(f"[{d}]" for d in dims)
        if es1:
            outs.append(f"varying {glsl} {name}{suffix};")
        else:
            qual = "flat " if glsl not in feed or "flat" in var.qualifiers else ""
            where = f"layout(location = {var.location}) " if var.location is not None else ""
            outs.append(f"{where}{qual}out {glsl} {name}{suffix};")
        if dims:
            assigns += [f"{name}[{i}] = {value};" for i in range(dims[0])]
        else:
            assigns.append(f"{name} = {value};")
    for block in decls.in_blocks:
        members = " ".join(f"{m.type_name} {m.name};" for m in block.members)
        inst = f" {block.instance}" if block.instance else ""
        outs.append(f"out {block.name} {{ {members} }}{inst};")
        prefix = f"{block.instance}." if block.instance else ""
        for m in block.members:
            fed = _named_feed(m.name, m.type_name) or feed.get(m.type_name) or f"{m.type_name}(0)"
            assigns.append(f"{prefix}{m.name} = {fed};")
    file = "fullscreen_es1.vert" if es1 else "fullscreen.vert"
    lib = _Unit(None, f"<glslkit {file}>", read_shader(f"source/{file}"))
    b = _Builder(_Options({}, (), version, {}), (), [], version, {})
    b.emit(lib, 1, len(lib.lines), (Path.cwd(),))
    body = " ".join(assigns) or "/* nothing to feed */"
    return b.finish("vertex", version, {}, [*outs, f"#define GLSLKIT_FEED(_gk_p) {body}"])


def parse_effect(
    text: str | bytes,
    name: str = "<string>",
    *,
    defines: Mapping[str, str | None] | None = None,
    include_path: Sequence[str | os.PathLike[str]] = (),
    default_version: str = "400 core",
    sections: Mapping[str, str] | None = None,
    stage: str | None = None,
) -> EffectSource:
    """An effect from a string (sections, guards, or one stage); includes resolve from the cwd."""
    if isinstance(text, bytes):
        text = decode(text, name)
    options = _Options(dict(defines or {}), tuple(Path(p) for p in include_path), default_version,
                       dict(sections or {}))  # fmt: skip
    roots = tuple(
        dict.fromkeys([Path.cwd().resolve(), *(p.resolve() for p in options.include_path)])
    )
    loader = _Loader(options, roots)
    unit = _Unit(None, name, text)
    check_conditionals(unit.codes, name)
    forced = STAGE_WORDS.get(stage.lower()) if stage else None
    if stage and forced is None:
        raise EffectError(f"stage {stage!r}: use vert, tesc, tese, geom, frag or comp")
    style, found, toy = loader.single(unit, forced)
    return _finish(name, style, found, loader, toy)
