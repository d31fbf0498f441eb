"""What an effect is once read: each stage's text and where every one of its lines came from."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Literal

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
INJECTED = "<glslkit>"
# The guard-style effect's stage macros (#ifdef _VERTEX_ ...), both spellings
GUARDS: dict[Stage, tuple[str, ...]] = {
    "vertex": ("_VERTEX_", "VERTEX_SHADER"),
    "tess_control": ("_TESSCONTROL_", "TESS_CONTROL_SHADER"),
    "tess_eval": ("_TESSEVAL_", "TESS_EVALUATION_SHADER"),
    "geometry": ("_GEOMETRY_", "GEOMETRY_SHADER"),
    "fragment": ("_FRAGMENT_", "FRAGMENT_SHADER"),
    "compute": ("_COMPUTE_", "COMPUTE_SHADER"),
}


@dataclass(frozen=True)
class StageSource:
    """The text one stage is compiled from, and where each of its lines came from.

    glslkit writes no `#line` directives (NVIDIA rejects source-string numbers, Mesa drops
    them from semantic errors): every driver then numbers the lines of the one source
    string it is given from 1, and `line_map[n - 1]` says which file and line line n is.
    """

    stage: Stage
    text: str
    files: tuple[str, ...]  # file number -> display path ("<glslkit>" for 0)
    file_lines: tuple[tuple[str, ...], ...]  # file number -> that file's lines
    line_map: tuple[tuple[int, int], ...]  # compiled line - 1 -> (file number, line in file)
    defines: frozenset[str]  # macros defined for this stage (guards, --define)
    comment_starts: tuple[tuple[bool, ...], ...] = ()  # file -> lines that begin in /* */

    def locate(self, line: int) -> tuple[str, int | None, str | None]:
        """(display path, line in that file, its text) for a line number of the compiled text
        (the line after the last, where a compiler puts the end of the file, is the last)."""
        if line == len(self.line_map) + 1 and self.line_map:
            line -= 1
        if 1 <= line <= len(self.line_map):
            f, n = self.line_map[line - 1]
            lines = self.file_lines[f]
            text = lines[n - 1] if 1 <= n <= len(lines) else None
            return self.files[f], n, text
        return INJECTED, None, None

    def first_use(self, name: str) -> tuple[str, int, str] | None:
        """(file, line, text) of the first line of this stage's own files (not glslkit's, not a
        translation's: no '<...>' file) that names `name` outside a // comment."""
        word = re.compile(rf"\b{re.escape(name)}\b")
        for path, lines in zip(self.files, self.file_lines, strict=False):
            if path.startswith("<"):
                continue
            for n, text in enumerate(lines, start=1):
                if word.search(text.split("//")[0]):
                    return path, n, text
        return None

    def text_at(self, path: str | None, line: int) -> str | None:
        """The text of line `line` of file `path` as this stage read it; None for a file or line
        it did not read."""
        try:
            lines = self.file_lines[self.files.index(path)] if path is not None else ()
        except ValueError:
            return None
        return lines[line - 1] if 1 <= line <= len(lines) else None

    def in_comment_at(self, line: int) -> bool:
        if not self.comment_starts or not 1 <= line <= len(self.line_map):
            return False
        f, n = self.line_map[line - 1]
        starts = self.comment_starts[f]
        return 1 <= n <= len(starts) and starts[n - 1]

    def open_comment(self, path: str | None) -> tuple[int, int | None] | None:
        """(line, column) of the `/*` whose comment runs to the end of file `path`; None when
        the file does not end inside one (or was not read)."""
        try:
            lines = self.file_lines[self.files.index(path)] if path is not None else None
        except ValueError:
            return None
        if lines is None:
            return None
        inside, opened = False, None
        for n, text in enumerate(lines, start=1):
            i = 0
            while i < len(text):
                two = text[i : i + 2]
                if inside and two == "*/":
                    inside, i = False, i + 2
                elif not inside and two == "/*":
                    inside, opened, i = True, (n, i + 1), i + 2
                elif not inside and two == "//":
                    break  # the rest of the line is a line comment
                else:
                    i += 1
        return opened if inside else None

    def origin(self, source: int, line: int) -> tuple[str, str | None]:
        """(display path, text) for a driver's (source string, line); the source is always 0."""
        path, _n, text = self.locate(line)
        return path, text


@dataclass(frozen=True)
class EffectSource:
    """Every stage of an effect, ready for the driver."""

    name: str
    style: Literal["sections", "guards", "files", "single"]
    stages: dict[Stage, StageSource]
    version: str
    notes: tuple[str, ...] = field(default=())
    supplied: frozenset[Stage] = frozenset()  # stages glslkit wrote (fragment-only effects)
    shadertoy: bool = False  # mainImage(out vec4, in vec2) wrapped with Shadertoy's uniforms
    paths: tuple[str, ...] = ()  # every file read: the effect's own, then includes
    # Vulkan GLSL drawn as Vulkan draws it: rows top first (clip-space y = -1, gl_FragCoord.y
    # = 0.5 and texture t = 0 are the picture's top row), depth 0..1, Vulkan's front faces
    vulkan_raster: bool = False

    @property
    def is_compute(self) -> bool:
        return "compute" in self.stages

    def first_use(self, name: str) -> tuple[str, int] | None:
        """(file, line) of the first line of the user's own files that names `name` (outside
        a // comment): where to point a message about a name glslkit's own text declares (a
        Shadertoy iChannel0) or a translation wrote (SPIRV-Cross's text of a Vulkan shader)."""
        for st in self.stages.values():
            found = st.first_use(name)
            if found is not None:
                return found[0], found[1]
        return None
